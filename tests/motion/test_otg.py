"""OTG: limits under randomised target sequences, instant switching, reproducibility."""

from dataclasses import replace

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from ruckig import InputParameter, Ruckig, Trajectory

from systems.motion.otg import OtgConfigError, OtgController
from systems.motion.otg_core import (
    JointTarget,
    MotionLimits,
    OtgPlanner,
    OtgState,
    OtgStatus,
    validate_target,
)
from tests.motion.test_primitives import Q_NEAR_WRAP_MARGIN

DT = 0.002
L = MotionLimits.from_spec()
TOL = 1e-6  # relative tolerance on v, a (ruckig's own numerical slack is ~1e-12)


def _random_q(rng, margin=0.1):
    span = L.q_upper - L.q_lower
    return rng.uniform(L.q_lower + margin * span, L.q_upper - margin * span)


def _run_random_sequence(seed, n_cycles=1500):
    rng = np.random.default_rng(seed)
    planner = OtgPlanner(L, DT)
    s = OtgState.hold(_random_q(rng))
    hist, switches, seq = [np.r_[s.p, s.v, s.a]], [], 0
    target = JointTarget.position(_random_q(rng), seq)
    next_switch = rng.integers(20, 300)
    for k in range(n_cycles):
        if k == next_switch:
            seq += 1
            if rng.random() < 0.3:
                v = rng.uniform(-0.5, 0.5, 6) * L.v_max
                target = JointTarget.velocity(v, seq)
            else:
                target = JointTarget.position(_random_q(rng), seq)
            switches.append(k)
            next_switch = k + rng.integers(5, 300)
        s = planner.step(s, target)
        hist.append(np.r_[s.p, s.v, s.a])
    return np.array(hist), switches


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_random_sequences_respect_all_limits(seed):
    H, switches = _run_random_sequence(seed)
    assert len(switches) > 4
    p, v, a = H[:, :6], H[:, 6:12], H[:, 12:]
    assert np.all(p >= L.q_lower - 1e-9) and np.all(p <= L.q_upper + 1e-9)
    assert np.all(np.abs(v) <= L.v_max * (1 + TOL))
    assert np.all(np.abs(a) <= L.a_max * (1 + TOL))
    jerk = np.diff(a, axis=0) / DT  # mean jerk over each cycle: bounded by j_max
    assert np.all(np.abs(jerk) <= L.j_max * (1 + TOL))
    # continuity across every cycle, switches included: increments bounded by the limits
    assert np.all(np.abs(np.diff(v, axis=0)) <= L.a_max * DT * (1 + TOL))
    assert np.all(np.abs(np.diff(p, axis=0)) <= L.v_max * DT * (1 + TOL))


def _fresh_sample(p, v, a, target_q, dt=DT, a_out=False):
    otg, inp, traj = Ruckig(6, dt), InputParameter(6), Trajectory(6)
    inp.current_position, inp.current_velocity, inp.current_acceleration = p, v, a
    inp.target_position, inp.target_velocity, inp.target_acceleration = target_q, [0] * 6, [0] * 6
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = L.v_max, L.a_max, L.j_max
    otg.calculate(inp, traj)
    return np.array(traj.at_time(dt)[2 if a_out else 0])


def test_first_sample_after_switch_follows_new_trajectory():
    rng = np.random.default_rng(5)
    planner = OtgPlanner(L, DT)
    q_a, q_b = _random_q(rng), _random_q(rng)
    s = OtgState.hold(np.zeros(6))
    for _ in range(int(rng.integers(50, 200))):
        s = planner.step(s, JointTarget.position(q_a, 0))
    assert s.status is OtgStatus.MOVING and np.linalg.norm(s.v) > 0.1
    continued = planner.step(s, JointTarget.position(q_a, 0))
    switched = planner.step(s, JointTarget.position(q_b, 1))
    expected = _fresh_sample(s.p, s.v, s.a, q_b)
    np.testing.assert_allclose(switched.p, expected, atol=1e-12)
    a_expected = _fresh_sample(s.p, s.v, s.a, q_b, a_out=True)
    np.testing.assert_allclose(switched.a, a_expected, atol=1e-12)
    # it changed course at once: a jerk-limited switch moves a by up to j_max dt in a cycle
    assert np.abs(switched.a - continued.a).max() > 0.1 * L.j_max.min() * DT
    assert switched.seq_accepted == 1 and switched.k == 1
    # continuity: the jump in v and a over that cycle is bounded by a_max dt and j_max dt
    assert np.all(np.abs(switched.v - s.v) <= L.a_max * DT * (1 + TOL))
    assert np.all(np.abs(switched.a - s.a) <= L.j_max * DT * (1 + TOL))


