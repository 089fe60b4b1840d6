"""GraspClue latches the clue points when an approach starts and holds them while newer
depth images come in; the supervisor's grasp_plan output counts approach starts."""

from __future__ import annotations

import math

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.analysis import Simulator
from pydrake.systems.sensors import ImageDepth32F

from models.specs import LAYOUT
from systems.inertial.clue import grasp_clue_points
from systems.planner.types import CameraIntrinsics
from systems.supervisor.grasp_clue import GraspClue
from systems.supervisor.state import GraspPlan

K = CameraIntrinsics(200.0, 200.0, 79.5, 59.5, 160, 120)
X_WC = RigidTransform(RotationMatrix.MakeXRotation(math.pi), LAYOUT.p_WC)
FLOOR_DEPTH = LAYOUT.p_WC[2] - LAYOUT.bin_floor_top_z


def image(u0, v0, u1, v1, height=0.03):
    """The bin floor with a block of pixels (a part) ``height`` above it."""
    img = ImageDepth32F(K.width, K.height)
    d = np.full((K.height, K.width), FLOOR_DEPTH, dtype=np.float32)
    d[v0:v1, u0:u1] = FLOOR_DEPTH - height
    img.mutable_data[:, :, 0] = d
    return img


def X_WG_at(u, v):
    """G looking down at the floor point seen at pixel (u, v)."""
    z = FLOOR_DEPTH
    p_C = np.array([(u - K.cx) / K.fx * z, (v - K.cy) / K.fy * z, z])
    return RigidTransform(RotationMatrix.MakeXRotation(math.pi), X_WC @ p_C)


def test_grasp_clue_latches_at_each_approach_start():
    system = GraspClue(K)
    context = system.CreateDefaultContext()
    first = image(70, 55, 100, 62)
    X_WG = X_WG_at(85, 58)
    system.depth_input.FixValue(context, first)
    system.X_WC_input.FixValue(context, X_WC)
    system.plan_input.FixValue(context, GraspPlan())
    sim = Simulator(system, context)
    sim.AdvanceTo(0.01)
    assert system.clue_output.Eval(context).shape == (0, 2)  # no approach yet

    system.plan_input.FixValue(context, GraspPlan(1, X_WG.GetAsMatrix4()))
    sim.AdvanceTo(0.02)
    clue = system.clue_output.Eval(context)
    expected = grasp_clue_points(first, K, X_WC, X_WG)
    assert len(clue) > 50  # (all 30 x 7 of the block: checked below)
    np.testing.assert_array_equal(clue, expected)
    assert system.latched(context)[0] == 1

    # the next image (the part is gone, another moved in) arrives during the transfer:
    # the clue of this grasp stays
    second = image(55, 40, 68, 47)
    system.depth_input.FixValue(context, second)
    sim.AdvanceTo(0.5)
    np.testing.assert_array_equal(system.clue_output.Eval(context), expected)

    # the next approach latches the new image around its grasp
    X_WG2 = X_WG_at(61, 43)
    system.plan_input.FixValue(context, GraspPlan(2, X_WG2.GetAsMatrix4()))
    sim.AdvanceTo(0.51)
    clue2 = system.clue_output.Eval(context)
    np.testing.assert_array_equal(clue2, grasp_clue_points(second, K, X_WC, X_WG2))
    assert len(expected) == 30 * 7 and len(clue2) == 13 * 7  # each block's pixels


def test_supervisor_grasp_plan_counts_approach_starts():
    """The fake cell of test_logic: an empty grasp, its retry, then a success."""
    from test_logic import DT, FakeCell, FakeTruth

    from systems.supervisor.logic import CycleLogic, Targets
    from systems.supervisor.state import EndReason, SupervisorConfig, SupervisorState

    x, y = LAYOUT.drop_bin_center_xy
    logic = CycleLogic(SupervisorConfig(mode="unknown", grasp="outer", max_cycles=1),
                       Targets(np.eye(4), np.array([x, y, 0.13])))
    cell, s, truth, t = FakeCell(empty_grasps=1), SupervisorState(), FakeTruth(), 0.0
    starts = []
    while t < 30.0 and s.end is EndReason.RUNNING:
        prev = s
        s = logic.step(s, cell.inputs(t, s, truth))
        if s.grasp_plan.seq != prev.grasp_plan.seq:
            starts.append((s.grasp_plan, s.phase.value, prev.plan, s.plan))
        t += DT
    assert s.end is EndReason.CYCLES_DONE
    assert [g.seq for g, *_ in starts] == [1, 2]  # one per approach
    for g, phase, plan, plan_after in starts:
        assert phase == "approach"
        np.testing.assert_array_equal(g.X_WG, plan.pose.X_WG_grasp.GetAsMatrix4())
        assert plan_after is None  # the plan in use was cleared; grasp_plan keeps it
    assert s.grasp_plan.seq == 2
