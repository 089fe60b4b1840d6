"""Rejections of Algorithm 1: d_a <= epsilon_p, palm collisions, too wide, empty bin."""

import numpy as np
import pytest

from models.specs import GRIPPER
from systems.planner import PlannerParams, PlanStatus, Verdict, plan
from systems.planner.roi import bin_roi
from systems.planner.synthetic import Box, LyingCylinder, kinect_noise, render
from tests.planner.helpers import Z_FLOOR, bin_walls


def _nearest(result, u, v):
    return min(result.hypotheses, key=lambda h: np.hypot(h.u - u, h.v - v))


def test_approach_depth_below_epsilon_is_rejected(intrinsics):
    height = GRIPPER.epsilon_p * 2 / 3  # 10 mm: the jaws could not close deep enough
    depth = render([Box(0.0, 0.0, 0.03, 0.06, 0.3, Z_FLOOR - height, Z_FLOOR)], intrinsics,
                   Z_FLOOR)
    result = plan(depth, intrinsics)
    assert result.status is PlanStatus.NO_CANDIDATE and not result.poses
    h = _nearest(result, intrinsics.cx, intrinsics.cy)
    assert h.verdict is Verdict.APPROACH_TOO_SHALLOW
    assert h.d_a == pytest.approx(height, abs=5e-4)
    # The same box, taller than epsilon_p, is accepted.
    tall = render([Box(0.0, 0.0, 0.03, 0.06, 0.3, Z_FLOOR - 2 * height, Z_FLOOR)], intrinsics,
                  Z_FLOOR)
    assert plan(tall, intrinsics).status is PlanStatus.FOUND


def test_palm_hitting_a_taller_neighbour_is_rejected(intrinsics):
    # Object 25 x 50 mm, 20 mm high: jaws along x (phi = 0), jaw strip |y| <= 7 mm is free.
    obj = Box(0.0, 0.0, 0.025, 0.05, 0.0, Z_FLOOR - 0.02, Z_FLOOR)
    # A 90 mm high block from y = 27 mm on: outside the jaws' strip and the object, but
    # under the palm (|y| <= 30 mm), higher than the palm bottom at any approach > eps.
    wall = Box(0.0, 0.027 + 0.035, 0.10, 0.07, 0.0, Z_FLOOR - 0.09, Z_FLOOR)
    alone = plan(render([obj], intrinsics, Z_FLOOR), intrinsics)
    assert alone.status is PlanStatus.FOUND and abs(alone.best.phi) < np.radians(3)
    result = plan(render([obj, wall], intrinsics, Z_FLOOR), intrinsics)
    u0, v0 = intrinsics.cx, intrinsics.cy
    assert _nearest(result, u0, v0).verdict is Verdict.PALM_COLLISION
    assert all(np.hypot(p.u - u0, p.v - v0) > 10 for p in result.poses)
    # A lower neighbour (under the palm but below the palm bottom) only limits nothing.
    low = Box(0.0, 0.027 + 0.035, 0.10, 0.07, 0.0, Z_FLOOR - 0.03, Z_FLOOR)
    ok = plan(render([obj, low], intrinsics, Z_FLOOR), intrinsics)
    assert ok.status is PlanStatus.FOUND
    assert np.hypot(ok.best.u - u0, ok.best.v - v0) < 3


def test_palm_limits_approach_depth_to_keep_clearance(intrinsics):
    # A 40 mm object beside a 70 mm neighbour under the palm: the approach is cut so that
    # the palm bottom (jaw length above the tips) stays palm_clearance above the neighbour.
    obj = Box(0.0, 0.0, 0.025, 0.05, 0.0, Z_FLOOR - 0.04, Z_FLOOR)
    mid = Box(0.0, 0.027 + 0.035, 0.10, 0.07, 0.0, Z_FLOOR - 0.07, Z_FLOOR)
    result = plan(render([obj, mid], intrinsics, Z_FLOOR), intrinsics)
    pose = min(result.poses, key=lambda p: np.hypot(p.u - intrinsics.cx, p.v - intrinsics.cy))
    assert np.hypot(pose.u - intrinsics.cx, pose.v - intrinsics.cy) < 3
    params = PlannerParams()
    expected = (Z_FLOOR - 0.07) - params.palm_clearance - (Z_FLOOR - 0.04) + GRIPPER.jaw_size[2]
    assert params.epsilon_p < expected < 0.04
    assert pose.d_a == pytest.approx(0.04, abs=5e-4)
    assert pose.approach_depth == pytest.approx(expected, abs=5e-4)


