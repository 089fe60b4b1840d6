"""THIN_WALL: a tall wall too thin for the Kinect to resolve its thickness is not grasped."""

import pytest

from systems.planner import PlannerInputError, PlannerParams, PlanStatus, Verdict, plan
from systems.planner.synthetic import Box, render
from tests.planner.helpers import Z_FLOOR


def _wall(intrinsics, thickness, height, length=0.04):
    return render([Box(0.0, 0.0, thickness, length, 0.0, Z_FLOOR - height, Z_FLOOR)],
                  intrinsics, Z_FLOOR)


def test_a_thin_upright_plate_is_rejected(intrinsics):
    # a 6 mm plate standing 36 mm tall on its edge: measured ~6-8 mm wide, > 2.5 x as tall
    depth = _wall(intrinsics, 0.006, 0.036)
    free = plan(depth, intrinsics, params=PlannerParams(thin_wall_width=None))
    assert free.status is PlanStatus.FOUND and free.best.width < 0.016
    checked = plan(depth, intrinsics)
    assert checked.status is PlanStatus.NO_CANDIDATE
    assert Verdict.THIN_WALL in [h.verdict for h in checked.hypotheses]


@pytest.mark.parametrize("size", [(0.014, 0.018), (0.024, 0.048), (0.010, 0.020)])
def test_stout_parts_are_kept(intrinsics, size):
    # a 14 mm bar 18 mm high (a rod on its side), a 24 mm brick standing 48 mm tall (wider
    # than thin_wall_width), a 10 mm bar 20 mm high (less than 2.5 x its width)
    thickness, height = size
    result = plan(_wall(intrinsics, thickness, height, 0.06), intrinsics)
    assert result.status is PlanStatus.FOUND
    assert result.best.width == pytest.approx(thickness, abs=0.004)


@pytest.mark.parametrize("name, bad", [("thin_wall_width", 0.0), ("thin_wall_width", "1 cm"),
                                       ("thin_wall_aspect", -1.0),
                                       ("thin_wall_aspect", float("inf"))])
def test_thin_wall_parameters_are_validated(name, bad):
    with pytest.raises(PlannerInputError, match=name):
        PlannerParams(**{name: bad})