def test_reaches_position_target_and_reports_it():
    planner = OtgPlanner(L, DT)
    q_t = np.array([0.5, -0.3, 0.8, 1.0, -0.5, 2.0])
    s = OtgState.hold(np.zeros(6))
    assert s.reached  # holding still counts as reached
    s = planner.step(s, JointTarget.position(q_t, 3))
    steps = 1
    while not s.reached:
        s = planner.step(s, JointTarget.position(q_t, 3))
        steps += 1
        assert steps < 2000
    np.testing.assert_allclose(s.p, q_t, atol=1e-9)
    np.testing.assert_allclose(s.v, 0, atol=1e-9)
    assert s.status is OtgStatus.REACHED
    assert steps == pytest.approx(s.duration / DT, abs=1.0)


def test_velocity_target_is_reached_and_braked_before_joint_limit():
    planner = OtgPlanner(L, DT)
    s = OtgState.hold(np.zeros(6))
    v_t = np.array([0.0, 0.0, 0.0, 0.0, 2.0, 0.0])
    for _ in range(100):
        s = planner.step(s, JointTarget.velocity(v_t, 0))
    np.testing.assert_allclose(s.v, v_t, atol=1e-9)
    for _ in range(1000):
        s = planner.step(s, JointTarget.velocity(v_t, 0))
    assert s.status is OtgStatus.LIMIT_STOP and "joint limit" in s.message
    assert s.p[4] <= L.q_upper[4] + 1e-9
    np.testing.assert_allclose(s.v, 0, atol=1e-9)


@pytest.mark.parametrize(
    "target, fragment",
    [
        (JointTarget.position([4.0, 0, 0, 0, 0, 0], 1), "J1"),
        (JointTarget.position([0, 0, 0, 0, 2.5, 0], 1), "J5"),
        (JointTarget.velocity([0, 0, 10.0, 0, 0, 0], 1), "velocity of J3"),
        (JointTarget.position([0, np.nan, 0, 0, 0, 0], 1), "finite"),
        (JointTarget.position([0, 0, 0], 1), "6 finite"),
    ],
)
def test_out_of_limit_targets_are_refused_and_motion_continues(target, fragment):
    assert fragment in validate_target(target, L)
    planner = OtgPlanner(L, DT)
    s = OtgState.hold(np.zeros(6))
    good = JointTarget.position(np.full(6, 0.3), 0)
    for _ in range(50):
        s = planner.step(s, good)
    ref = planner.step(s, good)
    refused = planner.step(s, target)
    assert refused.last_target_rejected and fragment in refused.message
    np.testing.assert_array_equal(refused.p, ref.p)  # the previous motion went on unchanged
    assert refused.seq_accepted == 0


def test_target_whose_trajectory_overshoots_a_limit_is_refused():
    planner = OtgPlanner(L, DT)
    # J5 moving at 4 rad/s towards its upper limit, 0.3 rad away: braking needs > 0.3 rad
    p = np.array([0, 0, 0, 0, L.q_upper[4] - 0.3, 0])
    s = replace(OtgState.hold(p), v=np.array([0, 0, 0, 0, 4.0, 0]))
    near_limit = np.array([0, 0, 0, 0, L.q_upper[4] - 0.01, 0])
    out = planner.step(s, JointTarget.position(near_limit, 0))
    assert out.last_target_rejected and "J5" in out.message and "limits" in out.message


