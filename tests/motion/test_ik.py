"""Forward kinematics known answers and analytic IK invariants (FK(IK(X)) = X)."""

import numpy as np
import pytest

from models.specs import FT_SENSOR, GRIPPER, RX60
from systems.motion.ik import (
    WRAP_MARGIN,
    IkStatus,
    UnreachablePoseError,
    solve_ik_flange,
    solve_ik_gripper,
    solve_ik_or_raise,
)
from systems.motion.kinematics import fk_flange, fk_gripper, fk_sensor, make_pose, pose_error
from tests.motion.test_primitives import Q_NEAR_WRAP_MARGIN

S = RX60
LO, HI = S.q_lower_array, S.q_upper_array


def _q(**kw):
    q = np.zeros(6)
    for k, v in kw.items():
        q[int(k[1]) - 1] = v
    return q


@pytest.mark.parametrize(
    "q, p_expected",
    [
        (_q(), (0.0, S.d3, S.d1 + S.a2 + S.d4 + S.d6)),
        (_q(q2=np.pi / 2), (S.a2 + S.d4 + S.d6, S.d3, S.d1)),
        (_q(q3=np.pi / 2), (S.d4 + S.d6, S.d3, S.d1 + S.a2)),
        (_q(q1=np.pi / 2), (-S.d3, 0.0, S.d1 + S.a2 + S.d4 + S.d6)),
        (_q(q5=np.pi / 2), (S.d6, S.d3, S.d1 + S.a2 + S.d4)),
        (_q(q2=np.pi / 2, q3=-np.pi / 2), (S.a2, S.d3, S.d1 + S.d4 + S.d6)),
    ],
)
def test_fk_known_configurations(q, p_expected):
    np.testing.assert_allclose(fk_flange(q)[:3, 3], p_expected, atol=1e-12)


def test_fk_tool_chain_offsets():
    q = np.array([0.3, -0.4, 0.9, 1.1, -0.7, 2.0])
    X_WF, X_WS, X_WG = fk_flange(q), fk_sensor(q), fk_gripper(q)
    z_F = X_WF[:3, 2]
    np.testing.assert_allclose(X_WS[:3, 3] - X_WF[:3, 3], FT_SENSOR.thickness * z_F, atol=1e-12)
    np.testing.assert_allclose(X_WG[:3, 3] - X_WS[:3, 3], GRIPPER.p_SG[2] * z_F, atol=1e-12)
    np.testing.assert_allclose(X_WG[:3, :3], X_WF[:3, :3], atol=1e-15)


def test_fk_ik_roundtrip_random_poses():
    rng = np.random.default_rng(20140601)
    worst = 0.0
    for _ in range(1200):
        q = rng.uniform(LO, HI)
        X = fk_flange(q)
        res = solve_ik_flange(X, q_now=q)
        assert res.status is IkStatus.OK
        assert 1 <= len(res.solutions)
        for sol in res.solutions:
            assert np.all(sol >= LO - 1e-12) and np.all(sol <= HI + 1e-12)
            dp, dr = pose_error(fk_flange(sol), X)
            worst = max(worst, dp, dr)
        # the configuration that generated the pose is found and is the closest one
        np.testing.assert_allclose(res.q, q, atol=1e-7)
    assert worst < 1e-9


def test_at_most_eight_branches_and_distinct():
    rng = np.random.default_rng(7)
    for _ in range(200):
        q = rng.uniform(LO, HI)
        res = solve_ik_flange(fk_flange(q), q, include_wraps=False)
        assert res.ok and len(res.solutions) <= 8
        sols = np.array(res.solutions)
        d = np.linalg.norm(sols[:, None] - sols[None], axis=-1) + np.eye(len(sols))
        assert d.min() > 1e-6


