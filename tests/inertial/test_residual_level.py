"""estimators.residual_level: the whitened residual of all data at the current estimate.

Synthetic data y = V phi + e with e ~ N(0, (k sigma)^2) per row, weighted with the nominal
sigma: the mean whitened squared residual per row is k^2 (1 - 10 / (6 n)) at the fitted phi,
so it approaches 1 for honest noise and k^2 for noise k times the nominal one.
"""

import numpy as np
import pytest

from systems.inertial.estimators import (
    EstimatorMethod,
    covariance,
    init_state,
    residual_level,
    update,
)
from tests.inertial.helpers import random_motion, random_phi

SIGMA = np.array([0.05, 0.05, 0.05, 0.003, 0.003, 0.003])  # [N x3, N m x3]
P0 = np.array([1.0] + [1e-2] * 3 + [1e-4] * 6)
N_SAMPLES = 400
METHODS = [EstimatorMethod.RLS, EstimatorMethod.RIV, EstimatorMethod.RTLS]


def _data(seed: int, n: int = N_SAMPLES):
    """Exact regressors of random motions, a random physical phi, unit whitened noise."""
    from systems.inertial.data_matrix import data_matrix

    rng = np.random.default_rng(seed)
    phi = random_phi(rng)
    V = np.array([data_matrix(*random_motion(rng)) for _ in range(n)])
    unit = rng.normal(size=(n, 6))
    # instruments: the same motion seen through independent (small) errors
    Z = V + 1e-3 * rng.normal(size=V.shape)
    return phi, V, Z, unit


def _run(method, V, Z, y):
    # RTLS: the regressor is (nearly) noise-free here, so its columns get a tiny noise level
    st = init_state(method, np.zeros(10), P0,
                    column_noise=np.full(10, 1e-4) if method == EstimatorMethod.RTLS else None)
    for Vk, Zk, yk in zip(V, Z, y, strict=True):
        st = update(st, Vk, Zk if method == EstimatorMethod.RIV else None, yk, SIGMA)
    return st


def _brute_force(st, V, y):
    e = y - V @ st.phi
    return float(np.sum(e**2 / SIGMA**2)) / (6.0 * len(y))


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("k", [1.0, 2.0, 3.0])
def test_residual_level_is_the_noise_variance_ratio(method, k):
    phi, V, Z, unit = _data(11)
    y = V @ phi + k * SIGMA * unit
    st = _run(method, V, Z, y)
    np.testing.assert_allclose(st.phi, phi, rtol=0.0, atol=0.01 * k)  # it fitted
    assert residual_level(st) == pytest.approx(k**2, rel=0.15)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("k", [1.0, 3.0])
def test_residual_level_equals_the_brute_force_mean_at_the_current_phi(method, k):
    phi, V, Z, unit = _data(12)
    # a bad start: the first 30 samples carry an unmodelled force (large residuals then)
    y = V @ phi + k * SIGMA * unit
    y[:30, :3] += 0.5
    # (RTLS from one sample is underdetermined, 6 rows for 10 unknowns: its phi is then
    # arbitrary, ~1e8, and the sufficient statistics cancel catastrophically; from 2 on)
    for n in ((2,) if method == EstimatorMethod.RTLS else (1,)) + (7, 60, N_SAMPLES):
        st = _run(method, V[:n], Z[:n], y[:n])
        brute = _brute_force(st, V[:n], y[:n])
        assert st.n == n
        assert residual_level(st) == pytest.approx(max(1.0, brute), rel=1e-6)


def test_residual_level_of_no_data_is_one():
    st = init_state(EstimatorMethod.RIV, np.zeros(10), P0)
    assert residual_level(st) == 1.0


@pytest.mark.parametrize("method", METHODS)
def test_covariance_scales_with_the_residual_level(method):
    """Same regressors, noise 1x and 3x: the covariance differs by the level ratio only."""
    phi, V, Z, unit = _data(13)
    st1 = _run(method, V, Z, V @ phi + SIGMA * unit)
    st3 = _run(method, V, Z, V @ phi + 3.0 * SIGMA * unit)
    r1, r3 = residual_level(st1), residual_level(st3)
    assert r3 / r1 == pytest.approx(9.0, rel=0.15)
    C1, C3 = covariance(st1), covariance(st3)
    np.testing.assert_allclose(C3, (r3 / r1) * C1, rtol=1e-6, atol=1e-12 * np.max(np.abs(C1)))
