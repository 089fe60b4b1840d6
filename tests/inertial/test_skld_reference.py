"""The SKLD reference Sigma_fQ and threshold: their principle (benchmarks.inertial_tuning).

Sigma_fQ holds the widths the estimate has when its angle error has come down to ~1 deg
(measured on tuning trials), one per feature: an estimate with those widths and no error
must switch, a narrower one too (the estimate's variances are floored at the reference's),
a wide or wrong one must not, and the tuning code must find the target point and the
config from a trace.
"""

import numpy as np
import pytest
from pydrake.math import RigidTransform

from benchmarks.inertial_tuning import config_from_widths, replay, target_point, target_widths
from systems.inertial.consistency import EstimateStatus
from systems.inertial.reference import rod_f_Q
from systems.inertial.skld import floor_at_reference, reference_covariance, symmetric_kl
from systems.inertial.skld_system import SkldConfig
from tests.inertial.helpers import rod_phi_S


def _S_Q(cfg):
    return reference_covariance(rod_f_Q(), cfg.rel_sigma_mass, cfg.rel_sigma_inertia,
                                cfg.abs_sigma_inertia)


def test_an_estimate_with_the_target_widths_and_no_error_switches():
    cfg = SkldConfig()
    S_Q = _S_Q(cfg)
    assert symmetric_kl(rod_f_Q(), S_Q, rod_f_Q(), S_Q) == pytest.approx(0.0, abs=1e-9)
    # widths within a factor 2 of the target and each feature one own sigma off: switches
    sig = np.sqrt(np.diag(S_Q))
    for k in (0.5, 2.0):
        f_o = rod_f_Q() + k * sig
        assert symmetric_kl(f_o, k**2 * S_Q, rod_f_Q(), S_Q) < cfg.threshold


def test_a_narrower_estimate_is_as_good_as_the_reference_once_floored():
    """Eq. 7 as printed penalises an estimate more precise than the reference (a 16x
    narrower mass: J > threshold); floored at the reference's widths it switches, and a
    narrow estimate whose mass is 6 reference sigmas off still does not."""
    cfg = SkldConfig()
    S_Q = _S_Q(cfg)
    S_o = S_Q.copy()
    S_o[0, 0] /= 16.0**2
    S_o[3, 3] /= 8.0**2  # and a 8x narrower I3 (one tuning trial's)
    assert symmetric_kl(rod_f_Q(), S_o, rod_f_Q(), S_Q) > cfg.threshold
    floored = floor_at_reference(S_o, S_Q)
    assert np.diag(floored) == pytest.approx(np.diag(S_Q))
    assert symmetric_kl(rod_f_Q(), floored, rod_f_Q(), S_Q) == pytest.approx(0.0, abs=1e-9)
    f_o = rod_f_Q() + np.array([6.0 * np.sqrt(S_Q[0, 0]), 0.0, 0.0, 0.0])
    assert symmetric_kl(f_o, floored, rod_f_Q(), S_Q) > cfg.threshold


def test_floor_keeps_wider_features_and_correlations():
    S_Q = np.diag([1.0, 1.0, 4.0])
    S_o = np.array([[9.0, 0.5, 0.0], [0.5, 0.25, 0.1], [0.0, 0.1, 1.0]])
    F = floor_at_reference(S_o, S_Q)
    assert np.diag(F) == pytest.approx([9.0, 1.0, 4.0])
    assert F - np.diag(np.diag(F)) == pytest.approx(S_o - np.diag(np.diag(S_o)))
    assert np.linalg.eigvalsh(F)[0] > 0.0


def test_the_switch_floors_the_estimate_by_default():
    """SkldSwitch.evaluate on an exact rod estimate whose mass is known 16x better than
    the reference: switches with the floor, not with Eq. 7 as printed."""
    from systems.inertial.skld_system import SkldSwitch

    phi = rod_phi_S(RigidTransform([0.0, 0.01, 0.15]))
    Sigma = np.diag([(1e-4) ** 2] + [3e-5**2] * 3 + [1e-4**2] * 6)
    J_floor, _, _ = SkldSwitch(SkldConfig()).evaluate(phi, Sigma)
    J_eq7, _, _ = SkldSwitch(SkldConfig(floor_estimate=False)).evaluate(phi, Sigma)
    assert J_floor < SkldConfig().threshold < J_eq7


def test_a_wide_estimate_does_not_switch():
    cfg = SkldConfig()
    S_Q = _S_Q(cfg)
    assert symmetric_kl(rod_f_Q(), 100.0 * S_Q, rod_f_Q(), S_Q) > cfg.threshold


def test_a_clearly_wrong_mass_does_not_switch():
    cfg = SkldConfig()
    S_Q = _S_Q(cfg)
    f_o = rod_f_Q() + np.array([6.0 * np.sqrt(S_Q[0, 0]), 0.0, 0.0, 0.0])
    assert symmetric_kl(f_o, S_Q, rod_f_Q(), S_Q) > cfg.threshold


