"""Probe (session 22, issue 6): the cost of a held part with Drake's CENIC integrator against
the cell's discrete SAP plant, on the same small scene.

The scene: the RX60 + gripper of the cell (``diagrams.robot_plant``), the arm held by in-plant
PD at ``HOLD_Q`` with sinusoids on J4..J6 (like the transfer's excitation), the pneumatic
gripper closing on a free 14 mm steel block between the jaws.  It reports the CPU per 2 ms of
simulated time after the grasp has settled, and the block's slip relative to the palm.

    python results/session22/cenic_probe.py sap        # the cell's plant: discrete, SAP, 2 ms
    python results/session22/cenic_probe.py cenic      # continuous plant, CENIC, fixed 2 ms
    python results/session22/cenic_probe.py cenic-ec   # CENIC, error-controlled (ACCURACY env)
"""

import json
import os
import sys
import time
from dataclasses import replace

import numpy as np
from pydrake.geometry import Box
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import AddMultibodyPlant
from pydrake.multibody.tree import SpatialInertia, UnitInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem

from diagrams.plant_config import PART_CONTACT, proximity_properties
from diagrams.robot_plant import (
    HOLD_KD,
    HOLD_KP,
    HOLD_Q,
    Parser,
    add_robot,
    default_plant_config,
    set_arm_pd_gains,
)

DT = 0.002
PART = os.environ.get("PART", "block")  # "block" (outer grasp) or "rod" (inner grasp)
AMP = np.array([0.0, 0.0, 0.0, 0.09, 0.07, 0.11])  # [rad]
FREQ = np.array([1.0, 1.0, 1.0, 1.5, 2.0, 2.5])  # [Hz]


class Excitation(LeafSystem):
    def __init__(self):
        super().__init__()
        self.DeclareVectorOutputPort("x_d", 12, self._calc)

    def _calc(self, context, out):
        t = context.get_time()
        w = 2 * np.pi * FREQ
        ramp = min(1.0, max(0.0, t - 0.6))  # start after the grasp has closed
        q = np.asarray(HOLD_Q) + ramp * AMP * np.sin(w * t)
        v = ramp * AMP * w * np.cos(w * t)
        out.SetFromVector(np.concatenate([q, v]))


class Jaws(LeafSystem):
    """A constant closing force on each jaw (the pneumatic cylinder's, 60 N limit)."""

    def __init__(self, force):
        super().__init__()
        self.DeclareVectorOutputPort("u", 2, lambda c, o: o.SetFromVector([-force, -force]))


def build(kind):
    config = default_plant_config()
    config.time_step = DT if kind == "sap" else 0.0
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(config, builder)
    robot = add_robot(plant, Parser(plant))
    rod = PART == "rod"
    if rod:  # the cell's piston rod, rigid as in the cell, its big-end bore on the jaws
        rod_model = Parser(plant).AddModels("models/parts/piston_rod.sdf")[0]
        block = plant.get_body(plant.GetBodyIndices(rod_model)[0])
    else:
        block = plant.AddRigidBody("block", plant.AddModelInstance("block"), SpatialInertia(
            0.2, np.zeros(3), UnitInertia.SolidBox(0.014, 0.03, 0.03)))
        props = proximity_properties(replace(PART_CONTACT, hydroelastic="rigid"))  # as the cell's
        plant.RegisterCollisionGeometry(block, RigidTransform(), Box(0.014, 0.03, 0.03), "c",
                                        props)
    set_arm_pd_gains(plant, robot, kp=np.full(6, HOLD_KP), kd=np.full(6, HOLD_KD))
    if os.environ.get("COUPLER") == "1":  # as the cell (a discrete plant only)
        plant.AddCouplerConstraint(robot.jaw_joints[0], robot.jaw_joints[1], 1.0, 0.0)
    plant.Finalize()
    if rod:
        from diagrams.station import KNOWN_MODE_PAD_MODULUS, make_parts_rigid, set_jaw_pad_modulus
        make_parts_rigid(plant, scene_graph, [rod_model])
        set_jaw_pad_modulus(plant, scene_graph, robot, KNOWN_MODE_PAD_MODULUS)
    plant.SetDefaultPositions(robot.rx60, np.asarray(HOLD_Q, float))
    plant.SetDefaultPositions(robot.gripper, [0.0025, 0.0025] if rod else [0.012, 0.012])
    ctx = plant.CreateDefaultContext()
    X_WP = plant.CalcRelativeTransform(ctx, plant.world_frame(), robot.gripper_frame)
    X_WB0 = X_WP @ (RigidTransform(RotationMatrix.MakeZRotation(np.pi / 2), [0, 0, -0.015])
                    if rod else RigidTransform([0, 0, -0.02]))
    exc = builder.AddSystem(Excitation())
    builder.Connect(exc.get_output_port(), plant.get_desired_state_input_port(robot.rx60))
    force = float(os.environ.get("FORCE", "40"))
    jaws = builder.AddSystem(Jaws(-force if rod else force))  # inner grasp: the jaws open
    builder.Connect(jaws.get_output_port(), plant.get_actuation_input_port(robot.gripper))
    return builder.Build(), plant, robot, block, X_WB0


def main():
    kind = sys.argv[1] if len(sys.argv) > 1 else "sap"
    if kind not in ("sap", "cenic", "cenic-ec"):
        raise SystemExit(f"kind must be sap, cenic or cenic-ec, got {kind!r}")
    diagram, plant, robot, block, X_WB0 = build(kind)
    sim = Simulator(diagram)
    root = sim.get_mutable_context()
    plant.SetFreeBodyPose(plant.GetMyMutableContextFromRoot(root), block, X_WB0)
    if kind.startswith("cenic"):
        from pydrake.systems.analysis import ApplySimulatorConfig, SimulatorConfig
        ApplySimulatorConfig(SimulatorConfig(
            integration_scheme="cenic", max_step_size=float(os.environ.get("MAXSTEP", DT)),
            accuracy=float(os.environ.get("ACCURACY", "1e-3")),
            use_error_control=kind == "cenic-ec"), sim)
    sim.Initialize()
    ctx = sim.get_mutable_context()
    pctx = plant.GetMyContextFromRoot(ctx)

    def block_in_palm():
        X_WP = plant.CalcRelativeTransform(pctx, plant.world_frame(), robot.gripper_frame)
        return (X_WP.inverse() @ plant.EvalBodyPoseInWorld(pctx, block)).translation()

    sim.AdvanceTo(0.6)
    p0 = block_in_palm()
    span = float(os.environ.get("SPAN", "2.0"))
    c0 = time.process_time()
    sim.AdvanceTo(0.6 + span)
    cpu = time.process_time() - c0
    slip = np.linalg.norm(block_in_palm() - p0)
    out = {"kind": kind, "cpu_ms_per_2ms": round(1e3 * cpu / (span / DT), 3),
           "rtf": round(span / cpu, 3), "block_slip_mm": round(1e3 * slip, 3),
           "block_in_palm_mm": [round(1e3 * x, 2) for x in block_in_palm()]}
    if kind.startswith("cenic"):
        out["steps"] = sim.get_integrator().get_num_steps_taken()
    print(json.dumps(out))


if __name__ == "__main__":
    main()