def test_a_trajectory_too_long_for_ruckig_is_refused_and_motion_continues():
    """At 1e-6 of the limits a 1 rad move would take ~2e5 s: ruckig answers
    ErrorTrajectoryDuration (-101), a code its Python enum does not name (the binding raises
    ValueError). The target is refused like any other plan error; the cell goes on."""
    planner = OtgPlanner(L, DT)
    q0 = np.full(6, 0.3)
    crawl = JointTarget.position(q0 + 1.0, 1, limit_scale=1e-6)
    assert planner.plan(np.r_[q0, np.zeros(12)], crawl)[1].name == "Error"
    s = OtgState.hold(q0)
    good = JointTarget.position(q0 + 0.2, 0)
    for _ in range(20):
        s = planner.step(s, good)
    ref = planner.step(s, good)
    refused = planner.step(s, crawl)
    assert refused.last_target_rejected and "ruckig could not plan" in refused.message
    np.testing.assert_array_equal(refused.p, ref.p)
    assert refused.seq_accepted == 0


def _simulate(otg, context, schedule, t_end):
    """schedule: list of (time, JointTarget); returns samples of q, v, a at each cycle."""
    sim = Simulator(otg, context)
    port = otg.get_target_input_port()
    rows = []
    times = [t for t, _ in schedule] + [t_end]
    for (t0, target), t1 in zip(schedule, times[1:]):
        port.FixValue(context, target)
        for k in range(round(t0 / DT), round(t1 / DT)):
            sim.AdvanceTo((k + 1) * DT)
            rows.append(np.r_[otg.q_desired_port.Eval(context), otg.v_desired_port.Eval(context),
                              otg.a_desired_port.Eval(context)])
    return np.array(rows)


def test_leaf_system_reset_and_context_copy_reproduce_exactly():
    otg = OtgController(q0=np.zeros(6))
    schedule = [(0.0, JointTarget.position([1.0, 0.5, -0.5, 1.0, 0.5, -1.0], 0)),
                (0.21, JointTarget.position([-0.5, 0.2, 0.4, -1.0, 0.0, 1.0], 1)),
                (0.37, JointTarget.velocity([0.5, 0, 0, 0, 0, -1.0], 2))]
    ctx = otg.CreateDefaultContext()
    first = _simulate(otg, ctx, schedule, 0.6)
    second = _simulate(otg, otg.CreateDefaultContext(), schedule, 0.6)
    np.testing.assert_array_equal(first, second)
    # a copy of a mid-run context continues exactly like the original
    ctx = otg.CreateDefaultContext()
    _simulate(otg, ctx, schedule[:1], 0.1)
    copy = ctx.Clone()
    a = _simulate(otg, ctx, [(0.1, schedule[0][1]), *schedule[1:]], 0.6)
    b = _simulate(otg, copy, [(0.1, schedule[0][1]), *schedule[1:]], 0.6)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(a, first[-len(a):])


def test_leaf_system_outputs_and_status():
    otg = OtgController(q0=np.zeros(6))
    ctx = otg.CreateDefaultContext()
    assert otg.target_reached_port.Eval(ctx)[0] == 1.0  # holding at q0
    otg.get_target_input_port().FixValue(ctx, JointTarget.position(np.full(6, 0.2), 0))
    sim = Simulator(otg, ctx)
    sim.AdvanceTo(0.05)
    x = otg.state_desired_port.Eval(ctx)
    np.testing.assert_array_equal(x[:6], otg.q_desired_port.Eval(ctx))
    np.testing.assert_array_equal(x[6:], otg.v_desired_port.Eval(ctx))
    assert otg.target_reached_port.Eval(ctx)[0] == 0.0
    assert otg.status_port.Eval(ctx).status is OtgStatus.MOVING
    sim.AdvanceTo(2.0)
    assert otg.target_reached_port.Eval(ctx)[0] == 1.0
    np.testing.assert_allclose(otg.q_desired_port.Eval(ctx), 0.2, atol=1e-9)
    otg.get_target_input_port().FixValue(ctx, JointTarget.position(np.full(6, 9.0), 1))
    sim.AdvanceTo(2.01)
    status = otg.status_port.Eval(ctx)
    assert status.last_target_rejected and "outside" in status.message
    assert otg.target_reached_port.Eval(ctx)[0] == 0.0  # a refused target is never reached
    np.testing.assert_allclose(otg.q_desired_port.Eval(ctx), 0.2, atol=1e-9)
    otg.set_position(ctx, np.full(6, -0.1))
    np.testing.assert_array_equal(otg.q_desired_port.Eval(ctx), np.full(6, -0.1))


