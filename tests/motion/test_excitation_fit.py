"""Excitation fitted into the plain transfer: limits, lengthening, amplitudes, spectrum."""

from dataclasses import replace

import numpy as np
import pytest

from benchmarks.motion import typical_cycle
from systems.motion.excitation import (
    ExcitationParamError,
    ExcitationParams,
    estimation_excitation,
    excitation_offset,
    excitation_offsets,
    fit_scale,
)
from systems.motion.otg_core import JointTarget, MotionLimits, OtgPlanner, OtgState

L = MotionLimits.from_spec()
DT = 0.002
TOL = 1e-6
EXC = estimation_excitation()


def _run(planner, q0, target, switch=None):
    s = OtgState.hold(q0)
    H = [np.r_[s.p, s.v, s.a]]
    for k in range(5000):
        if switch is not None and k == switch[0]:
            target = switch[1]
        s = planner.step(s, target)
        assert not s.last_target_rejected, s.message
        H.append(np.r_[s.p, s.v, s.a])
        if s.reached and s.seq_accepted == target.seq:
            return np.array(H)
    raise AssertionError("did not finish")


def _assert_within_limits(H):
    p, v, a = H[:, :6], H[:, 6:12], H[:, 12:]
    assert np.all(p >= L.q_lower - 1e-9) and np.all(p <= L.q_upper + 1e-9)
    assert np.all(np.abs(v) <= L.v_max * (1 + TOL))
    assert np.all(np.abs(a) <= L.a_max * (1 + TOL))
    assert np.all(np.abs(np.diff(a, axis=0)) <= L.j_max * DT * (1 + TOL))


@pytest.fixture(scope="module")
def transfer():
    c = typical_cycle()
    return c["depart"].q_end, c["transfer"].targets(0)[0]


def test_vectorised_offsets_match_the_scalar_ones():
    t = np.linspace(-0.1, 1.0, 301)
    S = excitation_offsets(EXC, t, 0.85)
    for i in range(0, 301, 7):
        np.testing.assert_allclose(S[:, i, :], excitation_offset(EXC, t[i], 0.85), atol=1e-12)


def test_fit_scale_is_the_largest_that_keeps_the_limits():
    n = 400
    p = np.tile(0.5 * (L.q_lower + L.q_upper), (n, 1))
    v = np.zeros((n, 6))
    v[:, 3] = 0.5 * L.v_max[3]  # J4 already at half its speed
    a = np.zeros((n, 6))
    big = replace(EXC, amplitude=[1.0, 1.0, 1.0])
    k = fit_scale(big, p, v, a, DT, L.q_lower, L.q_upper, L.v_max, L.a_max, L.j_max)
    assert np.all((k > 0) & (k < 1))
    S = excitation_offsets(big, DT * np.arange(n), (n - 1) * DT)

    def worst(kk):  # largest ratio to a limit of the sum, per hand joint
        vv, aa = v[:, 3:] + kk * S[1], a[:, 3:] + kk * S[2]
        return np.max([np.abs(vv).max(0) / L.v_max[3:], np.abs(aa).max(0) / L.a_max[3:],
                       np.abs(np.diff(aa, axis=0)).max(0) / (L.j_max[3:] * DT)], axis=0)

    assert np.all(worst(k) <= 1 + 1e-9)
    assert np.all(worst(k * 1.01) > 1)  # tight: 1 % more breaks a limit


def test_excitation_fits_into_the_typical_transfer(transfer):
    """No lengthening where it fits; the sum within every limit; the amplitudes at least
    the floor; OTG output = the (hand-shared) plan + the fitted sinusoids exactly."""
    q0, plain_target = transfer
    planner = OtgPlanner(L, DT)
    plain = _run(planner, q0, plain_target)
    target = replace(plain_target, excitation=EXC)
    excited = _run(planner, q0, target)
    _assert_within_limits(excited)
    T0, T = (len(plain) - 1) * DT, (len(excited) - 1) * DT
    assert T <= 1.10 * T0  # the goal: lengthening <= 10 %
    origin = np.r_[q0, np.zeros(12)]
    eff = planner.excitation_of(origin, target)
    k = np.asarray(eff.amplitude) / np.asarray(EXC.amplitude)
    assert np.all(k >= EXC.fit_floor) and np.all(k <= 1 + 1e-12)
    traj, _ = planner.plan(origin, target)
    base = np.array([traj.at_time(i * DT)[0] for i in range(len(excited))])
    S = excitation_offsets(eff, DT * np.arange(len(excited)), traj.duration)
    np.testing.assert_allclose(excited[:, 3:6] - base[:, 3:6], S[0], atol=1e-12)
    # the first 0.5 s carry the excitation: the spectrum of J4..J6's offsets peaks at
    # their own frequency (1.5 / 2.0 / 2.5 Hz), with at least half the amplitude reached
    n5 = int(0.5 / DT)
    assert np.all(np.abs(S[0, :n5]).max(axis=0) >= 0.5 * np.asarray(eff.amplitude))
    freqs = np.fft.rfftfreq(8192, DT)
    for i, f in enumerate(EXC.frequency):
        spec = np.abs(np.fft.rfft(S[0, :, i], 8192))
        assert abs(freqs[np.argmax(spec)] - f) < 0.35


def test_excitation_that_does_not_fit_stretches_the_transfer_only_as_needed(transfer):
    q0, plain_target = transfer
    planner = OtgPlanner(L, DT)
    T0 = planner.plan(np.r_[q0, np.zeros(12)], plain_target)[0].duration
    greedy = replace(EXC, amplitude=[0.3, 0.3, 0.3], fit_floor=0.5)
    target = replace(plain_target, excitation=greedy)
    H = _run(planner, q0, target)
    _assert_within_limits(H)
    T = planner.plan(np.r_[q0, np.zeros(12)], target)[0].duration
    assert T0 < T <= greedy.max_lengthen * T0 + 1e-9
    eff = planner.excitation_of(np.r_[q0, np.zeros(12)], target)
    k = np.asarray(eff.amplitude) / 0.3
    assert np.all(k >= greedy.fit_floor) or T == pytest.approx(greedy.max_lengthen * T0)
    # the shortest that fits (to stretch_step): 2 steps shorter does not fit
    shorter = planner._calc(np.r_[q0, np.zeros(12)], plain_target, None,
                            T / (1 + greedy.stretch_step) ** 2)
    assert shorter[0].duration < T


def test_switch_during_fitted_excitation_is_continuous(transfer):
    q0, plain_target = transfer
    planner = OtgPlanner(L, DT)
    target = replace(plain_target, excitation=EXC)
    place_q = plain_target.q + np.array([0.05, -0.03, 0.02, 0.3, -0.1, 0.5])
    for k_switch in np.random.default_rng(7).integers(1, 380, 6):
        H = _run(planner, q0, target, (int(k_switch), JointTarget.position(place_q, 1)))
        _assert_within_limits(H)
        np.testing.assert_allclose(H[-1, :6], place_q, atol=1e-9)


@pytest.mark.parametrize("kwargs, fragment", [
    ({"fit_floor": 1.5}, "fit_floor"),
    ({"max_lengthen": 1.0, "lengthen": 1.2}, "max_lengthen"),
    ({"stretch_step": 0.0}, "stretch_step"),
])
def test_fit_parameter_errors(kwargs, fragment):
    with pytest.raises(ExcitationParamError, match=fragment):
        ExcitationParams(**kwargs)
