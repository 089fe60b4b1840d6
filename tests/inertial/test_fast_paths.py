"""The real-time fast paths of the inertial chain give the numbers of the plain ones.

* the batched unscented transform of the invariant features (one stacked eigvalsh over
  the 2n+1 sigma points) against the point-by-point transform;
* SkldSwitch reuses its last evaluation only while phi and Sigma_phi are unchanged;
* InertialParameterEstimator computes Sigma_phi and the status once per estimate, and in
  IDLE reads no sensor input and keeps the estimate.
"""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from systems.inertial.consistency import EstimateStatus, classify
from systems.inertial.estimator_system import EstimatorConfig, InertialParameterEstimator
from systems.inertial.estimators import covariance
from systems.inertial.skld import (
    UnscentedParams,
    feature_distribution,
    inertial_features,
    inertial_features_batch,
    scaled_unscented_transform,
)
from systems.inertial.skld_system import SkldSwitch
from tests.inertial.helpers import random_phi
from tests.inertial.test_systems import PHI_ROD, _run_estimator


def _random_covariance(rng, scale):
    A = rng.normal(size=(10, 10))
    return A @ A.T * scale


def test_batched_features_equal_the_single_ones():
    rng = np.random.default_rng(3)
    phis = np.array([random_phi(rng) for _ in range(50)] + [PHI_ROD])
    single = np.array([inertial_features(p) for p in phis])
    np.testing.assert_allclose(inertial_features_batch(phis), single, rtol=1e-13, atol=0.0)


@pytest.mark.parametrize("alpha", [0.5, 0.2, 1.0])
def test_batched_unscented_transform_equals_the_point_by_point_one(alpha):
    rng = np.random.default_rng(4)
    params = UnscentedParams(alpha=alpha)
    for k in range(60):
        phi = PHI_ROD if k == 0 else random_phi(rng)
        S = _random_covariance(rng, 10.0 ** rng.uniform(-13, -6))
        mu0, C0 = scaled_unscented_transform(inertial_features, phi, S, params)
        mu1, C1 = feature_distribution(phi, S, params)
        np.testing.assert_allclose(mu1, mu0, rtol=1e-12, atol=0.0)
        # covariance entries relative to sqrt(C_ii C_jj): the transform's own rounding
        # (features ~1e-3 whose sigma points lie ~1e-7 apart, weights up to |24| at
        # alpha = 0.2) allows ~1e-11..1e-10 between two summation orders
        scale = np.sqrt(np.outer(np.diag(C0), np.diag(C0)))
        assert np.max(np.abs(C1 - C0) / scale) < 1e-9


def test_skld_memo_follows_its_inputs():
    sw = SkldSwitch()
    ctx = sw.CreateDefaultContext()
    sim = Simulator(sw, ctx)
    sw.status_input.FixValue(ctx, [float(EstimateStatus.CONSISTENT)])
    sw.phi_input.FixValue(ctx, PHI_ROD)
    J_seen = []
    for t, s in ((0.01, 1e-6), (0.02, 1e-6), (0.03, 4e-6), (0.04, 1e-6)):
        Sigma = np.diag([s**2 * 1e4] + [s**2] * 3 + [s**2 * 1e-2] * 6)
        sw.Sigma_input.FixValue(ctx, Sigma.ravel())
        sim.AdvanceTo(t)
        J, f_o, S_o = sw.evaluate(PHI_ROD, Sigma)  # the plain evaluation
        assert sw.J_output.Eval(ctx)[0] == J
        np.testing.assert_array_equal(sw.features_output.Eval(ctx),
                                      np.concatenate([f_o, np.diag(S_o)]))
        J_seen.append(J)
    assert J_seen[0] == J_seen[1] == J_seen[3] != J_seen[2]


def test_estimator_fast_paths_keep_its_numbers():
    est, ctx = _run_estimator(EstimatorConfig().method, T=1.0)
    st = ctx.get_abstract_state(0).get_value()
    Sigma = covariance(st.est) * est._kcorr
    np.testing.assert_array_equal(est.Sigma_output.Eval(ctx), Sigma.ravel())
    status = classify(st.est.phi, Sigma, st.est.n, EstimatorConfig().bounds)
    assert est.status_output.Eval(ctx)[0] == float(status)
    np.testing.assert_array_equal(est.sigma_phi(ctx), Sigma)
    est.sigma_phi(ctx)[0, 0] = -1.0  # a copy: the memo stays intact
    assert est.Sigma_output.Eval(ctx)[0] == Sigma[0, 0]


def test_idle_estimator_reads_no_input_and_keeps_its_estimate():
    est = InertialParameterEstimator(gripper_phi=lambda o: np.zeros(10))
    ctx = est.CreateDefaultContext()
    est.mode_input.FixValue(ctx, [0.0])  # IDLE; the sensor inputs are left unconnected
    Simulator(est, ctx).AdvanceTo(0.02)
    assert est.n_samples_output.Eval(ctx)[0] == 0.0
    assert EstimateStatus(int(est.status_output.Eval(ctx)[0])) == EstimateStatus.NOT_STARTED
