"""Known answers on synthetic depth images (exact ray casting, optional Kinect-like noise)."""

import math

import numpy as np
import pytest

from models.specs import GRIPPER, PISTON_ROD
from systems.planner import GraspMode, PlannerParams, PlanStatus, plan
from systems.planner.synthetic import Box, LyingCylinder, Ring, kinect_noise, piston_rod, render
from tests.planner.helpers import Z_FLOOR, angle_error


def _px(intrinsics, z):
    return z / intrinsics.fx  # metric pixel size at depth z [m]


@pytest.mark.parametrize("noisy", [False, True])
def test_box_pose_at_centre_phi_across_long_axis(intrinsics, X_WC, noisy):
    x, y, yaw, height = 0.03, -0.02, 0.6, 0.04
    box = Box(x, y, 0.03, 0.07, yaw, Z_FLOOR - height, Z_FLOOR)  # long axis = box y
    depth = render([box], intrinsics, Z_FLOOR)
    if noisy:
        depth = kinect_noise(depth, np.random.default_rng(11))
    result = plan(depth, intrinsics, X_WC, GRIPPER, PlannerParams())
    assert result.status is PlanStatus.FOUND
    best = result.best
    px = _px(intrinsics, Z_FLOOR - height)
    assert np.hypot(best.p_CG[0] - x, best.p_CG[1] - y) < (2.0 if noisy else 1.0) * px
    assert math.degrees(angle_error(best.phi, yaw)) < 3.0  # jaws across the long axis
    if noisy:  # min over a noisy footprint is biased low by a few sigma and one quant. step
        assert Z_FLOOR - height - 0.005 < best.z < Z_FLOOR - height + 0.005
        assert height - 0.010 < best.d_a < height + 0.004
    else:
        assert best.z == pytest.approx(Z_FLOOR - height, abs=1e-4)
        assert best.d_a == pytest.approx(height, abs=1e-4)
    assert best.width == pytest.approx(0.03, abs=2.5 * px)
    assert best.approach_depth == pytest.approx(min(best.d_a, GRIPPER.jaw_size[2] - 0.005))
    # World pose: X_WG = X_WC X_CG, G_z along the view direction (down), G_x at yaw -phi.
    p_W = X_WC.multiply(best.p_CG)
    np.testing.assert_allclose(best.X_WG.translation(), p_W, atol=1e-9)
    R = best.X_WG.rotation().matrix()
    np.testing.assert_allclose(R[:, 2], [0, 0, -1], atol=1e-9)
    assert angle_error(math.atan2(R[1, 0], R[0, 0]), -best.phi) < 1e-9
    np.testing.assert_allclose(best.X_WG_grasp.translation(),
                               p_W + [0, 0, -best.approach_depth], atol=1e-9)
    # The pixel of the pose is the projection of p_CG.
    assert best.u == pytest.approx(intrinsics.fx * best.p_CG[0] / best.z + intrinsics.cx)


def test_cylinder_on_its_side(intrinsics):
    radius, yaw, x, y = 0.015, 0.3, -0.02, 0.03
    cyl = LyingCylinder(x, y, radius, 0.08, yaw, Z_FLOOR - radius)
    result = plan(render([cyl], intrinsics, Z_FLOOR), intrinsics)
    assert result.status is PlanStatus.FOUND
    best = result.best
    px = _px(intrinsics, Z_FLOOR - 2 * radius)
    # On the axis (lateral offset from the axis line), across it, d_a = the diameter.
    e = np.array([math.cos(yaw), math.sin(yaw)])
    off = np.array(best.p_CG[:2]) - [x, y]
    assert abs(off[0] * e[1] - off[1] * e[0]) < 1.0 * px
    assert abs(off @ e) < 0.02  # somewhere in the middle part of the 80 mm cylinder
    assert math.degrees(angle_error(best.phi, yaw + math.pi / 2)) < 3.0
    assert best.z == pytest.approx(Z_FLOOR - 2 * radius, abs=5e-4)
    assert best.d_a == pytest.approx(2 * radius, abs=5e-4)
    assert best.width == pytest.approx(2 * radius, abs=2.5 * px)


def test_ring_inner_grasp_at_minimum(intrinsics):
    r_out, r_in, thickness, x, y = 0.030, 0.020, 0.020, 0.04, 0.01
    ring = Ring(x, y, r_out, r_in, Z_FLOOR - thickness, Z_FLOOR)
    depth = render([ring], intrinsics, Z_FLOOR)
    outer = plan(depth, intrinsics, params=PlannerParams(mode=GraspMode.OUTER))
    inner = plan(depth, intrinsics, params=PlannerParams(mode=GraspMode.INNER))
    assert inner.status is PlanStatus.FOUND
    best = inner.best
    px = _px(intrinsics, Z_FLOOR - thickness)
    assert np.hypot(best.p_CG[0] - x, best.p_CG[1] - y) < 1.5 * px
    assert best.z == pytest.approx(Z_FLOOR - thickness, abs=5e-4)  # the rim level
    assert best.d_a == pytest.approx(thickness, abs=5e-4)  # closed jaws reach the floor
    # The jaws open against the bore: width between the closed jaws and the bore diameter.
    assert 2 * (GRIPPER.opening_min / 2 + GRIPPER.jaw_size[0]) < best.width < 2 * r_in + px
    assert best.score > PlannerParams().min_score  # -C at a minimum of C
    # Outer grasps take z = I_D at the maximum of C (paper), here the bore's floor: the ring
    # is not taken from outside (FLAT), the inner grasp is its grasp.
    assert outer.status is PlanStatus.NO_CANDIDATE


def test_piston_rod_big_end_bore_inner_grasp(intrinsics):
    """The spec's rod: the closed jaws fit its 36 mm big-end bore (specs.PISTON_ROD)."""
    x, y = -0.03, 0.02
    depth = render(piston_rod(x, y, 0.4, Z_FLOOR, PISTON_ROD), intrinsics, Z_FLOOR)
    result = plan(depth, intrinsics, params=PlannerParams(mode=GraspMode.INNER))
    assert result.status is PlanStatus.FOUND
    best = result.best
    assert np.hypot(best.p_CG[0] - x, best.p_CG[1] - y) < 0.003
    assert best.d_a == pytest.approx(PISTON_ROD.ring_thickness, abs=5e-4)
    # The small-end bore (14 mm) cannot take the closed jaws: never proposed as a pose.
    sx = x + PISTON_ROD.center_distance * math.cos(0.4)
    sy = y + PISTON_ROD.center_distance * math.sin(0.4)
    assert all(np.hypot(p.p_CG[0] - sx, p.p_CG[1] - sy) > 0.01 for p in result.poses)


def test_ranked_poses_of_several_objects(intrinsics):
    boxes = [Box(-0.06, -0.03, 0.03, 0.06, 0.2, Z_FLOOR - 0.05, Z_FLOOR),
             Box(0.05, 0.04, 0.025, 0.06, -0.5, Z_FLOOR - 0.03, Z_FLOOR)]
    result = plan(render(boxes, intrinsics, Z_FLOOR), intrinsics,
                  params=PlannerParams(max_poses=5))
    assert result.status is PlanStatus.FOUND and len(result.poses) == 2
    scores = [p.score for p in result.poses]
    assert scores == sorted(scores, reverse=True)
    centres = sorted((round(p.p_CG[0], 2), round(p.p_CG[1], 2)) for p in result.poses)
    assert centres == [(-0.06, -0.03), (0.05, 0.04)]
