"""The cell's outer-grasp planning gripper (diagrams.outer_grasp): jaws with a margin."""

import numpy as np
import pytest

from diagrams.outer_grasp import (
    OuterGraspMarginError,
    OuterGraspMargins,
    OuterMotion,
    outer_primitive_config,
    planning_gripper,
)
from models.specs import GRIPPER
from systems.planner import plan
from systems.planner.synthetic import Box, Ring, render
from tests.planner.helpers import Z_FLOOR


def _jaw_footprint(g):
    """|x_G| range and |y_G| half-width of one open jaw [m]."""
    return (g.opening_max / 2.0, g.opening_max / 2.0 + g.jaw_size[0]), g.jaw_size[1] / 2.0


def test_planned_jaws_contain_the_real_ones_with_the_margin():
    m = OuterGraspMargins(margin_x=0.003, margin_y=0.004)
    g = planning_gripper(GRIPPER, m)
    (lo, hi), hy = _jaw_footprint(GRIPPER)
    (plo, phi_), phy = _jaw_footprint(g)
    assert plo == pytest.approx(lo - m.margin_x)  # inner face moved towards the object
    assert phi_ == pytest.approx(hi)  # outer face kept
    assert phy == pytest.approx(hy + m.margin_y)
    assert g.opening_max == pytest.approx(GRIPPER.opening_max - 2 * m.margin_x)
    # nothing else of the gripper changes (the jaw length decides the approach depth)
    assert g.jaw_size[2] == GRIPPER.jaw_size[2] and g.palm_size == GRIPPER.palm_size
    assert g.opening_min == GRIPPER.opening_min
    zero = planning_gripper(GRIPPER, OuterGraspMargins(0.0, 0.0))
    assert zero == GRIPPER


@pytest.mark.parametrize("kwargs", [{"margin_x": -0.001}, {"margin_y": float("nan")},
                                    {"margin_x": 0.031}])
def test_bad_margins_are_rejected_with_the_quantity(kwargs):
    with pytest.raises(OuterGraspMarginError, match="margin_x|margin_y"):
        planning_gripper(GRIPPER, OuterGraspMargins(**kwargs))


def _at_centre(result, intrinsics, phi=None):
    return [p for p in result.poses
            if np.hypot(p.u - intrinsics.cx, p.v - intrinsics.cy) < 4
            and (phi is None or abs(np.sin(p.phi - phi)) < 0.2)]


def test_object_nearly_as_wide_as_the_opening_is_left_to_the_margin(intrinsics):
    # An upright 61 mm disc for a 65 mm opening: the real jaws' exact check passes it
    # (2 mm a side, about one Kinect pixel at 1.1 m); with 3 mm margins it is not taken.
    margin = planning_gripper(GRIPPER, OuterGraspMargins(0.003, 0.003))
    wide = render([Ring(0.0, 0.0, 0.0305, 0.0, Z_FLOOR - 0.03, Z_FLOOR)], intrinsics, Z_FLOOR)
    exact = plan(wide, intrinsics)
    assert _at_centre(exact, intrinsics) and exact.best.width > 0.060
    assert not plan(wide, intrinsics, gripper=margin).poses
    # a 55 mm disc is still taken with the margin, at its centre
    ok = plan(render([Ring(0.0, 0.0, 0.0275, 0.0, Z_FLOOR - 0.03, Z_FLOOR)], intrinsics,
                     Z_FLOOR), intrinsics, gripper=margin)
    assert _at_centre(ok, intrinsics) and ok.best.width < GRIPPER.opening_max - 0.006


@pytest.mark.parametrize("edge, blocked", [(0.009, True), (0.012, False)])
def test_neighbour_just_outside_the_jaw_strip_blocks_the_margin_jaws(intrinsics, edge,
                                                                     blocked):
    # A 25 x 40 mm object, 25 mm high (jaws along x: phi = 0), and a 45 mm high neighbour
    # under one jaw's x range whose edge lies ``edge`` from the grasp line along G_y: 9 mm
    # is 2 mm outside the real jaws' 7 mm half-width but inside the 10 mm of the margin
    # jaws; 12 mm is outside both.
    obj = Box(0.0, 0.0, 0.025, 0.040, 0.0, Z_FLOOR - 0.025, Z_FLOOR)
    block = Box(0.039, edge + 0.015, 0.014, 0.030, 0.0, Z_FLOOR - 0.045, Z_FLOOR)
    depth = render([obj, block], intrinsics, Z_FLOOR)
    assert _at_centre(plan(depth, intrinsics), intrinsics, phi=0.0)
    margin = planning_gripper(GRIPPER, OuterGraspMargins(0.003, 0.003))
    at = _at_centre(plan(depth, intrinsics, gripper=margin), intrinsics, phi=0.0)
    assert bool(at) is not blocked


def test_outer_motion_sets_the_primitives_it_names():
    from systems.motion.primitives import PrimitiveConfig

    default = PrimitiveConfig()
    assert outer_primitive_config(OuterMotion()) == default  # the defaults: unchanged
    gentle = outer_primitive_config(OuterMotion(0.4, 0.25, 0.5))
    assert (gentle.transfer_limit_scale, gentle.depart_speed, gentle.blend_share) == \
        (0.4, 0.25, 0.5)
    # everything else (heights, tolerances) as the defaults
    assert gentle.depart_height == default.depart_height
    assert gentle.line_tol == default.line_tol