def test_object_wider_than_opening_is_rejected(intrinsics):
    depth = render([Box(0.0, 0.0, 0.08, 0.09, 0.2, Z_FLOOR - 0.04, Z_FLOOR)], intrinsics,
                   Z_FLOOR)
    result = plan(depth, intrinsics)
    assert result.status is PlanStatus.NO_CANDIDATE
    assert Verdict.TOO_WIDE in {h.verdict for h in result.hypotheses} or not result.hypotheses


@pytest.mark.parametrize("seed", [0, 1])
def test_empty_bin_gives_no_candidate_never_floor_or_rim(intrinsics, X_WC, seed):
    depth = kinect_noise(render(bin_walls(), intrinsics, Z_FLOOR), np.random.default_rng(seed))
    roi = bin_roi(X_WC, intrinsics)
    result = plan(depth, intrinsics, X_WC, params=PlannerParams(roi=roi))
    assert result.status is PlanStatus.NO_CANDIDATE and not result.poses
    # Without the roi the 10 mm rim is a graspable ridge (the roi is what excludes it), but
    # the flat floor is never a pose: anything found lies on the walls.
    no_roi = plan(depth, intrinsics, X_WC, params=PlannerParams(max_poses=5))
    assert all(p.z < Z_FLOOR - 0.05 for p in no_roi.poses)


def test_roi_restricts_hypotheses(intrinsics, X_WC):
    boxes = [Box(-0.06, 0.0, 0.03, 0.06, 0.0, Z_FLOOR - 0.04, Z_FLOOR),
             Box(0.06, 0.0, 0.03, 0.06, 0.0, Z_FLOOR - 0.04, Z_FLOOR)]
    depth = render(boxes, intrinsics, Z_FLOOR)
    roi = (int(intrinsics.cx), 0, intrinsics.width, intrinsics.height)  # right half only
    result = plan(depth, intrinsics, params=PlannerParams(roi=roi, max_poses=5))
    assert result.status is PlanStatus.FOUND and len(result.poses) == 1
    assert result.best.p_CG[0] == pytest.approx(0.06, abs=0.002)
    assert all(h.u >= roi[0] for h in result.hypotheses)


@pytest.mark.parametrize("diameter", [0.060, 0.062, 0.064, 0.072])
def test_outer_grasp_never_wider_than_the_open_jaws(intrinsics, diameter):
    # A lying cylinder nearly as wide as the 65 mm opening: where the jaw strip cuts it
    # obliquely it reaches the open jaws' inner faces.  The object between the jaws at the
    # tips' depth must fit the opening (the measured band stops at the jaws' inner faces, so
    # a width above the opening means the jaws would land on it).
    cyl = LyingCylinder(0.0, 0.0, diameter / 2, 0.10, 0.3, Z_FLOOR - diameter / 2)
    result = plan(render([cyl], intrinsics, Z_FLOOR), intrinsics)
    assert result.hypotheses  # judged, not skipped
    assert all(p.width <= GRIPPER.opening_max for p in result.poses)


