"""A test rig: the F/T sensor + gripper hanging (z down) from a vertical PD-driven lift,
the PneumaticGripper in the loop, an optional free box and an optional table."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest
from pydrake.geometry import AddCompliantHydroelasticProperties, Box, ProximityProperties
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    PdControllerGains,
    PrismaticJoint,
    SpatialInertia,
)
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

import models
from diagrams.plant_config import PART_CONTACT
from diagrams.robot_plant import GRIPPER_URL, default_plant_config
from models.specs import FT_SENSOR, GRIPPER
from systems.gripper.pneumatic import PneumaticGripper

RIG_HEIGHT = 0.40  # flange-side face of the sensor above the world origin [m]
Z_G0 = RIG_HEIGHT - FT_SENSOR.thickness - GRIPPER.p_SG[2]  # jaw-tip centre height at q=0


def box_properties(mu: float, hydroelastic: bool = True) -> ProximityProperties:
    props = ProximityProperties()
    if hydroelastic:
        AddCompliantHydroelasticProperties(0.005, PART_CONTACT.hydroelastic_modulus, props)
    props.AddProperty("material", "coulomb_friction", CoulombFriction(mu, mu))
    props.AddProperty("material", "point_contact_stiffness", PART_CONTACT.point_stiffness)
    props.AddProperty("material", "relaxation_time", PART_CONTACT.relaxation_time)
    return props


def add_ring(plant, ring, mu: float):
    """A ring of 16 compliant box segments (bore radius r_in) with its COM at x_com."""
    r_in, r_out, t, mass, x_com = ring
    n = 16
    width = 2 * r_out * np.tan(np.pi / n)
    inertia = SpatialInertia.SolidCylinderWithMass(mass, r_out, t, [0, 0, 1]).Shift(
        -np.array([x_com, 0.0, 0.0]))
    body = plant.AddRigidBody("ring", plant.AddModelInstance("ring"), inertia)
    for k in range(n):
        a = 2 * np.pi * k / n
        r = (r_in + r_out) / 2
        X_BS = RigidTransform(RollPitchYaw(0, 0, a), [r * np.cos(a), r * np.sin(a), 0])
        plant.RegisterCollisionGeometry(body, X_BS, Box(r_out - r_in, width, t), f"s{k}",
                                        box_properties(mu))
    return body


@dataclass
class Rig:
    simulator: Simulator
    diagram: object
    plant: object
    gripper: PneumaticGripper
    gripper_instance: object
    box: object
    opening_log: object
    context: object
    z_g0: float = Z_G0  # jaw-tip centre height with the lift at 0 [m]

    @property
    def plant_context(self):
        return self.plant.GetMyContextFromRoot(self.context)

    def opening_trace(self) -> tuple[np.ndarray, np.ndarray]:
        log = self.opening_log.FindLog(self.context)
        return log.sample_times(), log.data()[0]

    def box_pose(self) -> RigidTransform:
        return self.box.EvalPoseInWorld(self.plant_context)

    def G_pose(self) -> RigidTransform:
        return self.plant.GetFrameByName("G", self.gripper_instance).CalcPoseInWorld(
            self.plant_context)


def build_rig(command: float, box_size=None, box_mass: float = 0.2, box_mu: float = 0.8,
              box_fixed: bool = False, lift_profile=None, initially_closed: bool = False,
              table: bool = False, box_depth: float = 0.03, ring=None) -> Rig:
    """Gripper pointing down (z_G = -z_W) with G at (0, 0, Z_G0) when the lift is at 0.

    lift_profile: ([t...], [down displacement...]) for the lift's PD set point, or None
    to weld the gripper.  box_size: free (or welded, box_fixed) box on the G axis whose
    top is ``box_depth`` above the jaw tips; table: a table under the box.
    ring: (r_in, r_out, thickness, mass, x_com) -- instead of the box, a ring of 16 box
    segments around the G axis (a bore for an inner grasp), with an extra point-like mass
    share at x_com along world x (an off-centre COM like a piston rod's) [m, kg].
    """
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(default_plant_config(), builder)
    parser = Parser(plant)
    models.add_package(parser.package_map())
    (gripper,) = parser.AddModels(url=GRIPPER_URL)
    X_W_rig = RigidTransform(RollPitchYaw(np.pi, 0, 0), [0, 0, RIG_HEIGHT])
    mount = plant.GetFrameByName("sensor_mount", gripper)
    for name in ("jaw_left_joint", "jaw_right_joint"):
        plant.GetJointByName(name, gripper).set_default_translation(GRIPPER.opening_max / 2)
    if lift_profile is None:
        plant.WeldFrames(plant.world_frame(), mount, X_W_rig)
    else:
        rig_instance = plant.AddModelInstance("rig")
        carriage = plant.AddRigidBody(
            "carriage", rig_instance, SpatialInertia.SolidBoxWithMass(2.0, 0.1, 0.1, 0.05))
        rig = plant.AddFrame(FixedOffsetFrame("rig", plant.world_frame(), X_W_rig))
        lift = plant.AddJoint(PrismaticJoint("lift", rig, carriage.body_frame(), [0, 0, 1]))
        plant.WeldFrames(carriage.body_frame(), mount, RigidTransform())
        actuator = plant.AddJointActuator("lift_actuator", lift, 1e4)
        actuator.set_controller_gains(PdControllerGains(p=1e5, d=5e3))
    box = None
    if ring is not None:
        box = add_ring(plant, ring, box_mu)
        size_z = ring[2]
        plant.SetDefaultFloatingBaseBodyPose(
            box, RigidTransform([0, 0, Z_G0 + box_depth - size_z / 2]))
        box_size = (0.0, 0.0, size_z)
    elif box_size is not None:
        inertia = SpatialInertia.SolidBoxWithMass(box_mass, *box_size)
        box = plant.AddRigidBody("box", plant.AddModelInstance("box"), inertia)
        plant.RegisterCollisionGeometry(box, RigidTransform(), Box(*box_size), "box_c",
                                        box_properties(box_mu))
        X_WB = RigidTransform([0, 0, Z_G0 + box_depth - box_size[2] / 2])
        if box_fixed:
            plant.WeldFrames(plant.world_frame(), box.body_frame(), X_WB)
        else:
            plant.SetDefaultFloatingBaseBodyPose(box, X_WB)
    if table:
        table_top = Z_G0 + box_depth - box_size[2]
        plant.RegisterCollisionGeometry(
            plant.world_body(), RigidTransform([0, 0, table_top - 0.01]), Box(0.3, 0.3, 0.02),
            "table_c", box_properties(0.5, hydroelastic=False))
    plant.Finalize()
    pneu = builder.AddSystem(PneumaticGripper(initially_closed=initially_closed))
    builder.Connect(plant.get_state_output_port(gripper), pneu.get_jaw_state_input_port())
    builder.Connect(pneu.get_jaw_forces_output_port(), plant.get_actuation_input_port(gripper))
    cmd = builder.AddSystem(ConstantVectorSource([command]))
    builder.Connect(cmd.get_output_port(), pneu.get_command_input_port())
    if lift_profile is not None:
        t, z = (np.asarray(a, float) for a in lift_profile)
        traj = PiecewisePolynomial.CubicShapePreserving(t, z.reshape(1, -1), True)
        source = builder.AddSystem(TrajectorySource(traj, output_derivative_order=1))
        builder.Connect(source.get_output_port(), plant.get_desired_state_input_port(
            plant.GetModelInstanceByName("rig")))
    log = LogVectorOutput(pneu.get_opening_output_port(), builder, publish_period=0.002)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    if initially_closed:
        pc = plant.GetMyContextFromRoot(context)
        for name in ("jaw_left_joint", "jaw_right_joint"):
            plant.GetJointByName(name, gripper).set_translation(pc, GRIPPER.opening_min / 2)
    return Rig(simulator, diagram, plant, pneu, gripper, box, log, context)


@pytest.fixture
def rig_builder():
    return build_rig
