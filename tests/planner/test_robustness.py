"""Robustness: bad images give a status, never an exception; spikes and holes are not
surfaces."""

import numpy as np
import pytest

from systems.planner import (
    CameraIntrinsics,
    PlannerInputError,
    PlannerParams,
    PlannerTypeError,
    PlanStatus,
    plan,
)
from systems.planner.synthetic import Box, render
from tests.planner.helpers import Z_FLOOR

SHAPE = (480, 640)


@pytest.mark.parametrize("name, depth", [
    ("all nan", np.full(SHAPE, np.nan, np.float32)),
    ("all zero", np.zeros(SHAPE, np.float32)),
    ("all inf", np.full(SHAPE, np.inf)),
    ("uint16 millimetres", np.full(SHAPE, 1090, np.uint16)),
    ("int32", np.ones(SHAPE, np.int32)),
    ("bool", np.ones(SHAPE, bool)),
    ("complex", np.ones(SHAPE, complex)),
    ("rgb shape", np.ones(SHAPE + (3,), np.float32)),
    ("1-d", np.ones(640 * 480, np.float32)),
    ("4-d", np.ones((1,) + SHAPE + (1,), np.float32)),
    ("wrong size", np.ones((240, 320), np.float32)),
    ("a list", [[1.0, 1.0], [1.0, 1.0]]),
    ("none", None),
])
def test_invalid_input_gives_status(intrinsics, name, depth):
    result = plan(depth, intrinsics)
    assert result.status is PlanStatus.INVALID_INPUT, name
    assert result.message and not result.poses


def test_constant_image_has_no_candidate(intrinsics):
    result = plan(np.full(SHAPE, 1.0, np.float32), intrinsics)
    assert result.status is PlanStatus.NO_CANDIDATE and not result.hypotheses


def test_single_pixel_spikes_are_not_surfaces(intrinsics):
    rng = np.random.default_rng(3)
    floor = np.full(SHAPE, Z_FLOOR, np.float32)
    rows, cols = rng.integers(0, SHAPE[0], 300), rng.integers(0, SHAPE[1], 300)
    spiky = floor.copy()
    spiky[rows, cols] = rng.uniform(0.3, 0.9, 300)  # near "surfaces" one pixel wide
    assert plan(spiky, intrinsics).status is PlanStatus.NO_CANDIDATE
    # Spikes on top of a real object do not move its pose.
    box = Box(0.01, 0.02, 0.03, 0.06, 0.4, Z_FLOOR - 0.04, Z_FLOOR)
    clean = render([box], intrinsics, Z_FLOOR)
    dirty = clean.copy()
    dirty[rows, cols] = rng.uniform(0.3, 0.9, 300)
    a, b = plan(clean, intrinsics), plan(dirty, intrinsics)
    assert b.status is PlanStatus.FOUND
    np.testing.assert_allclose(b.best.p_CG, a.best.p_CG, atol=0.002)


def test_invalid_pixels_are_not_surfaces(intrinsics):
    box = Box(0.0, 0.0, 0.03, 0.06, 0.0, Z_FLOOR - 0.04, Z_FLOOR)
    depth = render([box], intrinsics, Z_FLOOR)
    holes = depth.copy()
    holes[:, :200] = 0.0  # no data (0) and NaN far from the box: ignored, not obstacles
    holes[:100] = np.nan
    holes[400:, 400:] = np.inf
    a, b = plan(depth, intrinsics), plan(holes, intrinsics)
    assert b.status is PlanStatus.FOUND
    np.testing.assert_allclose(b.best.p_CG, a.best.p_CG, atol=1e-3)
    # A hole of zeros shaped like an object is never a pose.
    zeros = np.full(SHAPE, Z_FLOOR, np.float32)
    zeros[220:260, 300:330] = 0.0
    assert plan(zeros, intrinsics).status is PlanStatus.NO_CANDIDATE


def test_height_times_width_mismatch_and_roi_outside(intrinsics):
    params = PlannerParams(roi=(700, 500, 800, 600))
    result = plan(np.full(SHAPE, 1.0, np.float32), intrinsics, params=params)
    assert result.status is PlanStatus.INVALID_INPUT and "roi" in result.message


def test_typed_errors():
    with pytest.raises(PlannerInputError, match="fx, fy"):
        CameraIntrinsics(-1.0, 580.0, 319.5, 239.5, 640, 480)
    with pytest.raises(PlannerTypeError, match="cx"):
        CameraIntrinsics(580.0, 580.0, "319.5", 239.5, 640, 480)
    with pytest.raises(PlannerInputError, match="width"):
        CameraIntrinsics(580.0, 580.0, 319.5, 239.5, 0, 480)
    with pytest.raises(PlannerInputError, match="max_poses"):
        PlannerParams(max_poses=0)
    with pytest.raises(PlannerInputError, match="epsilon_p"):
        PlannerParams(epsilon_p=-0.01)
    with pytest.raises(PlannerInputError, match="roi"):
        PlannerParams(roi=(10, 10, 5, 20))
    with pytest.raises(PlannerInputError, match="line_fit"):
        PlannerParams(line_fit="hough")
    with pytest.raises(PlannerTypeError, match="mode"):
        PlannerParams(mode=3)
    with pytest.raises(ValueError):
        PlannerParams(mode="sideways")
