"""Add the RX60, its F/T sensor and gripper, and the fixed fixtures to a MultibodyPlant.

``add_robot`` welds the RX60 base at the world origin, the F/T sensor to the flange, and
returns a ``RobotModel`` with the frames the other components need (flange F, sensor S,
gripper G), the F/T weld joint (whose reaction force is F_CJc_Jc at S, in S) and the jaw
joints.  ``add_fixtures`` adds the feeder, the three calibration markers and the Kinect
mount (see ``models/fixtures``).

``python -m diagrams.robot_plant`` prints the real-time factor of the robot + gripper +
fixtures plant held still (JSON).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.geometry import CollisionFilterDeclaration, GeometrySet
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import (
    Frame,
    ModelInstanceIndex,
    PdControllerGains,
    PrismaticJoint,
    WeldJoint,
)

import models
from diagrams.plant_config import cell_plant_config
from models.fixtures.layout import add_fixture_models
from models.specs import GRIPPER, LAYOUT, CellLayout

RX60_URL = models.package_url("rx60/rx60.sdf")
GRIPPER_URL = models.package_url("gripper/gripper.sdf")
ARM_JOINT_NAMES = ("J1", "J2", "J3", "J4", "J5", "J6")
JAW_JOINT_NAMES = ("jaw_left_joint", "jaw_right_joint")


@dataclass
class RobotModel:
    """Handles to the robot in a plant (valid for that plant only)."""

    rx60: ModelInstanceIndex
    gripper: ModelInstanceIndex
    flange: Frame  # F on link6, z = tool direction
    sensor_frame: Frame  # S at the sensor's tool face (on the palm), z = tool direction
    gripper_frame: Frame  # G at the jaw-tip centre, x = jaw axis, z = approach
    ft_weld: WeldJoint  # child frame = S: reaction force = F_CJc_Jc = wrench on the tool
    jaw_joints: tuple[PrismaticJoint, PrismaticJoint]  # (left, right), q = half opening
    arm_joint_names: tuple[str, ...] = ARM_JOINT_NAMES
    jaw_joint_names: tuple[str, ...] = JAW_JOINT_NAMES


@dataclass
class FixtureModel:
    """Handles to the fixed fixtures in a plant."""

    feeder: ModelInstanceIndex
    markers: tuple[ModelInstanceIndex, ...]
    kinect_mount: ModelInstanceIndex
    kinect_frame: Frame  # C, Drake camera convention, R_WC = RotX(pi), at layout.p_WC


def default_plant_config() -> MultibodyPlantConfig:
    """The cell's plant config (``diagrams.plant_config.cell_plant_config``: point
    contact, SAP, 2 ms)."""
    return cell_plant_config()


def add_robot(plant: MultibodyPlant, parser: Parser) -> RobotModel:
    """Add the RX60 (base welded at the world origin), the F/T sensor and the gripper.

    Robot self-collisions (arm links, sensor, palm, jaws among themselves) are filtered;
    contact with everything else is kept.  Call before ``plant.Finalize()``.
    """
    models.add_package(parser.package_map())
    (rx60,) = parser.AddModels(url=RX60_URL)
    (gripper,) = parser.AddModels(url=GRIPPER_URL)
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("base", rx60), RigidTransform())
    flange = plant.GetFrameByName("flange", rx60)
    plant.WeldFrames(flange, plant.GetFrameByName("sensor_mount", gripper), RigidTransform())
    robot = RobotModel(
        rx60=rx60,
        gripper=gripper,
        flange=flange,
        sensor_frame=plant.GetFrameByName("S", gripper),
        gripper_frame=plant.GetFrameByName("G", gripper),
        ft_weld=plant.GetJointByName("ft_weld", gripper),
        jaw_joints=tuple(plant.GetJointByName(n, gripper) for n in JAW_JOINT_NAMES),
    )
    for joint in robot.jaw_joints:  # start open, within the joint limits
        joint.set_default_translation(GRIPPER.opening_max / 2)
    _filter_robot_self_collisions(plant, parser, robot)
    return robot


def _filter_robot_self_collisions(plant: MultibodyPlant, parser: Parser,
                                  robot: RobotModel) -> None:
    scene_graph = parser.scene_graph()
    if scene_graph is None or not plant.geometry_source_is_registered():
        return
    bodies = [plant.get_body(b) for m in (robot.rx60, robot.gripper)
              for b in plant.GetBodyIndices(m)]
    geometries = GeometrySet(
        [g for b in bodies for g in plant.GetCollisionGeometriesForBody(b)]
    )
    scene_graph.collision_filter_manager().Apply(
        CollisionFilterDeclaration().ExcludeWithin(geometries)
    )


def add_fixtures(plant: MultibodyPlant, parser: Parser,
                 layout: CellLayout = LAYOUT) -> FixtureModel:
    """Add the feeder, the three markers and the Kinect mount, welded at ``layout``."""
    models.add_package(parser.package_map())
    feeder, markers, mount = add_fixture_models(plant, parser, layout)
    return FixtureModel(
        feeder=feeder,
        markers=markers,
        kinect_mount=mount,
        kinect_frame=plant.GetFrameByName("kinect", mount),
    )


def set_arm_pd_gains(plant: MultibodyPlant, robot: RobotModel,
                     kp: np.ndarray, kd: np.ndarray) -> None:
    """Make the six arm actuators PD controlled inside the plant (implicit in SAP).

    The gains take effect only when the rx60 desired-state input port is connected.
    Call before ``Finalize()``. ``kp`` [N m/rad] and ``kd`` [N m s/rad] are 6-vectors.
    """
    kp, kd = np.asarray(kp, float), np.asarray(kd, float)
    if kp.shape != (6,) or kd.shape != (6,) or np.any(kp < 0) or np.any(kd < 0):
        raise GainsError("kp and kd must be 6-vectors of non-negative gains")
    for i, name in enumerate(ARM_JOINT_NAMES):
        joint = plant.GetJointByName(name, robot.rx60)
        actuator = plant.get_joint_actuator(
            next(a for a in plant.GetJointActuatorIndices(robot.rx60)
                 if plant.get_joint_actuator(a).joint().index() == joint.index())
        )
        actuator.set_controller_gains(PdControllerGains(p=kp[i], d=kd[i]))


class GainsError(ValueError):
    """PD gains not of the expected shape or sign."""


def arm_positions(plant: MultibodyPlant, context, robot: RobotModel) -> np.ndarray:
    """The six arm joint angles [rad]."""
    return plant.GetPositions(context, robot.rx60)


def jaw_opening(plant: MultibodyPlant, context, robot: RobotModel) -> float:
    """Distance between the inner jaw faces [m]."""
    return float(sum(j.get_translation(context) for j in robot.jaw_joints))


def set_jaw_opening(plant: MultibodyPlant, context, robot: RobotModel, opening: float) -> None:
    """Set both jaws symmetrically to ``opening`` [m] (inner-face distance)."""
    for j in robot.jaw_joints:
        j.set_translation(context, opening / 2)


def ft_wrench_S(plant: MultibodyPlant, context, robot: RobotModel):
    """F_CJc_Jc of the F/T weld: the SpatialForce the sensor exerts on the tool side
    (palm, jaws and anything they hold), at So, expressed in S [N, N m].  The reaction
    port is indexed by JointIndex; with sampled output ports it is that of the last step."""
    return plant.get_reaction_forces_output_port().Eval(context)[int(robot.ft_weld.index())]
