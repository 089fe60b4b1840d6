"""The lever of an outer grasp: G to the centroid of the object's visible top along G_y."""

import numpy as np
import pytest

from systems.planner import PlannerInputError, PlannerParams, PlanStatus, Verdict, plan
from systems.planner.synthetic import Box, render
from tests.planner.helpers import Z_FLOOR

BAR_X, BAR_Y = 0.02, -0.01  # centre of a 30 x 240 mm bar, 20 mm high [m]


def _bar_depth(intrinsics, extra=()):
    bar = Box(BAR_X, BAR_Y, 0.03, 0.24, 0.0, Z_FLOOR - 0.02, Z_FLOOR)
    return render([bar, *extra], intrinsics, Z_FLOOR)


def _expected_lever(pose) -> float:
    """The bar's centre relative to G, along G_y = (-sin phi, cos phi) in C."""
    dx, dy = BAR_X - pose.p_CG[0], BAR_Y - pose.p_CG[1]
    return -np.sin(pose.phi) * dx + np.cos(pose.phi) * dy


def test_the_lever_is_the_offset_to_the_bars_centre_along_the_jaws(intrinsics):
    result = plan(_bar_depth(intrinsics), intrinsics, params=PlannerParams(max_poses=20))
    assert result.status is PlanStatus.FOUND and len(result.poses) >= 4
    levers = [p.lever for p in result.poses]
    # the matched filter's first maxima lie at the bar's ends, ~90 mm from its centre
    assert max(abs(x) for x in levers) > 0.08
    for pose in result.poses:  # within two Kinect pixels (1.85 mm each) of the geometry
        assert pose.lever == pytest.approx(_expected_lever(pose), abs=0.004)
        assert pose.as_dict()["lever"] == pytest.approx(pose.lever)


def test_max_lever_rejects_the_grasps_far_from_the_centre(intrinsics):
    free = plan(_bar_depth(intrinsics), intrinsics, params=PlannerParams(max_poses=20))
    limited = plan(_bar_depth(intrinsics), intrinsics,
                   params=PlannerParams(max_poses=20, max_lever=0.04, recentre=False))
    assert limited.status is PlanStatus.FOUND
    assert all(abs(p.lever) <= 0.04 for p in limited.poses)
    off = [h for h in limited.hypotheses if h.verdict is Verdict.OFF_CENTRE]
    assert len(off) == sum(abs(p.lever) > 0.04 for p in free.poses) > 0
    # the first pose is no longer at the bar's end
    assert abs(free.best.lever) > 0.04 >= abs(limited.best.lever)


def test_an_off_centre_grasp_is_moved_to_the_centroid(intrinsics):
    free = plan(_bar_depth(intrinsics), intrinsics)  # Algorithm 1: the first maximum
    moved = plan(_bar_depth(intrinsics), intrinsics, params=PlannerParams(max_lever=0.04))
    assert abs(free.best.lever) > 0.08  # at the bar's end
    # the same first hypothesis, evaluated again at the bar's centre: accepted there
    assert moved.hypotheses[0].verdict is Verdict.ACCEPTED and len(moved.hypotheses) == 1
    assert abs(moved.best.lever) < 0.005
    assert moved.best.p_CG[0] == pytest.approx(BAR_X, abs=0.003)
    assert moved.best.p_CG[1] == pytest.approx(BAR_Y, abs=0.004)
    assert moved.best.width == pytest.approx(0.03, abs=0.004)


def test_the_lever_does_not_join_a_neighbour_across_a_depth_jump(intrinsics):
    # a taller block touching the bar's end (a 15 mm step > edge_jump) is not part of it
    block = Box(BAR_X, BAR_Y + 0.12 + 0.03, 0.06, 0.06, 0.0, Z_FLOOR - 0.035, Z_FLOOR)
    result = plan(_bar_depth(intrinsics, [block]), intrinsics,
                  params=PlannerParams(max_poses=20))
    on_bar = [p for p in result.poses if abs(p.p_CG[2] - (Z_FLOOR - 0.02)) < 0.003]
    assert on_bar
    for pose in on_bar:
        assert pose.lever == pytest.approx(_expected_lever(pose), abs=0.004)


@pytest.mark.parametrize("bad", [0.0, -0.01, float("nan"), "5 cm", True])
def test_max_lever_must_be_a_positive_length(bad):
    with pytest.raises(PlannerInputError, match="max_lever"):
        PlannerParams(max_lever=bad)


def test_a_neighbour_at_the_same_level_counts_only_between_the_jaws(intrinsics):
    # a second bar, 20 mm high too, touching the first one's end at a right angle: the
    # depth cannot separate them, but only its 65 mm (the open jaws) across the first
    # bar's axis enter the lever, not its whole 240 mm
    cross = Box(BAR_X + 0.015 + 0.12, BAR_Y + 0.105, 0.24, 0.03, 0.0, Z_FLOOR - 0.02,
                Z_FLOOR)
    result = plan(_bar_depth(intrinsics, [cross]), intrinsics,
                  params=PlannerParams(max_poses=20))
    on_bar = [p for p in result.poses if abs(p.p_CG[0] - BAR_X) < 0.005
              and abs(p.p_CG[1] - BAR_Y) < 0.06 and abs(np.sin(p.phi)) < 0.1]
    assert on_bar
    for pose in on_bar:  # the crossing bar's 32.5 x 30 mm inside the strip pulls a little
        assert abs(pose.lever - _expected_lever(pose)) < 0.015
