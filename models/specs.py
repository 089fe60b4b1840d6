"""Hardware specifications of the cell: one source of truth for every number.

Values come from ``shared/SPEC.md`` (the paper, manufacturer data); those marked
``(assumed)`` are not in the paper or a datasheet and are kept as named parameters.
Every length is in metres, angle in radians, mass in kg, time in s, force in N.

Frame conventions (world W: z up, origin at the RX60 base on the cell floor):
  * RX60 at q = 0 stands straight up; J1 about +z, J2 and J3 about +y, J4 about the
    forearm (+z at q = 0), J5 about +y, J6 about the flange normal (+z at q = 0).
    The shoulder offset ``d3`` is along +y (the J2 axis) between the upper arm and the
    forearm planes, so FK(0) puts the flange origin at (0, d3, d1 + a2 + d4 + d6).
  * Flange frame F on link 6, z along the flange normal (tool direction).
  * Sensor frame S of the F/T sensor at its tool-side face, z = tool direction,
    parallel to F.  The sensor body is welded between F and the gripper palm.
  * Gripper frame G at the centre between the jaw tips, z = approach direction,
    x = jaw motion axis, parallel to S.
  * Kinect frame C (Drake camera convention: z = view axis, x right, y down in the
    image) at ``CellLayout.p_WC``, looking straight down: R_WC = RotX(pi), so image x
    runs along world +x and image y along world -y; the IR projector sits +baseline
    along image x.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

DEG = math.pi / 180.0


@dataclass(frozen=True)
class RX60Spec:
    """Stäubli RX60 kinematics and limits (SPEC section 3)."""

    d1: float = 0.341  # shoulder height above the base [m]
    a2: float = 0.290  # upper arm length, J2 to J3 [m]
    d3: float = 0.049  # shoulder offset along the J2 axis [m]
    d4: float = 0.310  # forearm length, J3 to the wrist centre [m]
    d6: float = 0.065  # wrist centre to flange [m]
    # Joint ranges [rad].
    q_lower: tuple[float, ...] = tuple(
        x * DEG for x in (-160.0, -127.5, -134.5, -270.0, -109.5, -270.0)
    )
    q_upper: tuple[float, ...] = tuple(
        x * DEG for x in (160.0, 127.5, 134.5, 270.0, 120.5, 270.0)
    )
    # Max joint speeds [rad/s].
    v_max: tuple[float, ...] = tuple(
        x * DEG for x in (287.0, 287.0, 319.0, 410.0, 320.0, 700.0)
    )
    # (assumed) max joint accelerations [rad/s^2] and jerks [rad/s^3] for the OTG.  Arm
    # joints reach full speed in about 0.4 s; the light wrist joints J4..J6 in about 0.2 s
    # (7.2 rad/s / 36 rad/s^2 for J4), their acceleration built up in about 60 ms.  The
    # wrist's headroom is what the inertial excitation (sinusoids in J4..J6) runs on.
    a_max: tuple[float, ...] = (12.0, 12.0, 15.0, 36.0, 36.0, 60.0)
    j_max: tuple[float, ...] = (120.0, 120.0, 150.0, 600.0, 600.0, 1000.0)
    # (assumed) joint effort limits [N m].
    effort_max: tuple[float, ...] = (160.0, 160.0, 80.0, 20.0, 20.0, 10.0)
    # (assumed) link masses [kg], summing to about 41 kg with the base.
    link_masses: tuple[float, ...] = (12.0, 7.5, 6.0, 3.5, 1.5, 1.0, 0.3)
    # (assumed) armature (reflected rotor inertia) per joint [kg m^2].
    armature: tuple[float, ...] = (0.5, 0.5, 0.3, 0.05, 0.05, 0.02)
    n_joints: int = 6

    @property
    def q_lower_array(self) -> np.ndarray:
        return np.array(self.q_lower)

    @property
    def q_upper_array(self) -> np.ndarray:
        return np.array(self.q_upper)


@dataclass(frozen=True)
class FTSensorSpec:
    """JR3 85M35A3-I40-D 200N12 wrist force/torque sensor (SPEC section 4)."""

    diameter: float = 0.085  # [m]
    thickness: float = 0.035  # [m]
    mass: float = 0.25  # (assumed) [kg]
    force_range: tuple[float, float, float] = (200.0, 200.0, 400.0)  # |Fx|,|Fy|,|Fz| [N]
    torque_range: tuple[float, float, float] = (12.0, 12.0, 12.0)  # [N m]
    force_noise_sigma: float = 0.03  # (assumed) per sample at 500 Hz [N]
    torque_noise_sigma: float = 0.002  # (assumed) per sample at 500 Hz [N m]
    offset_force_max: float = 2.0  # (assumed) magnitude of the per-grasp offset [N]
    offset_torque_max: float = 0.1  # (assumed) [N m]
    rate_hz: float = 500.0


@dataclass(frozen=True)
class ImuSpec:
    """ADIS16364 IMU on the gripper (SPEC section 4)."""

    gyro_noise_density: float = 0.044 * DEG  # [rad/s/sqrt(Hz)]
    accel_noise_sigma: float = 0.005 * 9.81  # (assumed) rms at 500 Hz [m/s^2]
    gyro_bias_max: float = 0.05 * DEG  # (assumed) [rad/s]
    accel_bias_max: float = 0.02  # (assumed) [m/s^2]
    rate_hz: float = 500.0


@dataclass(frozen=True)
class EncoderSpec:
    resolution: float = 1e-5  # (assumed) [rad]


@dataclass(frozen=True)
class GripperSpec:
    """Pneumatic parallel-jaw gripper (SPEC section 5), all dimensions (assumed).

    Palm box: x = jaw motion axis, z = approach axis; its top face is welded to the
    sensor's tool face (frame S).  Jaws hang below the palm, ``jaw_size[2]`` long.
    """

    palm_size: tuple[float, float, float] = (0.080, 0.060, 0.080)  # x, y, z [m]
    palm_mass: float = 1.0  # [kg]
    # x, y, z [m]; y is 14 mm (not 24) so that the closed jaws (29 x 14 mm footprint at
    # the min opening) fit the rod's 36 mm big-end bore for the inner grasp.
    jaw_size: tuple[float, float, float] = (0.012, 0.014, 0.060)
    jaw_mass: float = 0.05  # (assumed) each [kg]
    opening_min: float = 0.005  # between the inner jaw faces [m]
    opening_max: float = 0.065  # [m]
    grip_force: float = 60.0  # per jaw [N]
    stroke_time: float = 0.050  # first-order lag time constant of the stroke [s]
    epsilon_p: float = 0.015  # (assumed) min approach depth d_a for a valid pose [m]
    # (assumed) the same for inner grasps: the jaws need to reach only half-way into the
    # rod's 20 mm big-end ring to hold it by friction (a 15 mm threshold rejects most rods
    # lying on other rods: their bores are 12-15 mm deep)
    epsilon_p_inner: float = 0.010
    # (assumed) the jaw pads' own Coulomb friction coefficient [-]; a pad holds a part (0.5,
    # diagrams.plant_config.PART_CONTACT) with Drake's combination of the two, 0.615
    friction: float = 0.8

    @property
    def p_SG(self) -> np.ndarray:
        """Gripper frame G (jaw tips centre) in the sensor frame S [m]."""
        return np.array([0.0, 0.0, self.palm_size[2] + self.jaw_size[2]])


@dataclass(frozen=True)
class KinectSpec:
    """Kinect v1 depth camera (SPEC section 7)."""

    width: int = 640  # [px]
    height: int = 480  # [px]
    focal_px: float = 580.0  # [px]
    rate_hz: float = 30.0
    z_min: float = 0.8  # [m]
    z_max: float = 4.0  # [m]
    baseline: float = 0.075  # projector-camera baseline along image x [m]
    disparity_subpixel: float = 8.0  # 1/8 px disparity steps
    lateral_edge_noise_px: float = 0.8
    n_average: int = 3


@dataclass(frozen=True)
class CellLayout:
    """Where everything stands in the world frame (reachability checked by tests)."""

    bin_center_xy: tuple[float, float] = (0.38, 0.0)  # interior centre [m]
    bin_inner_size: tuple[float, float] = (0.28, 0.22)  # interior x, y [m]
    bin_wall_height: float = 0.10  # above the floor's top face [m]
    bin_wall_thickness: float = 0.01  # [m]
    bin_floor_top_z: float = 0.01  # top face of the bin floor [m]
    camera_height_above_bin: float = 1.09  # Kinect above the bin floor [m]
    feeder_xyz: tuple[float, float, float] = (0.05, 0.42, 0.05)  # fixture top centre [m]
    feeder_yaw: float = 0.0  # rod long axis direction in the feeder [rad]
    drop_bin_center_xy: tuple[float, float] = (0.05, -0.42)  # [m]
    drop_bin_inner_size: tuple[float, float] = (0.22, 0.22)  # [m]
    drop_bin_wall_height: float = 0.10  # [m]
    # Three calibration markers p_1..p_3 (centres of their top faces) [m].
    markers: tuple[tuple[float, float, float], ...] = field(
        default=((0.18, 0.20, 0.04), (0.62, 0.20, 0.12), (0.62, -0.20, 0.20))
    )  # at three heights, so that a depth bias and a depth scale are both observable

    @property
    def p_WC(self) -> np.ndarray:
        """Kinect optical centre in the world frame [m]."""
        x, y = self.bin_center_xy
        return np.array([x, y, self.bin_floor_top_z + self.camera_height_above_bin])


@dataclass(frozen=True)
class PistonRodSpec:
    """The known part: a steel piston (connecting) rod (SPEC section 6).

    Object frame O: origin at the big-end bore centre, mid-thickness; x from the big end
    to the small end; z along the bore axes.
    """

    big_end_od: float = 0.056  # [m]
    big_end_bore: float = 0.036  # [m]
    small_end_od: float = 0.028  # [m]
    small_end_bore: float = 0.014  # [m]
    center_distance: float = 0.110  # big-end to small-end bore centres [m]
    ring_thickness: float = 0.020  # along z [m]
    shank_width: float = 0.014  # I-shank, along y [m]
    shank_thickness: float = 0.012  # along z [m]
    density: float = 7850.0  # steel [kg/m^3]


DENSITY = {"steel": 7850.0, "aluminium": 2700.0, "abs": 1050.0, "beech": 700.0}  # [kg/m^3]

RX60 = RX60Spec()
PISTON_ROD = PistonRodSpec()
FT_SENSOR = FTSensorSpec()
IMU = ImuSpec()
ENCODER = EncoderSpec()
GRIPPER = GripperSpec()
KINECT = KinectSpec()
LAYOUT = CellLayout()