def test_closest_solution_is_chosen():
    q_elbow_up = np.array([0.2, 0.5, 1.0, 0.3, 0.6, -0.4])
    X = fk_flange(q_elbow_up)
    res = solve_ik_flange(X, q_now=q_elbow_up + 0.05)
    np.testing.assert_allclose(res.q, q_elbow_up, atol=1e-9)
    others = [s for s in res.solutions if np.linalg.norm(s - q_elbow_up) > 1e-6]
    assert others, "a generic pose has several IK solutions"
    res2 = solve_ik_flange(X, q_now=others[0])
    np.testing.assert_allclose(res2.q, others[0], atol=1e-9)


def test_wrist_singularity_keeps_q4_and_matches_pose():
    q = np.array([0.1, 0.4, 0.8, 0.7, 0.0, -0.2])
    res = solve_ik_flange(fk_flange(q), q_now=np.array([0, 0, 0, 0.7, 0, 0]))
    assert res.ok
    assert res.q[3] == pytest.approx(0.7)
    dp, dr = pose_error(fk_flange(res.q), fk_flange(q))
    assert dp < 1e-12 and dr < 1e-12


def test_gripper_ik_roundtrip():
    rng = np.random.default_rng(11)
    for _ in range(100):
        q = rng.uniform(LO, HI)
        X_WG = fk_gripper(q)
        res = solve_ik_gripper(X_WG, q)
        assert res.ok
        dp, dr = pose_error(fk_gripper(res.q), X_WG)
        assert dp < 1e-9 and dr < 1e-9


def test_unreachable_far_pose():
    X = make_pose(np.eye(3), np.array([2.0, 0.0, 0.5]))
    res = solve_ik_flange(X)
    assert res.status is IkStatus.UNREACHABLE and res.q is None
    assert "workspace" in res.message


def test_unreachable_inside_offset_cylinder():
    # wrist centre on the J1 axis: closer than d3 to it, no shoulder angle reaches it
    X = make_pose(np.eye(3), np.array([0.0, 0.0, S.d1 + 0.3 + S.d6]))
    assert solve_ik_flange(X).status is IkStatus.UNREACHABLE


def test_out_of_limits_pose_is_refused():
    q_bad = _q(q2=0.3, q3=170 * np.pi / 180)  # |q3| beyond 134.5 deg on every branch
    res = solve_ik_flange(fk_flange(q_bad))
    assert res.status is IkStatus.OUT_OF_LIMITS and res.q is None and not res.solutions


def test_invalid_inputs():
    X = np.eye(4)
    X[0, 3] = np.nan
    assert solve_ik_flange(X).status is IkStatus.INVALID_INPUT
    skew = np.eye(4)
    skew[0, 1] = 0.3
    assert solve_ik_flange(skew).status is IkStatus.INVALID_INPUT
    assert solve_ik_flange(np.eye(3)).status is IkStatus.INVALID_INPUT
    assert solve_ik_gripper(np.full((4, 4), np.inf)).status is IkStatus.INVALID_INPUT


def test_solve_ik_or_raise():
    with pytest.raises(UnreachablePoseError, match="unreachable"):
        solve_ik_or_raise(make_pose(np.eye(3), np.array([3.0, 0.0, 0.0])))
    q = np.array([0.2, 0.3, 0.9, 0.0, 0.8, 0.1])
    np.testing.assert_allclose(solve_ik_or_raise(fk_gripper(q), q), q, atol=1e-9)


def test_without_wrist_room_the_nearest_solution_is_taken_even_in_the_margin():
    """J6 0.598 rad from its limit (inside WRAP_MARGIN): a target's IK (wrist_room) takes the
    flipped wrist, a path knot's (wrist_room=False) the nearest solution."""
    q_ref = Q_NEAR_WRAP_MARGIN
    q = q_ref.copy()
    q[5] -= 0.006
    X = fk_gripper(q)
    near = solve_ik_gripper(X, q_ref, wrist_room=False).q
    np.testing.assert_allclose(near, q, atol=1e-9)
    roomy = solve_ik_gripper(X, q_ref).q
    assert abs(roomy[3] - q[3]) > 3.0 and roomy[5] - RX60.q_lower_array[5] > WRAP_MARGIN