def test_constructor_errors():
    with pytest.raises(OtgConfigError, match="dt"):
        OtgController(dt=-0.002)
    with pytest.raises(OtgConfigError, match="q0"):
        OtgController(q0=np.zeros(5))
    with pytest.raises(OtgConfigError, match="limits"):
        OtgController(q0=np.array([5.0, 0, 0, 0, 0, 0]))
    with pytest.raises(OtgConfigError, match="MotionLimits"):
        OtgController(limits="fast")
    with pytest.raises(ValueError, match="scale"):
        MotionLimits.from_spec(scale=1.5)


def test_targets_and_states_are_immutable_so_context_copies_can_share_them():
    q = np.full(6, 0.3)
    target = JointTarget.position(q, 0)
    q[0] = 9.0  # the caller's array is copied
    assert target.q[0] == 0.3
    s = OtgPlanner(L, DT).step(OtgState.hold(np.zeros(6)), target)
    for arr in (target.q, target.v, s.p, s.v, s.a, s.origin):
        with pytest.raises(ValueError, match="read-only"):
            arr[0] = 1.0


# Bin picking seed 10 of a tried variant (session 26): the place line's start, J6 0.603 rad
# from its limit (WRAP_MARGIN is 0.6), 60 mm straight down.
_Q_FLIP = Q_NEAR_WRAP_MARGIN


def _flipped_path():
    """The place line's joint path as line_path built it before session 27: each knot's IK
    preferred wrist room, so after the first knot the wrist flipped (J4 - pi, -J5, J6 + pi)
    and the spline turns J4/J6 by ~pi within its first 10 mm."""
    from systems.motion.ik import solve_ik_gripper
    from systems.motion.kinematics import fk_gripper
    from systems.motion.path import JointPath, path_limits

    X0 = fk_gripper(_Q_FLIP)
    ls = np.linspace(0.0, 0.06, 7)
    qs, dqs, q = [], [], _Q_FLIP
    for s in ls:
        X = X0.copy()
        X[2, 3] -= s
        q = solve_ik_gripper(X, q).q
        Xa, Xb = X.copy(), X.copy()
        Xa[2, 3] += 1e-4
        Xb[2, 3] -= 1e-4
        qa, qb = solve_ik_gripper(Xa, q).q, solve_ik_gripper(Xb, q).q
        qs.append(q)
        dqs.append((qb - qa) / 2e-4)
    assert abs(qs[1][3] - qs[0][3]) > 3.0  # the flip this test is about
    lim = path_limits(ls, qs, dqs, L.v_max, L.a_max, L.j_max, 0.8)
    return JointPath(ls, qs, dqs, *lim, 0.0, 0.0)


def test_a_path_sample_past_a_speed_limit_brakes_the_arm_and_refuses_the_target():
    """Entered faster than its (tiny) speed limit and decelerating harder than it allows, the
    flipped path's 1-D profile runs backwards off its start, where the spline's extrapolation
    turns the wrist ever faster (the seed went past 1e5 rad). The OTG must brake from its last
    sample within the limits instead, and report the target refused."""
    path = _flipped_path()
    planner = OtgPlanner(L, DT)
    d1 = path.eval(0.0, 1)
    sd0, sdd0 = 1.27 * path.v_l, -9.3 * path.a_l  # as seed 10 entered it
    s = replace(OtgState.hold(_Q_FLIP), v=d1 * sd0, a=d1 * sdd0)
    assert np.all(np.abs(s.v) <= L.v_max)
    target = JointTarget.along(path, 1)
    speeds, braked_at = [], None
    for k in range(3000):
        s = planner.step(s, target)
        speeds.append(np.max(np.abs(s.v) / L.v_max))
        assert np.all(np.isfinite(s.p)) and np.all(np.abs(s.p) < 10.0)
        if braked_at is None and s.status is OtgStatus.LIMIT_STOP:
            braked_at = k
    assert braked_at is not None, "the path was followed past the speed limit"
    assert max(speeds) <= 1.0 + TOL
    assert s.seq_rejected == 1 and "past v_max" in s.message
    assert s.reached and np.all(np.abs(s.v) < 1e-9)
