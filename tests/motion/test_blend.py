"""Blended primitives: joint paths of straight lines, pass-through targets, the whole cycle."""

import numpy as np
import pytest

from benchmarks.motion import Q_HOME, typical_cycle
from systems.motion.kinematics import fk_gripper
from systems.motion.otg_core import JointTarget, MotionLimits, OtgPlanner, OtgState, OtgStatus
from systems.motion.path import JointPath, JointPathError, reachable_speed, stop_distance
from systems.motion.primitives import PrimitiveConfig, line_path, path_line_deviation

L = MotionLimits.from_spec()
DT = 0.002
TOL = 1e-6
ORDER = ("approach_joint", "approach", "depart", "transfer", "place", "retreat")


def _run_chain(planner, q0, primitives):
    """Follow the primitives' targets back to back (the next one as soon as one is
    reached, as the supervisor does); samples (n, 18) and the primitive of each sample."""
    s, rows, names, seq = OtgState.hold(q0), [], [], 0
    for prim in primitives:
        targets = prim.targets(seq)
        seq += len(targets)
        i = 0
        for _ in range(5000):
            s = planner.step(s, targets[i])
            assert not s.last_target_rejected, s.message
            rows.append(np.r_[s.p, s.v, s.a])
            names.append(prim.name)
            if s.reached and s.seq_accepted == targets[i].seq:
                i += 1
                if i == len(targets):
                    break
        else:
            raise AssertionError(f"{prim.name} did not finish")
    return np.array(rows), np.array(names)


def _line_deviation(p_G, p0, p1):
    d = p1 - p0
    u = (p_G - p0) @ d / (d @ d)
    return np.linalg.norm(p_G - p0 - np.clip(u, 0, 1)[:, None] * d, axis=1), u


@pytest.fixture(scope="module")
def cycles():
    out = {}
    for blend in (False, True):
        c = typical_cycle(pcfg=PrimitiveConfig(blend=blend))
        out[blend] = (c, *_run_chain(OtgPlanner(L), Q_HOME, [c[k] for k in ORDER]))
    return out


def test_path_spline_interpolates_the_ik_with_consistent_derivatives():
    c = typical_cycle()
    path = c["approach"].waypoints[-1].path
    np.testing.assert_allclose(path.eval(path.l), path.q, atol=1e-12)
    np.testing.assert_allclose(path.eval(path.l, 1), path.dq, atol=1e-12)
    mid = 0.5 * (path.l[:-1] + path.l[1:])  # away from the knots (the 3rd derivative jumps there)
    s = np.concatenate([mid - 0.002, mid, mid + 0.002])
    h = 1e-6
    for k in range(3):
        num = (path.eval(s + h, k) - path.eval(s - h, k)) / (2 * h)
        np.testing.assert_allclose(num, path.eval(s, k + 1), rtol=1e-5, atol=1e-4)
    i = len(path.l) // 2
    assert path.project(path.q[i] + 1e-5) == pytest.approx(path.l[i], abs=1e-4)


def test_blended_lines_are_straight_to_the_tolerance(cycles):
    """G's measured distance from each line (OTG samples through FK) <= line_tol; the
    approach and the place descend monotonically, the lifts rise monotonically."""
    c, H, names = cycles[True]
    tol = PrimitiveConfig().line_tol
    for name, down in (("approach", True), ("place", True), ("depart", False),
                       ("retreat", False)):
        path = c[name].waypoints[-1].path
        p0, p1 = (fk_gripper(q)[:3, 3] for q in (path.q[0], path.q[-1]))
        p_G = np.array([fk_gripper(q)[:3, 3] for q in H[names == name, :6]])
        dev, u = _line_deviation(p_G, p0, p1)
        inside = u <= 1.0  # a lift passes its top moving up: beyond the end is not lateral
        assert dev[inside].max() <= tol
        assert dev[inside].max() < 1e-5  # in fact: the spline's interpolation error
        dz = np.diff(p_G[:, 2])
        assert np.all(dz <= 1e-12) if down else np.all(dz >= -1e-12)
        assert path_line_deviation(path, fk_gripper(path.q[0]), fk_gripper(path.q[-1])) < 1e-5


def test_blended_cycle_respects_all_joint_limits(cycles):
    _, H, _ = cycles[True]
    p, v, a = H[:, :6], H[:, 6:12], H[:, 12:]
    assert np.all(p >= L.q_lower - 1e-9) and np.all(p <= L.q_upper + 1e-9)
    assert np.all(np.abs(v) <= L.v_max * (1 + TOL))
    assert np.all(np.abs(a) <= L.a_max * (1 + TOL))
    assert np.all(np.abs(np.diff(a, axis=0)) <= L.j_max * DT * (1 + TOL))


