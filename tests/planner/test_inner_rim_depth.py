"""B7: inner grasps measure epsilon_p from the top of the rim beside the closed jaws
(``PlannerParams.inner_rim_depth``), not from the reference height z_ref.

z_ref is the 25 % quantile of the kernel's annulus around the hole: next to a taller
neighbour, or on a tilted ring, it lies above the rim the jaws enter, so a pose whose free
depth d_a beyond z_ref passes epsilon_p may put the tips only a few mm into the ring
(B6: seed 43's first attempt, tips 2.7 mm into the 20 mm ring, lost on the depart).
"""

import numpy as np
import pytest

from diagrams.station import INNER_RIM_DEPTH, inner_planning_gripper
from models.specs import GRIPPER, PISTON_ROD
from systems.planner import GraspMode, PlannerParams, PlanStatus, plan
from systems.planner.evaluate import _rim_depth
from systems.planner.synthetic import Ring, render
from systems.planner.types import CameraIntrinsics
from tests.planner.helpers import Z_FLOOR

TOP = Z_FLOOR - PISTON_ROD.ring_thickness  # depth of the ring's top face [m]
COLLAR = 0.010  # the raised outer part of the ring: its top this far above the rim [m]
EPS = GRIPPER.epsilon_p_inner


def _params(on: bool) -> PlannerParams:
    return PlannerParams(mode=GraspMode.INNER, epsilon_p=EPS, inner_rim_depth=on)


def _stepped_ring(plug_below_rim: float):
    """The rod's big-end ring lying flat on the floor, its outer part (r 24.5-28 mm, beyond
    the cell's 24 mm inner reach) raised by COLLAR (a third of the kernel's annulus: z_ref
    is the collar's top), and a plug in the bore whose top lies ``plug_below_rim`` below the
    rim beside the jaws [m]: the tips go down to the plug, that far into the rim."""
    r_out, r_bore = PISTON_ROD.big_end_od / 2, PISTON_ROD.big_end_bore / 2
    return [Ring(0.0, 0.0, r_out, r_bore, TOP, Z_FLOOR),
            Ring(0.0, 0.0, r_out, 0.0245, TOP - COLLAR, TOP),
            Ring(0.0, 0.0, r_bore - 0.0015, 0.0, TOP + plug_below_rim, Z_FLOOR)]


def _plan(plug_below_rim: float, on: bool):
    intr = CameraIntrinsics.kinect()
    depth = render(_stepped_ring(plug_below_rim), intr, Z_FLOOR)
    return plan(depth, intr, gripper=inner_planning_gripper(GRIPPER), params=_params(on))


def test_the_cell_measures_the_depth_at_the_rim():
    assert INNER_RIM_DEPTH
    assert PlannerParams().inner_rim_depth is False  # off unless asked for


def test_tips_short_of_epsilon_into_the_rim_are_rejected():
    below = EPS - 0.002  # 8 mm into the rim; d_a from the collar's top is 18 mm
    old = _plan(below, on=False)
    assert old.status is PlanStatus.FOUND  # measured from z_ref (the collar) it passes
    assert old.best.z == pytest.approx(TOP - COLLAR, abs=0.002)
    assert old.best.d_a > EPS + COLLAR / 2
    tips = old.best.z + old.best.approach_depth
    assert tips - TOP == pytest.approx(below, abs=0.002)  # but only 8 mm into the rim
    assert _plan(below, on=True).status is not PlanStatus.FOUND


def test_tips_epsilon_into_the_rim_are_kept():
    deep = EPS + 0.003  # 13 mm into the rim
    old, new = _plan(deep, on=False), _plan(deep, on=True)
    assert new.status is PlanStatus.FOUND
    assert np.allclose(new.best.p_CG, old.best.p_CG)
    assert new.best.approach_depth == old.best.approach_depth
    assert new.best.z + new.best.approach_depth - TOP > EPS


def test_rim_depth_is_the_lower_sides_top():
    xg = np.tile(np.linspace(-0.03, 0.03, 61), (3, 1))
    strip = np.ones_like(xg, dtype=bool)
    valid = np.ones_like(strip)
    D = np.full(xg.shape, 1.0)  # the bore: deeper than the tips
    D[:, xg[0] > 0.018] = 0.95  # right wall's top
    D[:, xg[0] < -0.018] = 0.96  # left wall's top, 10 mm lower
    D[1, xg[1] < -0.020] = 0.94  # a higher pixel on the left
    assert _rim_depth(D, valid, xg, strip, 0.99, 0.0145, 0.024) == pytest.approx(0.95)
    # the left side's pixels beyond the reach do not count
    assert _rim_depth(D, valid, xg, strip, 0.99, 0.0145, 0.0195) == pytest.approx(0.96)
    # no wall above the tips on one side: the tips stay above it
    assert _rim_depth(D, valid, xg, strip, 0.955, 0.0145, 0.0195) is None
    # invalid pixels are not a wall
    assert _rim_depth(D, valid & (xg > 0), xg, strip, 0.99, 0.0145, 0.024) is None
