"""B6: the cell plans inner grasps for the known rod's bore only (``inner_planning_gripper``).

With the gripper's full 65 mm opening an inner grasp's walls may stand up to 44.5 mm from
the jaws' centre: a gap between parts passes as a "hole".  The cell's planner gripper
reaches only the bore's radius plus ``INNER_WALL_MARGIN``: the rod's bore is still found,
the wide basin is not.
"""

import dataclasses
import math

import pytest

from diagrams.station import (
    INNER_WALL_MARGIN,
    CellOptionsError,
    inner_planning_gripper,
)
from models.specs import GRIPPER, PISTON_ROD
from systems.planner import GraspMode, PlannerParams, PlanStatus, plan
from systems.planner.synthetic import Box, piston_rod, render
from systems.planner.types import CameraIntrinsics
from tests.planner.helpers import Z_FLOOR

PARAMS = PlannerParams(mode=GraspMode.INNER, epsilon_p=GRIPPER.epsilon_p_inner)


def _basin(inner: float, height: float = PISTON_ROD.ring_thickness):
    """Four 14 mm wide bars (a rod's shank width) around a square ``inner`` wide [m]."""
    top, w = Z_FLOOR - height, PISTON_ROD.shank_width
    off, long = (inner + w) / 2, inner + 2 * w
    return [Box(0.0, off, long, w, 0.0, top, Z_FLOOR), Box(0.0, -off, long, w, 0.0, top, Z_FLOOR),
            Box(off, 0.0, w, inner, 0.0, top, Z_FLOOR), Box(-off, 0.0, w, inner, 0.0, top, Z_FLOOR)]


def test_the_planning_gripper_reaches_the_bore_plus_the_margin():
    g = inner_planning_gripper(GRIPPER)
    assert g.opening_max / 2 + g.jaw_size[0] == pytest.approx(
        PISTON_ROD.big_end_bore / 2 + INNER_WALL_MARGIN)
    assert (g.opening_min, g.jaw_size, g.palm_size) == \
        (GRIPPER.opening_min, GRIPPER.jaw_size, GRIPPER.palm_size)
    with pytest.raises(CellOptionsError, match="inner planning opening"):
        inner_planning_gripper(GRIPPER, margin=-0.02)
    # a gripper whose full opening reaches less far keeps its own
    small = dataclasses.replace(GRIPPER, opening_max=0.015)
    assert inner_planning_gripper(small).opening_max == 0.015


@pytest.mark.parametrize("yaw", [0.0, 0.6, -2.0])
def test_the_rods_bore_is_still_planned(yaw):
    intr = CameraIntrinsics.kinect()
    depth = render(piston_rod(0.01, -0.02, yaw, Z_FLOOR, PISTON_ROD), intr, Z_FLOOR)
    res = plan(depth, intr, gripper=inner_planning_gripper(GRIPPER), params=PARAMS)
    assert res.status is PlanStatus.FOUND
    p = res.best.p_CG
    assert math.hypot(p[0] - 0.01, p[1] + 0.02) < 0.003  # in the big-end bore


def test_a_gap_wider_than_the_bore_is_not_planned():
    intr = CameraIntrinsics.kinect()
    depth = render(_basin(0.060), intr, Z_FLOOR)
    # the full opening plans the closed jaws into the 60 mm basin (walls 30 mm out) ...
    wide = plan(depth, intr, gripper=GRIPPER, params=PARAMS)
    assert wide.status is PlanStatus.FOUND
    assert math.hypot(*wide.best.p_CG[:2]) < 0.01
    # ... the cell's planning gripper does not: its walls must stand within 24 mm
    res = plan(depth, intr, gripper=inner_planning_gripper(GRIPPER), params=PARAMS)
    assert res.status is not PlanStatus.FOUND