def test_pregrasp_is_reached_moving_down_and_the_depart_top_moving_up(cycles):
    c, H, names = cycles[True]
    cfg = PrimitiveConfig()
    X_pre = c["approach_joint"].waypoints[0].X_WG
    idx = np.nonzero(names == "approach_joint")[0]
    k_end = idx[-1]
    # G's velocity at the end of the joint move: down the approach line at pregrasp_speed
    J_h = 1e-6
    p_a = fk_gripper(H[k_end, :6])[:3, 3]
    p_b = fk_gripper(H[k_end, :6] + J_h * H[k_end, 6:12])[:3, 3]
    vG = (p_b - p_a) / J_h
    np.testing.assert_allclose(vG, [0, 0, -cfg.pregrasp_speed], atol=1e-3)
    # ... coming from above: the last 0.1 s of the joint move G is above the pre-grasp
    z_last = [fk_gripper(H[k, :6])[2, 3] for k in idx[-50:-1]]
    assert min(z_last) > X_pre[2, 3]
    # the depart's top is passed at depart_speed, straight up, and the arm never stops
    # between the grasp and the place
    k_top = np.nonzero(names == "depart")[0][-1]
    p_a = fk_gripper(H[k_top, :6])[:3, 3]
    p_b = fk_gripper(H[k_top, :6] + J_h * H[k_top, 6:12])[:3, 3]
    np.testing.assert_allclose((p_b - p_a) / J_h, [0, 0, cfg.depart_speed], atol=1e-3)
    k_place = np.nonzero(names == "place")[0]
    moving = np.r_[np.nonzero(names == "transfer")[0], k_place[: len(k_place) // 2]]
    assert np.all(np.linalg.norm(H[moving, 6:12], axis=1) > 1e-2)


def test_blending_shortens_the_cycle(cycles):
    t_rest = len(cycles[False][1]) * DT
    t_blend = len(cycles[True][1]) * DT
    assert t_blend < 0.8 * t_rest
    for name in ("approach", "depart", "place"):
        n_rest = np.sum(cycles[False][2] == name)
        n_blend = np.sum(cycles[True][2] == name)
        assert n_blend < 0.75 * n_rest


def test_pass_through_target_without_successor_brakes_to_rest():
    planner = OtgPlanner(L, DT)
    q0 = Q_HOME
    v = np.array([0.5, 0.0, 0.0, 0.0, 0.0, 0.0])
    target = JointTarget.position(q0 + np.array([0.3, 0, 0, 0, 0, 0]), 0, v)
    s = OtgState.hold(q0)
    passed_at = None
    for k in range(2000):
        s = planner.step(s, target)
        if s.reached and passed_at is None:
            passed_at = k
            q_pass = s.p.copy()
        if passed_at is not None:
            assert s.reached and s.status is OtgStatus.REACHED  # stays reached while braking
        if passed_at is not None and np.abs(s.v).max() < 1e-12 and k > passed_at + 5:
            break
    assert "passed through" in s.message
    assert np.abs(s.v).max() < 1e-12 and np.abs(s.a).max() < 1e-9
    # grace + jerk-limited braking (about v a/j + v^2 / 2a), not a coast onward
    brake = 0.5 * (planner.pass_through_grace + L.a_max[0] / L.j_max[0]) + 0.5**2 / (2 * L.a_max[0])
    assert 0 < s.p[0] - q_pass[0] < brake
    assert (k - passed_at) * DT < 0.5


def test_path_target_far_from_the_current_state_becomes_a_joint_move():
    c = typical_cycle()
    path = c["approach"].waypoints[-1].path
    planner = OtgPlanner(L, DT)
    s = OtgState.hold(path.q[0] + 0.1)
    target = JointTarget.along(path, 0)
    for _ in range(3000):
        s = planner.step(s, target)
        if s.reached:
            break
    np.testing.assert_allclose(s.p, path.q[-1], atol=1e-9)


def test_path_target_from_a_small_offset_is_continuous():
    """Entering a path a little off (tracking error, the sample after a pass-through): the
    offset fades out, p, v, a stay continuous and within the limits."""
    c = typical_cycle()
    path = c["place"].waypoints[-1].path  # ends at rest
    planner = OtgPlanner(L, DT)
    s = OtgState.hold(path.q[0] + np.array([3e-4, -2e-4, 1e-4, 0, 2e-4, -1e-4]))
    H = [np.r_[s.p, s.v, s.a]]
    for _ in range(2000):
        s = planner.step(s, JointTarget.along(path, 0))
        H.append(np.r_[s.p, s.v, s.a])
        if s.reached:
            break
    H = np.array(H)
    assert np.all(np.abs(np.diff(H[:, 12:], axis=0)) <= L.j_max * DT * (1 + TOL))
    assert np.all(np.abs(H[:, 12:]) <= L.a_max * (1 + TOL))
    np.testing.assert_allclose(H[-1, :6], path.q[-1], atol=1e-9)  # the offset has decayed
    # G stays near the line: the offset is a few tenths of a mrad
    p0, p1 = (fk_gripper(q)[:3, 3] for q in (path.q[0], path.q[-1]))
    dev, _ = _line_deviation(np.array([fk_gripper(q)[:3, 3] for q in H[:, :6]]), p0, p1)
    assert dev.max() < 5e-4


def test_joint_path_errors():
    c = typical_cycle()
    p = c["approach"].waypoints[-1].path
    with pytest.raises(JointPathError, match="knots"):
        JointPath(p.l[::-1], p.q, p.dq, p.v_l, p.a_l, p.j_l, 0.0, 0.0)
    with pytest.raises(JointPathError, match="speed_start"):
        JointPath(p.l, p.q, p.dq, p.v_l, p.a_l, p.j_l, 2 * p.v_l, 0.0)
    with pytest.raises(JointPathError, match="dq"):
        JointPath(p.l, p.q, p.dq[:, :3], p.v_l, p.a_l, p.j_l, 0.0, 0.0)
    X0 = c["approach_joint"].waypoints[0].X_WG
    X1 = c["approach"].waypoints[-1].X_WG
    path = line_path(X0, X1, c["approach_joint"].q_end, PrimitiveConfig(), "approach", 10.0)
    # capped by the path's speed limit and by a stop that fits into 80 % of the line
    cap = min(path.v_l, reachable_speed(0.8 * path.length, path.a_l, path.j_l))
    assert path.speed_start == pytest.approx(cap)
    assert stop_distance(cap, path.a_l, path.j_l) == pytest.approx(0.8 * path.length)
