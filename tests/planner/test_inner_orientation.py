"""Inner grasps: the jaw angle chosen for the hole, the enclosed-basin test per hypothesis,
and the seeded RANSAC stream (task P of session 3)."""

import math

import numpy as np
import pytest

from models.specs import GRIPPER, PISTON_ROD
from systems.planner import GraspMode, PlannerInputError, PlannerParams, PlanStatus, plan
from systems.planner.core import enclosed_depth, is_enclosed
from systems.planner.synthetic import rays
from tests.planner.helpers import Z_FLOOR, angle_error

TOP = Z_FLOOR - PISTON_ROD.ring_thickness  # depth of the ring's top face [m]
R_OUT = PISTON_ROD.big_end_od / 2


def _elliptic_bore(intrinsics, a_major: float, b_minor: float, alpha: float, x=0.0, y=0.0):
    """Depth image of a 20 mm thick ring (outer radius of the rod's big end) on the floor
    whose vertical bore has an elliptic cross-section, semi-axes a_major along the image
    angle alpha and b_minor across it [m] (what a tilted rod's bore looks like from above:
    its aperture foreshortened across the tilt axis).  Exact ray casting: a ray entering
    the bore at the top face meets the floor or the bore's wall."""
    a, b = rays(intrinsics)
    c, s = math.cos(alpha), math.sin(alpha)
    # Ray point at depth z: (a z - x, b z - y); in the ellipse's axes, scaled by 1 / z.
    p = (c * a + s * b, -s * a + c * b)
    p0 = (c * x + s * y, -s * x + c * y)

    def inside(z):
        return ((p[0] * z - p0[0]) / a_major) ** 2 + ((p[1] * z - p0[1]) / b_minor) ** 2 < 1.0

    depth = np.full(a.shape, Z_FLOOR)
    ring = (a * TOP - x) ** 2 + (b * TOP - y) ** 2 < R_OUT ** 2
    depth[ring] = TOP
    hole = ring & inside(TOP)
    # Inside the bore the ray leaves the elliptic cylinder where the quadratic in z = 1.
    zs = np.linspace(TOP, Z_FLOOR, 201)
    wall = np.full(a.shape, Z_FLOOR)
    for z in zs[::-1]:  # the smallest depth at which the ray is outside the cylinder
        wall = np.where(hole & ~inside(z), z, wall)
    depth[hole] = wall[hole]
    return depth.astype(np.float32)


def _corners_inside(pose, a_major, b_minor, alpha, x=0.0, y=0.0) -> float:
    """Largest elliptic 'radius' (1 = on the wall) of the closed jaws' four corners."""
    hx = GRIPPER.opening_min / 2 + GRIPPER.jaw_size[0]
    hy = GRIPPER.jaw_size[1] / 2
    c, s = math.cos(pose.phi), math.sin(pose.phi)
    ca, sa = math.cos(alpha), math.sin(alpha)
    worst = 0.0
    for sx in (-1.0, 1.0):
        for sy in (-1.0, 1.0):
            px = pose.p_CG[0] + c * sx * hx - s * sy * hy - x
            py = pose.p_CG[1] + s * sx * hx + c * sy * hy - y
            u, v = ca * px + sa * py, -sa * px + ca * py
            worst = max(worst, math.hypot(u / a_major, v / b_minor))
    return worst


@pytest.mark.parametrize("alpha", [0.0, 0.5, -1.1])
def test_jaws_lie_along_an_elliptic_bores_major_axis(intrinsics, alpha):
    # 36 x 31 mm: the closed jaws (29 x 14 mm) fit with their long side along the major
    # axis (corners at 0.92 of the wall) but not across it (1.01): the skeleton's normal
    # (the paper's Phi) puts G_x across the major axis, so only the angle search finds it.
    a_major, b_minor = PISTON_ROD.big_end_bore / 2, 0.0155
    depth = _elliptic_bore(intrinsics, a_major, b_minor, alpha)
    eps = GRIPPER.epsilon_p_inner
    searched = plan(depth, intrinsics, params=PlannerParams(mode=GraspMode.INNER, epsilon_p=eps))
    assert searched.status is PlanStatus.FOUND
    pose = searched.best
    assert math.degrees(angle_error(pose.phi, alpha)) < 16.0  # 12 candidates: 15 deg apart
    assert _corners_inside(pose, a_major, b_minor, alpha) < 1.0  # the jaws really fit
    assert pose.d_a == pytest.approx(PISTON_ROD.ring_thickness, abs=1e-3)
    # The skeleton's normal alone (the hole's skeleton is short, its line arbitrary): where
    # it is accepted, its jaws' corners come nearer the wall (at alpha = 0 they cut into it
    # by less than a pixel, which the pixel-centre footprint test misses).
    skeleton_only = plan(depth, intrinsics, params=PlannerParams(
        mode=GraspMode.INNER, epsilon_p=eps, inner_phi_candidates=1))
    if skeleton_only.status is PlanStatus.FOUND:
        assert (_corners_inside(pose, a_major, b_minor, alpha)
                < _corners_inside(skeleton_only.best, a_major, b_minor, alpha))
        assert pose.clearance > skeleton_only.best.clearance


def test_round_bore_keeps_the_skeleton_angle_on_ties(intrinsics):
    # A round bore on the optical axis: every angle reaches the floor, so the pose is the
    # one of the skeleton's normal (candidate 0), as without the search.
    r = PISTON_ROD.big_end_bore / 2
    depth = _elliptic_bore(intrinsics, r, r, 0.0)
    eps = GRIPPER.epsilon_p_inner
    a = plan(depth, intrinsics, params=PlannerParams(mode=GraspMode.INNER, epsilon_p=eps))
    b = plan(depth, intrinsics, params=PlannerParams(mode=GraspMode.INNER, epsilon_p=eps,
                                                     inner_phi_candidates=1))
    assert a.status is PlanStatus.FOUND and b.status is PlanStatus.FOUND
    assert a.best.phi == pytest.approx(b.best.phi, abs=1e-12)
    assert a.best.d_a == pytest.approx(b.best.d_a, abs=1e-9)


def test_too_small_a_bore_is_rejected_at_every_angle(intrinsics):
    # 30 mm round bore: the closed jaws' diagonal (32.2 mm) does not fit at any angle.
    depth = _elliptic_bore(intrinsics, 0.015, 0.015, 0.0)
    result = plan(depth, intrinsics, params=PlannerParams(
        mode=GraspMode.INNER, epsilon_p=GRIPPER.epsilon_p_inner))
    assert result.status is PlanStatus.NO_CANDIDATE


def test_inner_phi_candidates_validated():
    with pytest.raises(PlannerInputError, match="inner_phi_candidates"):
        PlannerParams(inner_phi_candidates=0)


def test_is_enclosed_equals_the_grey_reconstruction():
    rng = np.random.default_rng(3)
    for trial in range(6):
        # Smooth random relief with basins and gaps, 60 x 75 like the roi at 1/2.
        noise = rng.normal(0.0, 1.0, (12, 15))
        depth = 1.0 + 0.02 * np.kron(noise, np.ones((5, 5)))
        depth += rng.normal(0.0, 0.002, depth.shape)
        depth = np.ascontiguousarray(depth, dtype=np.float32)
        threshold = 0.004
        expected = enclosed_depth(depth) > threshold
        got = np.array([[is_enclosed(depth, r, c, threshold) for c in range(depth.shape[1])]
                        for r in range(depth.shape[0])])
        assert np.array_equal(got, expected), trial
