"""The inertial chain of the cell (paper Sec. III): sensors -> estimator -> pose and switch.

F/T sensor (the F/T weld's reaction wrench, with offset, noise, saturation), IMU on the
sensor body, encoder Kalman filter -> sensor-frame kinematics -> weighted recursive
instrumental-variables estimator (gripper subtracted, offsets calibrated while the gripper
is empty during the approach) -> InertialPose (hypotheses P = T R M and disambiguation) and
SkldSwitch (J_KL, Eq. 7) -> EstimateAdapter -> the supervisor's ``estimate`` input.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Demultiplexer, MatrixGain, Saturation

from diagrams.robot_plant import RobotModel
from models.parts import PART_LIBRARY
from models.specs import GRIPPER, PISTON_ROD
from systems.faults.insert import insert_faults
from systems.inertial.estimator_system import EstimatorConfig, InertialParameterEstimator
from systems.inertial.pose import DisambiguationParams, GraspType, ObjectModel
from systems.inertial.pose_system import InertialPose
from systems.inertial.reference import rod_solid_points
from systems.inertial.skld_system import SkldConfig, SkldSwitch
from systems.sensors.encoder_kf import EncoderKalmanFilter
from systems.sensors.frame_kinematics import SensorFrameKinematics
from systems.sensors.ft_sensor import ForceTorqueSensor
from systems.sensors.imu import add_imu
from systems.supervisor.estimate_adapter import EstimateAdapter


@dataclass
class InertialChain:
    ft: ForceTorqueSensor
    estimator: InertialParameterEstimator
    switch: SkldSwitch
    pose: InertialPose
    adapter: EstimateAdapter
    jkl_threshold: float


# where the grasp leaves the big-end bore's centre across the jaws (y_G), 1 sigma [m]: the
# rig's value (benchmarks.inertial.BenchConfig.pose, tuning seeds 0 and 2); along the jaw
# axis DisambiguationParams' default (0.15 mm, the coupled jaws centre the bore).  The
# planned grasp's depth puts the big bore's centre (the ring's mid-plane) half the ring's
# thickness beyond the surface the jaws entered: the model fit then also estimates the
# rod's tilt in the jaws (seeds 5, 13, 20, 27 of the campaign, the true centre within
# 1 mm of that depth, rods tilted up to 20 deg; the principal-axis elevation used before
# was 30-46 deg off and misplaced them)
#
# B4 (results/b4_binpick): the rig's across/along-jaw sigmas (0.15 / 1.2 mm) were too tight
# for the cell's vision-placed grasps: the bore centre in G at the 52 estimates of the
# session-4 campaign (ground truth, grasp_log) has std 0.54 mm along the jaw axis and
# 1.85 mm across; the depth prior is 3 mm rms off on tilted rods (15 estimates re-run with
# benchmarks.binpick_phi); rods grasped with their long axis near the jaw axis keep their
# pitch as a tilt about y_G (fitted)
#
# The tilt priors are the spread of the true tilts in the cell's own grasps (session 9,
# results/session9: the 51 switches of bin-picking seeds 0-49, ground truth): about x_G
# (the rod pivots on the jaws' contact line) mean |tilt| 9.4 deg, p90 19.1 -> 1 sigma
# 0.2 rad; about y_G (a bore wedged at a slant) mean 3.0, p90 6.9 -> 0.07 rad.  The former
# 0.35 / 0.2 rad let the fit put a pivot's tilt about y_G: on the same estimates
# (results/session9/refit_tilt.py) the bore axis was 8.0 deg off on average (p90 15.9,
# max 22.5; two of the three misplaced rods of session 8's campaign at 17.6 and 22.5),
# with these priors 4.2 (p90 7.2, max 12.9); the grasp angle unchanged (1.03 -> 1.05 deg).
CELL_POSE_PARAMS = DisambiguationParams(hole_offset_sigma_x=0.00054,
                                        hole_offset_sigma_y=0.0019,
                                        hole_face_offset=PISTON_ROD.ring_thickness / 2,
                                        hole_depth_sigma=0.003, tilt_sigma=0.2,
                                        tilt_y_sigma=0.07)


def rod_object_model() -> ObjectModel:
    """The piston rod's principal frame, solid points, bores (for disambiguation) and mass
    (enables the inner grasp's model fit, ``inner_refine.inner_pose_fit``)."""
    rod = PART_LIBRARY["piston_rod"]
    return ObjectModel.from_inertia(rod.p_OBcm, rod.I_BBcm_O, rod_solid_points(spacing=0.003),
                                    mass=rod.mass, point_volume=0.003**3,
                                    hole_centers_O=[(0.0, 0.0, 0.0), (0.110, 0.0, 0.0)],
                                    hole_diameters=[0.036, 0.014])


def cell_estimator_config() -> EstimatorConfig:
    """The cell's estimator: alpha as the gyroscope's first difference, the plant step's own
    angular acceleration.  With the IMU in the step-start frame (``systems.sensors.imu``)
    the wrench, the acceleration and this alpha all belong to one discrete step; the
    default second-order difference is alpha at the sample, right for a continuous motion
    sampled at an instant, half a step off here.  Session 10, bin picking side by side, the
    same code otherwise (results/session10/README.md): seeds 0-49 grasp angle 1.125 -> 0.959
    deg, misplaced 3 -> 1; held-out seeds 50-99 1.259 -> 1.183, misplaced 6 -> 2; paired
    -0.108 +- 0.087 and -0.175 +- 0.079 deg."""
    return EstimatorConfig(alpha_difference="first")


def add_inertial_chain(builder: DiagramBuilder, plant, robot: RobotModel, supervisor,
                       random_seed: int = 0,
                       estimator: EstimatorConfig | None = None,
                       skld: SkldConfig | None = None, faults=None,
                       imu_step_start_frame: bool = True) -> InertialChain:
    """Sensors and estimators for the known part (the piston rod), wired to ``supervisor``
    (``imu_step_start_frame``: see ``systems.sensors.imu``)."""
    rod = PART_LIBRARY["piston_rod"]
    ft = builder.AddNamedSystem("ft_sensor", ForceTorqueSensor(robot.ft_weld.index(),
                                                               random_seed=random_seed))
    builder.Connect(plant.get_reaction_forces_output_port(), ft.reaction_forces_input)
    imu = add_imu(builder, plant, robot.sensor_frame.body(),
                  robot.sensor_frame.GetFixedPoseInBodyFrame(), random_seed=random_seed,
                  step_start_frame=imu_step_start_frame)
    demux = builder.AddSystem(Demultiplexer([6, 6]))
    builder.Connect(plant.get_state_output_port(robot.rx60), demux.get_input_port())
    enc = builder.AddNamedSystem("encoder_kalman_filter", EncoderKalmanFilter(6))
    builder.Connect(demux.get_output_port(0), enc.q_true_input)
    kin = builder.AddNamedSystem("sensor_frame_kinematics",
                                 SensorFrameKinematics(plant, robot.sensor_frame, robot.rx60))
    builder.Connect(enc.q_v_a_output, kin.q_v_a_input)
    opening_raw = builder.AddSystem(MatrixGain(np.array([[1.0, 1.0, 0.0, 0.0]])))
    builder.Connect(plant.get_state_output_port(robot.gripper), opening_raw.get_input_port())
    # the jaws' joint limits are soft: clip the measured opening to the stroke
    opening = builder.AddSystem(Saturation([GRIPPER.opening_min], [GRIPPER.opening_max]))
    builder.Connect(opening_raw.get_output_port(), opening.get_input_port())

    est = builder.AddNamedSystem("inertial_parameter_estimator",
                                 InertialParameterEstimator(estimator or cell_estimator_config()))
    insert_faults(builder, {"ft": (ft.wrench_output, est.wrench_input)}, faults)
    builder.Connect(imu.gyro_output, est.gyro_input)
    builder.Connect(imu.accel_output, est.accel_input)
    builder.Connect(kin.kinematics_output, est.kinematics_input)
    builder.Connect(opening.get_output_port(), est.jaw_opening_input)
    builder.Connect(supervisor.estimator_mode_port, est.mode_input)
    skld = skld or SkldConfig()
    sw = builder.AddNamedSystem("skld_switch", SkldSwitch(skld, f_Q=rod.f_Q))
    builder.Connect(est.phi_output, sw.phi_input)
    builder.Connect(est.Sigma_output, sw.Sigma_input)
    builder.Connect(est.status_output, sw.status_input)
    pose = builder.AddNamedSystem("inertial_pose", InertialPose(
        rod_object_model(), GraspType.INNER, gripper=GRIPPER, X_SG=RigidTransform(GRIPPER.p_SG),
        params=CELL_POSE_PARAMS))
    builder.Connect(est.phi_output, pose.phi_input)
    builder.Connect(est.Sigma_output, pose.Sigma_input)
    builder.Connect(est.status_output, pose.status_input)
    builder.Connect(opening.get_output_port(), pose.jaw_opening_input)
    builder.Connect(supervisor.jaw_insertion_port, pose.jaw_insertion_input)
    adapter = builder.AddNamedSystem("estimate_adapter", EstimateAdapter())
    builder.Connect(sw.J_output, adapter.J_port)
    builder.Connect(sw.switch_output, adapter.switch_port)
    builder.Connect(sw.features_output, adapter.features_port)
    builder.Connect(pose.GetOutputPort("pose_result"), supervisor.pose_port)
    builder.Connect(est.status_output, adapter.status_port)
    builder.Connect(adapter.estimate_port, supervisor.estimate_port)
    return InertialChain(ft, est, sw, pose, adapter, skld.threshold)
