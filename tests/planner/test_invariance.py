"""Invariances: rotating the image or the scene rotates Phi; seeded randomised."""

import math

import numpy as np
import pytest

from systems.planner import CameraIntrinsics, PlanStatus, plan
from systems.planner.synthetic import Box, kinect_noise, render
from tests.planner.helpers import Z_FLOOR, angle_error


def _scene(rng, intrinsics):
    x, y = rng.uniform(-0.06, 0.06, 2)
    yaw = rng.uniform(-math.pi, math.pi)
    box = Box(x, y, rng.uniform(0.02, 0.035), rng.uniform(0.06, 0.08), yaw,
              Z_FLOOR - rng.uniform(0.025, 0.05), Z_FLOOR)
    return box, kinect_noise(render([box], intrinsics, Z_FLOOR), rng)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_rotating_the_image_by_90_deg_rotates_phi(seed):
    rng = np.random.default_rng(seed)
    intrinsics = CameraIntrinsics(580.0, 580.0, 319.5, 239.5, 640, 480)
    box, depth = _scene(rng, intrinsics)
    rotated = np.ascontiguousarray(np.rot90(depth))  # new[i, j] = old[j, W - 1 - i]
    # Old pixel (u, v) -> new (v, W - 1 - u); principal point likewise.
    intr_rot = CameraIntrinsics(580.0, 580.0, intrinsics.cy, intrinsics.width - 1 - intrinsics.cx,
                                intrinsics.height, intrinsics.width)
    a = plan(depth, intrinsics)
    b = plan(rotated, intr_rot)
    assert a.status is PlanStatus.FOUND and b.status is PlanStatus.FOUND
    # A direction (du, dv) becomes (dv, -du): the angle decreases by 90 deg.
    assert math.degrees(angle_error(b.best.phi, a.best.phi - math.pi / 2)) < 1.5
    assert b.best.u == pytest.approx(a.best.v, abs=1.5)
    assert b.best.v == pytest.approx(intrinsics.width - 1 - a.best.u, abs=1.5)
    assert b.best.d_a == pytest.approx(a.best.d_a, abs=0.004)
    assert math.degrees(angle_error(a.best.phi, box.yaw)) < 3.0


@pytest.mark.parametrize("seed", [3, 4, 5])
def test_rotating_the_scene_about_the_view_axis_rotates_phi(intrinsics, seed):
    rng = np.random.default_rng(seed)
    box, depth = _scene(rng, intrinsics)
    alpha = rng.uniform(-math.pi, math.pi)
    c, s = math.cos(alpha), math.sin(alpha)
    turned = Box(c * box.x - s * box.y, s * box.x + c * box.y, box.size_x, box.size_y,
                 box.yaw + alpha, box.z_top, box.z_bottom)
    a = plan(depth, intrinsics)
    b = plan(kinect_noise(render([turned], intrinsics, Z_FLOOR), rng), intrinsics)
    assert math.degrees(angle_error(b.best.phi, a.best.phi + alpha)) < 3.0
    p_a = np.array([[c, -s], [s, c]]) @ a.best.p_CG[:2]
    assert np.hypot(*(p_a - b.best.p_CG[:2])) < 0.004


def test_phi_of_random_elongated_boxes_within_3_deg(intrinsics):
    """Seeded: noisy boxes anywhere in the bin, long side >= 1.8 x the short side."""
    rng = np.random.default_rng(21)
    errors = []
    for _ in range(12):
        w = rng.uniform(0.015, 0.04)
        box = Box(*rng.uniform(-0.1, 0.1, 2), w, w * rng.uniform(1.8, 2.6),
                  rng.uniform(-math.pi, math.pi), Z_FLOOR - rng.uniform(0.025, 0.05), Z_FLOOR)
        result = plan(kinect_noise(render([box], intrinsics, Z_FLOOR), rng), intrinsics)
        assert result.status is PlanStatus.FOUND
        errors.append(math.degrees(angle_error(result.best.phi, box.yaw)))
    assert max(errors) < 3.0
