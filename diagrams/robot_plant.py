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
from models.specs import GRIPPER, LAYOUT, CellLayout, GripperSpec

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
    if GRIPPER == GripperSpec():  # the committed model (a test keeps it current)
        (gripper,) = parser.AddModels(url=GRIPPER_URL)
    else:  # a user's gripper (models.gripper.user, BINCELL_GRIPPER): generated from its spec
        from models.gripper.generate import gripper_sdf  # noqa: PLC0415

        (gripper,) = parser.AddModelsFromString(gripper_sdf(GRIPPER), "sdf")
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
    for i, name in enumerate(ARM_JOINT_NAMES):  # the SDF names each actuator after its joint
        actuator = plant.GetJointActuatorByName(name, robot.rx60)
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


HOLD_Q = (0.0, 0.5, 1.4, 0.0, 1.2, 0.0)  # a pick-ready pose above the bin [rad]
HOLD_KP = 3000.0  # (assumed) in-plant PD stiffness of every arm joint [N m/rad]
HOLD_KD = 100.0  # [N m s/rad]


def build_held_still(time_step: float | None = None, with_fixtures: bool = True,
                     q_hold=HOLD_Q):
    """Diagram: robot + gripper (+ fixtures) plant, the arm held at ``q_hold`` by in-plant
    PD actuators (which sag slightly under gravity), the PneumaticGripper closed on
    nothing.  Returns (diagram, plant, robot)."""
    from pydrake.multibody.plant import AddMultibodyPlant  # noqa: PLC0415
    from pydrake.systems.framework import DiagramBuilder  # noqa: PLC0415
    from pydrake.systems.primitives import ConstantVectorSource  # noqa: PLC0415

    from systems.gripper.pneumatic import PneumaticGripper  # noqa: PLC0415
    from systems.gripper.pneumatic_model import PneumaticParams  # noqa: PLC0415

    config = default_plant_config()
    if time_step is not None:
        config.time_step = time_step
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(config, builder)
    parser = Parser(plant)
    robot = add_robot(plant, parser)
    if with_fixtures:
        add_fixtures(plant, parser)
    set_arm_pd_gains(plant, robot, kp=np.full(6, HOLD_KP), kd=np.full(6, HOLD_KD))
    plant.Finalize()
    plant.SetDefaultPositions(robot.rx60, np.asarray(q_hold, float))
    hold = builder.AddSystem(ConstantVectorSource(np.concatenate([q_hold, np.zeros(6)])))
    builder.Connect(hold.get_output_port(), plant.get_desired_state_input_port(robot.rx60))
    pneu = builder.AddSystem(PneumaticGripper(PneumaticParams(time_step=config.time_step)))
    builder.Connect(plant.get_state_output_port(robot.gripper), pneu.get_jaw_state_input_port())
    builder.Connect(pneu.get_jaw_forces_output_port(),
                    plant.get_actuation_input_port(robot.gripper))
    close = builder.AddSystem(ConstantVectorSource([1.0]))
    builder.Connect(close.get_output_port(), pneu.get_command_input_port())
    return builder.Build(), plant, robot


def measure_real_time_factor(sim_time: float = 2.0, with_fixtures: bool = True) -> dict:
    """Wall-clock real-time factor of ``build_held_still`` over ``sim_time`` [s]."""
    import time  # noqa: PLC0415

    from pydrake.systems.analysis import Simulator  # noqa: PLC0415

    diagram, plant, robot = build_held_still(with_fixtures=with_fixtures)
    simulator = Simulator(diagram)
    simulator.Initialize()
    start = time.perf_counter()
    simulator.AdvanceTo(sim_time)
    wall = time.perf_counter() - start
    context = plant.GetMyContextFromRoot(simulator.get_context())
    return {
        "sim_time_s": sim_time,
        "wall_time_s": round(wall, 4),
        "real_time_factor": round(sim_time / wall, 3),
        "time_step_s": plant.time_step(),
        "fixtures": with_fixtures,
        "max_arm_speed_rad_s": float(np.max(np.abs(plant.GetVelocities(context, robot.rx60)))),
        "jaw_opening_m": jaw_opening(plant, context, robot),
    }


if __name__ == "__main__":
    import json  # noqa: PLC0415

    print(json.dumps({"robot_gripper_fixtures": measure_real_time_factor(),
                      "robot_gripper_only": measure_real_time_factor(with_fixtures=False)}))
