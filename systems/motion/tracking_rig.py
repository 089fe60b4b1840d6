"""A robot-only rig to measure joint tracking with a part held in the gripper.

The plant holds the RX60 + sensor + gripper (``diagrams.robot_plant.add_robot``) and a
steel box of ``payload_mass`` squeezed between the jaws by the ``PneumaticGripper``
(held by contact and friction only), commanded through the ``GripperDriver``.
``add_arm_controller`` drives the arm; loggers
record the plant's arm state and the OTG samples at every cycle.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.geometry import Box
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant
from pydrake.multibody.tree import RigidBody, SpatialInertia
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import VectorLogSink

from diagrams.plant_config import ContactParameters, cell_plant_config, proximity_properties
from diagrams.robot_plant import RobotModel, add_robot, set_jaw_opening
from models.specs import DENSITY, GRIPPER
from systems.gripper.pneumatic import PneumaticGripper
from systems.motion.arm_control import (
    ArmControlConfig,
    ArmController,
    add_arm_controller,
    prepare_arm_pd,
)
from systems.motion.gripper_driver import GripperDriver
from systems.motion.kinematics import fk_gripper, make_pose, to_rigid_transform

PAYLOAD_WIDTH = 0.040  # box extent between the jaws (x_G) [m]
PAYLOAD_DEPTH = 0.030  # how far the box sits between the jaws (along z_G) [m]
# Point contact for the test payload (hydroelastic box-jaw patches cost ~5x the step time).
PAYLOAD_CONTACT = ContactParameters(mu_static=GRIPPER.friction, mu_dynamic=GRIPPER.friction,
                                    hydroelastic="none")


@dataclass
class TrackingRig:
    diagram: Diagram
    plant: MultibodyPlant
    robot: RobotModel
    arm: ArmController
    payload: RigidBody | None
    arm_log: VectorLogSink  # plant rx60 state (12)
    otg_log: VectorLogSink  # OTG q, v desired (12)
    driver: GripperDriver  # its command is the diagram input "gripper_command" (1 = close)
    pneumatic: PneumaticGripper
    cfg: ArmControlConfig


def build_tracking_rig(payload_mass: float = 0.4, cfg: ArmControlConfig | None = None,
                       q0=None) -> TrackingRig:
    """The rig with the arm at q0 and, if payload_mass > 0, a steel box gripped at G."""
    cfg = ArmControlConfig() if cfg is None else cfg
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(cell_plant_config(cfg.dt), builder)
    robot = add_robot(plant, Parser(plant))
    if cfg.tracking == "plant_pd":
        prepare_arm_pd(plant, robot, cfg)
    payload = None
    if payload_mass > 0:
        height = payload_mass / (DENSITY["steel"] * PAYLOAD_WIDTH * PAYLOAD_WIDTH)
        size = (PAYLOAD_WIDTH, PAYLOAD_WIDTH, height)
        payload = plant.AddRigidBody(
            "payload", plant.AddModelInstance("payload"),
            SpatialInertia.SolidBoxWithMass(payload_mass, *size))
        plant.RegisterCollisionGeometry(payload, RigidTransform(), Box(*size), "payload",
                                        proximity_properties(PAYLOAD_CONTACT))
        plant.RegisterVisualGeometry(payload, RigidTransform(), Box(*size), "payload",
                                     np.array([0.5, 0.5, 0.55, 1.0]))
    gripper = builder.AddNamedSystem("pneumatic", PneumaticGripper(initially_closed=True))
    plant.Finalize()
    builder.Connect(plant.get_state_output_port(robot.gripper),
                    gripper.get_jaw_state_input_port())
    builder.Connect(gripper.get_jaw_forces_output_port(),
                    plant.get_actuation_input_port(robot.gripper))
    driver = builder.AddNamedSystem("gripper_driver", GripperDriver(cfg.dt,
                                                                    closed_initially=True))
    builder.Connect(driver.valve_command_port, gripper.get_command_input_port())
    builder.Connect(plant.get_state_output_port(robot.gripper), driver.jaw_state_port)
    builder.ExportInput(driver.command_port, "gripper_command")
    q0 = np.zeros(6) if q0 is None else np.asarray(q0, dtype=float)
    arm = add_arm_controller(builder, plant, robot, cfg, q0)
    arm_log = builder.AddSystem(VectorLogSink(12, cfg.dt))
    builder.Connect(plant.get_state_output_port(robot.rx60), arm_log.get_input_port())
    otg_log = builder.AddSystem(VectorLogSink(12, cfg.dt))
    builder.Connect(arm.otg.state_desired_port, otg_log.get_input_port())
    diagram = builder.Build()
    return TrackingRig(diagram, plant, robot, arm, payload, arm_log, otg_log, driver, gripper,
                       cfg)


def init_rig_context(rig: TrackingRig, q0, close: bool = True) -> object:
    """A context with the arm at q0 (OTG holding there), the payload between the jaws and
    the gripper command fixed to ``close``."""
    ctx = rig.diagram.CreateDefaultContext()
    rig.diagram.GetInputPort("gripper_command").FixValue(ctx, [1.0 if close else 0.0])
    plant_ctx = rig.plant.GetMyMutableContextFromRoot(ctx)
    rig.plant.SetPositions(plant_ctx, rig.robot.rx60, np.asarray(q0, dtype=float))
    rig.arm.otg.set_position(rig.arm.otg.GetMyMutableContextFromRoot(ctx), q0)
    rig.driver.set_command(rig.driver.GetMyMutableContextFromRoot(ctx), close)
    p = rig.pneumatic.params
    rig.pneumatic.set_reference(rig.pneumatic.GetMyMutableContextFromRoot(ctx),
                                p.x_closed if close else p.x_open)
    if not close:
        set_jaw_opening(rig.plant, plant_ctx, rig.robot, GRIPPER.opening_max)
    elif rig.payload is None:
        set_jaw_opening(rig.plant, plant_ctx, rig.robot, GRIPPER.opening_min)
    if rig.payload is not None:
        if close:
            set_jaw_opening(rig.plant, plant_ctx, rig.robot, PAYLOAD_WIDTH)
        X_WG = fk_gripper(np.asarray(q0, dtype=float))
        # box centre PAYLOAD_DEPTH/2 inside the jaws from the tips (towards the palm: -z_G)
        X_GB = make_pose(np.eye(3), np.array([0.0, 0.0, -PAYLOAD_DEPTH / 2]))
        rig.plant.SetFreeBodyPose(plant_ctx, rig.payload, to_rigid_transform(X_WG @ X_GB))
    return ctx


def setpoint_delay_cycles(cfg: ArmControlConfig) -> int:
    """Cycles between an OTG sample and the time the arm is meant to be there: the plant's
    implicit PD reaches the sample held during a step at the step's end (1); the explicit
    InverseDynamicsController's feed-forward already aims at the sample's own time (0)."""
    return 1 if cfg.tracking == "plant_pd" else 0


def tracking_errors(rig: TrackingRig, ctx) -> np.ndarray:
    """(T, 6) joint error q(t_k + d dt) - q_d(t_k) [rad], d = ``setpoint_delay_cycles``."""
    q = rig.arm_log.FindLog(ctx).data()[:6].T
    qd = rig.otg_log.FindLog(ctx).data()[:6].T
    d = setpoint_delay_cycles(rig.cfg)
    return q[d:] - qd[:len(qd) - d]


assert GRIPPER.opening_min < PAYLOAD_WIDTH < GRIPPER.opening_max  # fits the stroke