def _trace(widths_scale, angles, status=EstimateStatus.CONSISTENT):
    """Trace points of an exact rod estimate with Sigma_phi shrinking over time."""
    phi = rod_phi_S(RigidTransform([0.0, 0.01, 0.15]))
    base = np.diag([2e-3**2] + [5e-5**2] * 3 + [1.5e-4**2] * 6)
    return [dict(t=0.3 + 0.01 * i, status=int(status), phi=phi.tolist(),
                 Sigma_phi=(s**2 * base).ravel().tolist(), angle_error_deg=a)
            for i, (s, a) in enumerate(zip(widths_scale, angles))]


def test_target_point_is_where_the_angle_error_stays_below_1_deg():
    trace = _trace([4, 3, 2, 1.5, 1.2, 1.0], [3.0, 0.5, 1.5, 0.8, 0.6, 0.9])
    assert target_point(trace)["t"] == pytest.approx(0.33)  # after the 1.5 deg point
    assert target_point(_trace([1, 1], [2.0, 1.2])) is None


def test_config_from_widths_and_replay_switch_at_the_target():
    rows = [dict(held=True, trace=_trace([8, 4, 2, 1, 0.5, 0.25],
                                         [5.0, 2.0, 0.7, 0.5, 0.4, 0.3]))]
    rows.append(dict(held=False, trace=rows[0]["trace"]))  # slipped: not used
    med, W, times = target_widths(rows)
    assert W.shape == (1, 4) and times[0] == pytest.approx(0.32)
    derived = config_from_widths(med)
    assert derived["rel_sigma_mass"] == pytest.approx(med[0] / rod_f_Q()[0])
    cfg = SkldConfig(threshold=SkldConfig().threshold, **derived)
    got = replay(rows, cfg)
    assert got["trials"] == 1 and got["switched"] == 1
    # J is smallest at the target widths: the switch fires at or just before them
    assert 0.31 - 1e-9 <= got["switch_time_s_median"] <= 0.32 + 1e-9


def test_reference_covariance_takes_one_floor_per_moment():
    f_Q = rod_f_Q()
    S = reference_covariance(f_Q, 0.005, 0.0, (1e-4, 2e-4, 3e-5))
    assert np.sqrt(np.diag(S)) == pytest.approx([0.005 * f_Q[0], 1e-4, 2e-4, 3e-5])
    # a scalar floor is the same for the three moments
    S1 = reference_covariance(f_Q, 0.005, 0.0, 2e-4)
    assert np.sqrt(np.diag(S1))[1:] == pytest.approx([2e-4] * 3)
    with pytest.raises(ValueError, match="abs_sigma_inertia"):
        reference_covariance(f_Q, 0.005, 0.0, (1e-4, 2e-4))
    with pytest.raises(ValueError, match="abs_sigma_inertia"):
        reference_covariance(f_Q, 0.005, 0.0, -1e-4)


def test_per_moment_widths_follow_each_moments_own_target():
    """The moments' target widths differ (here 1.8, 2.7, 3.2e-4 kg m^2): the derived
    reference has each moment's own width, and an estimate at exactly those widths has
    J_KL = 0, while the one-floor (median) reference penalises its narrow I3."""
    phi = rod_phi_S(RigidTransform([0.0, 0.01, 0.15]))
    base = np.diag([2e-3**2] + [5e-5**2] * 3 + [1.5e-4**2] * 6)
    rows = [dict(held=True, trace=[dict(t=0.4, status=int(EstimateStatus.CONSISTENT),
                                        phi=phi.tolist(), Sigma_phi=base.ravel().tolist(),
                                        angle_error_deg=0.5)])]
    med, _, _ = target_widths(rows)
    per = config_from_widths(med)
    one = config_from_widths(med, per_moment=False)
    assert per["abs_sigma_inertia"] == pytest.approx(tuple(med[1:]))
    assert one["abs_sigma_inertia"] == pytest.approx(np.median(med[1:]))
    from benchmarks.inertial_tuning import features

    f_o, S_o = features(rows[0]["trace"][0])
    # with f_o = f_Q only the shapes differ: per-moment widths leave the features'
    # correlations, one floor also the unequal widths
    S_diag = np.diag(np.diag(S_o))
    assert symmetric_kl(f_o, S_diag, f_o, _S_Q(SkldConfig(**per))) == pytest.approx(
        0.0, abs=1e-9)
    J_per = symmetric_kl(f_o, S_o, f_o, _S_Q(SkldConfig(**per)))
    J_one = symmetric_kl(f_o, S_o, f_o, _S_Q(SkldConfig(**one)))
    assert J_one > J_per + 0.05


def test_default_reference_has_a_width_per_feature():
    cfg = SkldConfig()
    sig = np.sqrt(np.diag(_S_Q(cfg)))
    assert sig.shape == (4,) and np.all(sig > 0.0)
