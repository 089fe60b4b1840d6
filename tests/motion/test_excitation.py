"""Excitation: smooth envelope, bounds, limits of the superposition, switching, conditioning."""

import numpy as np
import pytest

from models.specs import LAYOUT
from systems.motion.excitation import (
    ExcitationParamError,
    ExcitationParams,
    default_excitation,
    excitation_bounds,
    excitation_offset,
    scale_to_limits,
)
from systems.motion.excitation_quality import data_matrix_condition
from systems.motion.ik import solve_ik_gripper
from systems.motion.otg_core import JointTarget, MotionLimits, OtgPlanner, OtgState
from systems.motion.primitives import gripper_pose

DT = 0.002
L = MotionLimits.from_spec()
EXC = default_excitation(L.v_max, L.a_max, L.j_max)
Q_HOME = np.array([0.0, 0.3, 1.5, 0.0, 1.3, 0.0])
Q_BIN = solve_ik_gripper(gripper_pose((*LAYOUT.bin_center_xy, 0.2), 0.0), Q_HOME).q
Q_FEEDER = solve_ik_gripper(gripper_pose((*LAYOUT.feeder_xyz[:2], 0.15), 0.0), Q_HOME).q
TOL = 1e-6


def test_offset_derivatives_are_consistent_and_vanish_at_the_ends():
    T_end = 1.5
    h = 1e-6
    for t in np.linspace(0.01, T_end - 0.01, 37):
        s = excitation_offset(EXC, t, T_end)
        for n in range(3):
            num = (excitation_offset(EXC, t + h, T_end)[n]
                   - excitation_offset(EXC, t - h, T_end)[n]) / (2 * h)
            np.testing.assert_allclose(num, s[n + 1], atol=1e-5 * max(1, np.abs(s[n + 1]).max()))
    for t in (0.0, T_end):
        np.testing.assert_array_equal(excitation_offset(EXC, t, T_end), 0.0)
    for t in (1e-9, T_end - 1e-9):  # p, v, a tend to 0 at both ends: continuous
        np.testing.assert_allclose(excitation_offset(EXC, t, T_end)[:3], 0.0, atol=1e-6)


def test_bounds_hold_on_dense_samples():
    T_end = 2.0
    b = excitation_bounds(EXC)
    S = np.array([excitation_offset(EXC, t, T_end) for t in np.linspace(0, T_end, 4001)])
    assert np.all(np.abs(S).max(axis=0) <= b * (1 + 1e-12))


def test_scaling_respects_the_share_of_the_limits():
    for share in (0.3, 0.7):
        p = scale_to_limits(ExcitationParams(), L.v_max, L.a_max, L.j_max, share)
        b = excitation_bounds(p)
        lim = np.vstack([L.v_max[3:], L.a_max[3:], L.j_max[3:]])
        assert np.all(b[1:] <= share * lim * (1 + 1e-12))
        assert np.any(np.isclose(b[1:], share * lim))  # as large as allowed


def _estimation_run(planner, switch_cycle=None, place_q=None):
    s = OtgState.hold(Q_BIN)
    target = JointTarget.position(Q_FEEDER, 0, excitation=EXC)
    H = [np.r_[s.p, s.v, s.a]]
    for k in range(3000):
        if k == switch_cycle:
            target = JointTarget.position(place_q, 1)
        s = planner.step(s, target)
        H.append(np.r_[s.p, s.v, s.a])
        if s.reached and k > 1:
            break
    return np.array(H), s


def _assert_within_limits(H):
    p, v, a = H[:, :6], H[:, 6:12], H[:, 12:]
    assert np.all(p >= L.q_lower - 1e-9) and np.all(p <= L.q_upper + 1e-9)
    assert np.all(np.abs(v) <= L.v_max * (1 + TOL))
    assert np.all(np.abs(a) <= L.a_max * (1 + TOL))
    assert np.all(np.abs(np.diff(a, axis=0)) <= L.j_max * DT * (1 + TOL))
    assert np.all(np.abs(np.diff(v, axis=0)) <= L.a_max * DT * (1 + TOL))


def test_estimation_trajectory_stays_within_all_limits_and_ends_at_target():
    H, s = _estimation_run(OtgPlanner(L))
    _assert_within_limits(H)
    np.testing.assert_allclose(s.p, Q_FEEDER, atol=1e-9)
    hand = H[:, 3:6] - np.linspace(H[0, 3:6], H[-1, 3:6], len(H))
    assert np.abs(hand).max() > 0.5 * min(EXC.amplitude)  # the hand joints really oscillate


def test_switch_to_place_at_random_instants_is_continuous():
    rng = np.random.default_rng(42)
    planner = OtgPlanner(L)
    place_q = Q_FEEDER + np.array([0.05, -0.03, 0.02, 0.3, -0.1, 0.5])
    for k_switch in rng.integers(1, 500, 8):
        H, s = _estimation_run(planner, int(k_switch), place_q)
        _assert_within_limits(H)
        np.testing.assert_allclose(s.p, place_q, atol=1e-9)


def test_excitation_improves_the_data_matrix_condition():
    planner = OtgPlanner(L)
    H_exc, _ = _estimation_run(planner)
    s = OtgState.hold(Q_BIN)
    rows = []
    while True:
        s = planner.step(s, JointTarget.position(Q_FEEDER, 0))
        rows.append(np.r_[s.p, s.v, s.a])
        if s.reached:
            break
    H_plain = np.array(rows)
    c_exc = data_matrix_condition(H_exc[:, :6], H_exc[:, 6:12], H_exc[:, 12:])
    c_plain = data_matrix_condition(H_plain[:, :6], H_plain[:, 6:12], H_plain[:, 12:])
    assert c_exc < 0.5 * c_plain
    assert np.isfinite(c_exc)
    # the excited transfer is stretched by at least the lengthen factor (paper: about
    # +20 %), more when the hand joints' reduced limits dominate, as here
    assert EXC.lengthen * len(H_plain) - 2 <= len(H_exc) < 2.0 * len(H_plain)


@pytest.mark.parametrize(
    "kwargs, fragment",
    [
        ({"amplitude": (0.1, 0.1)}, "amplitude"),
        ({"amplitude": (-0.1, 0.1, 0.1)}, "amplitude"),
        ({"frequency": (1.0, 0.0, 1.0)}, "frequency"),
        ({"ramp_time": 0.0}, "ramp_time"),
        ({"min_duration": 0.1}, "min_duration"),
        ({"phase": (0.0, np.nan, 0.0)}, "phase"),
    ],
)
def test_parameter_errors(kwargs, fragment):
    with pytest.raises(ExcitationParamError, match=fragment):
        ExcitationParams(**kwargs)


def test_excitation_with_velocity_target_is_refused():
    planner = OtgPlanner(L)
    bad = JointTarget(JointTarget.velocity(np.zeros(6), 0).mode, np.zeros(6), np.zeros(6), 0, EXC)
    s = planner.step(OtgState.hold(Q_BIN), bad)
    assert s.last_target_rejected and "excitation" in s.message
    with pytest.raises(ExcitationParamError, match="share"):
        scale_to_limits(EXC, L.v_max, L.a_max, L.j_max, share=1.5)