def test_an_object_within_a_pixel_of_the_opening_is_rejected(intrinsics):
    """The measured width (extreme pixel centres plus a pixel) can be short of the true
    one by up to a pixel: a 64 mm box measures 63.4 mm at the Kinect's 1.9 mm pixels, and
    the open jaws (65 mm) would clear it by 0.5 mm a side.  width_clearance_px = 1 asks
    the measured width plus a pixel to fit; 0 takes it."""
    px = Z_FLOOR * 2.0 / (intrinsics.fx + intrinsics.fy)
    wide = render([Box(0.0005, 0.0, 0.064, 0.15, 0.0, Z_FLOOR - 0.04, Z_FLOOR)], intrinsics,
                  Z_FLOOR)
    loose = plan(wide, intrinsics, params=PlannerParams(width_clearance_px=0.0))
    assert loose.status is PlanStatus.FOUND
    assert 0.064 - px < loose.best.width < 0.064 < GRIPPER.opening_max
    assert loose.best.width + px > GRIPPER.opening_max
    assert PlannerParams().width_clearance_px == 1.0
    assert plan(wide, intrinsics).status is PlanStatus.NO_CANDIDATE
    narrow = render([Box(0.0005, 0.0, 0.060, 0.15, 0.0, Z_FLOOR - 0.04, Z_FLOOR)], intrinsics,
                    Z_FLOOR)
    best = plan(narrow, intrinsics).best
    assert best is not None and best.width + px <= GRIPPER.opening_max
    with pytest.raises(ValueError, match="width_clearance_px"):
        PlannerParams(width_clearance_px=-1.0)


def test_a_neighbour_under_the_far_jaw_beyond_the_window_is_seen(intrinsics, monkeypatch):
    """The jaws' footprints are checked over the whole image at the final grasp centre: a
    hypothesis' window (the kernel's support about it) can end inside a jaw once the
    centring moved the grasp (unknown-objects seed 20 of session 13: d_a 37.2 mm from the
    window, 17.1 mm over the whole jaw, a jaw landed on a rod).  Here the window is
    narrowed to a 38 mm support, so that it ends inside the jaws (32.5..44.5 mm out), and
    a 35 mm neighbour stands under the -x jaw's outer 5 mm beside a 40 mm box."""
    import dataclasses

    import systems.planner.core as core
    from systems.planner.evaluate import evaluate

    box = Box(0.0, 0.0, 0.04, 0.10, 0.0, Z_FLOOR - 0.04, Z_FLOOR)
    neighbour = Box(-0.0425, 0.0, 0.005, 0.10, 0.0, Z_FLOOR - 0.035, Z_FLOOR)

    def centre_verdict(objects, params):
        scenes = []
        real = core.evaluate

        def capture(scene, u, v, want_patch):
            scenes.append(scene)
            return real(scene, u, v, want_patch)

        monkeypatch.setattr(core, "evaluate", capture)
        plan(render(objects, intrinsics, Z_FLOOR), intrinsics, None, GRIPPER, params)
        monkeypatch.undo()
        scene = scenes[0]
        narrow = dataclasses.replace(scene, radii=dataclasses.replace(scene.radii,
                                                                      support=0.038))
        return (evaluate(scene, intrinsics.cx, intrinsics.cy, False),
                evaluate(narrow, intrinsics.cx, intrinsics.cy, False))

    old = PlannerParams(full_jaw_footprints=False)
    for params in (old, PlannerParams()):  # alone: 40 mm deep either way
        assert all(ev.verdict is Verdict.ACCEPTED and ev.d_a == pytest.approx(0.04, abs=1e-3)
                   for ev in centre_verdict([box], params))
    full, narrow = centre_verdict([box, neighbour], old)
    assert full.verdict is Verdict.APPROACH_TOO_SHALLOW and full.d_a == pytest.approx(0.005,
                                                                                       abs=1e-3)
    assert narrow.verdict is Verdict.ACCEPTED  # the neighbour was beyond the window
    for ev in centre_verdict([box, neighbour], PlannerParams()):
        assert ev.verdict is Verdict.APPROACH_TOO_SHALLOW
        assert ev.d_a == pytest.approx(0.005, abs=1e-3)
    with pytest.raises(TypeError, match="full_jaw_footprints"):
        PlannerParams(full_jaw_footprints=1)
