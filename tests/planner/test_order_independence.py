"""Each hypothesis' result depends on the image and its own pixel only (not on the hypotheses
evaluated before it), and Phi hardly depends on the line fit's random draws."""

import dataclasses
import math

import numpy as np
import pytest

import systems.planner.core as core
from models.specs import GRIPPER
from systems.planner import PlannerParams, PlanStatus, plan
from systems.planner.evaluate import evaluate
from systems.planner.synthetic import Box, kinect_noise, render
from tests.planner.helpers import Z_FLOOR, angle_error


def _pile(intrinsics, seed: int, n: int = 12):
    """Noisy boxes at random poses and heights, some touching (many hypotheses)."""
    rng = np.random.default_rng(seed)
    boxes = [Box(*rng.uniform(-0.09, 0.09, 2), rng.uniform(0.015, 0.05),
                 rng.uniform(0.03, 0.09), rng.uniform(-math.pi, math.pi),
                 Z_FLOOR - rng.uniform(0.015, 0.05), Z_FLOOR) for _ in range(n)]
    return kinect_noise(render(boxes, intrinsics, Z_FLOOR), rng)


def _captured_hypotheses(monkeypatch, depth, intrinsics, params):
    """(scene, u, v, evaluation) of every hypothesis plan() evaluates, in its order."""
    seen = []

    def capture(scene, u, v, want_patch):
        ev = evaluate(scene, u, v, want_patch)
        seen.append((scene, u, v, ev))
        return ev

    monkeypatch.setattr(core, "evaluate", capture)
    plan(depth, intrinsics, None, GRIPPER, params)
    monkeypatch.undo()
    return seen


def _same(a, b) -> bool:
    same_p = (a.p_CG is None and b.p_CG is None) or np.array_equal(a.p_CG, b.p_CG)
    return (a.verdict is b.verdict and same_p
            and all(np.array_equal(getattr(a, f), getattr(b, f), equal_nan=True)
                    for f in ("phi", "d_a", "approach_depth", "width", "u", "v")))


@pytest.mark.parametrize("seed", [3, 8])
def test_hypothesis_result_unchanged_by_hypotheses_evaluated_before_it(monkeypatch,
                                                                      intrinsics, seed):
    params = PlannerParams(max_poses=40, max_hypotheses=40)
    seen = _captured_hypotheses(monkeypatch, _pile(intrinsics, seed), intrinsics, params)
    assert len(seen) >= 6  # enough hypotheses, with RANSAC fits, to see an order effect
    assert sum(np.isfinite(ev.phi) for *_, ev in seen) >= 6
    scene = seen[0][0]
    # Each hypothesis alone, and after all the others in reverse order, gives what it
    # gave in plan()'s order.
    for k, (_, u, v, ev) in enumerate(seen):
        assert _same(evaluate(scene, u, v, False), ev), k
    for _, u, v, _ in reversed(seen):
        evaluate(scene, u, v, False)
    for k, (_, u, v, ev) in enumerate(seen):
        assert _same(evaluate(scene, u, v, False), ev), k


def test_plan_result_does_not_depend_on_rejected_hypotheses(intrinsics):
    """Stopping at the first pose (max_poses=1) or collecting all: the common hypotheses
    get the same verdicts and Phi."""
    depth = _pile(intrinsics, 5)
    one = plan(depth, intrinsics, params=PlannerParams(max_poses=1))
    many = plan(depth, intrinsics, params=PlannerParams(max_poses=40))
    assert one.status is PlanStatus.FOUND
    assert len(many.hypotheses) >= len(one.hypotheses)
    for a, b in zip(one.hypotheses, many.hypotheses):
        assert (a.u, a.v, a.verdict) == (b.u, b.v, b.verdict)
        assert np.array_equal(a.phi, b.phi, equal_nan=True)


@pytest.mark.parametrize("size, yaw", [((0.03, 0.07), 0.6), ((0.04, 0.055), -1.1),
                                       ((0.025, 0.045), 2.3)])
@pytest.mark.parametrize("refine", [True, False])
def test_phi_of_a_box_is_stable_over_random_streams(intrinsics, size, yaw, refine):
    """A noisy box, planned with 12 seeds of the line fit: Phi across its long axis within
    3 deg for every seed, and the seeds agree within 0.5 deg (the fit's consensus set is
    refined to convergence, so the draws only decide which sample finds it)."""
    box = Box(0.02, -0.01, *size, yaw, Z_FLOOR - 0.035, Z_FLOOR)
    depth = kinect_noise(render([box], intrinsics, Z_FLOOR), np.random.default_rng(4))
    phis = []
    for seed in range(12):
        result = plan(depth, intrinsics, params=PlannerParams(random_seed=seed,
                                                              refine_phi=refine))
        assert result.status is PlanStatus.FOUND, seed
        assert math.degrees(angle_error(result.best.phi, yaw)) < 3.0, seed
        phis.append(result.best.phi)
    spread = max(angle_error(p, phis[0]) for p in phis)
    assert math.degrees(spread) <= 0.5


def test_ransac_samples_depend_on_seed_and_count_only():
    from systems.planner.skeleton import ransac_samples

    a = ransac_samples(3, 40, 64)
    assert a.shape[1] == 2 and np.all(a[:, 0] != a[:, 1]) and a.max() < 40
    assert np.array_equal(a, ransac_samples(3, 40, 64))
    assert not np.array_equal(a, ransac_samples(4, 40, 64))
    with pytest.raises(ValueError):
        a[0, 0] = 1  # read-only: shared by every fit of that size
    with pytest.raises(Exception, match="random_seed"):
        PlannerParams(random_seed=-1)
    assert dataclasses.replace(PlannerParams(), random_seed=2).random_seed == 2
