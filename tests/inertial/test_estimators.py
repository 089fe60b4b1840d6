"""RLS / RIV / RTLS: convergence, consistency with noise, observability, typed errors."""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw

from models.specs import FT_SENSOR, IMU
from systems.inertial.consistency import (
    ConsistencyConfigError,
    EstimateStatus,
    ObservabilityBounds,
    classify,
    is_physical,
)
from systems.inertial.data_matrix import data_matrix
from systems.inertial.estimators import (
    EstimatorArgumentError,
    EstimatorMethod,
    covariance,
    init_state,
    regressor_column_noise,
    update,
)
from systems.inertial.prefilter import Prefilter, correlation_factor
from tests.inertial.helpers import random_phi, rod_phi_S

SIGMA = np.array([FT_SENSOR.force_noise_sigma] * 3 + [FT_SENSOR.torque_noise_sigma] * 3)
P0 = np.array([1.0] + [0.1] * 3 + [0.01] * 6)
DT = 1.0 / FT_SENSOR.rate_hz
SIGMA_ALPHA = IMU.gyro_noise_density * np.sqrt(0.5 * IMU.rate_hz) * np.sqrt(2.0) / DT
SIGMA_OMEGA = IMU.gyro_noise_density * np.sqrt(0.5 * IMU.rate_hz)


def _motion(t):
    """Smooth excitation: sinusoids in orientation rates, a swinging translation."""
    w = np.array([3.0 * np.sin(15.0 * t), 2.5 * np.sin(17.0 * t + 1.0), 3.0 * np.sin(19.0 * t)])
    al = np.array([45.0 * np.cos(15.0 * t), 42.5 * np.cos(17.0 * t + 1.0), 57.0 * np.cos(19 * t)])
    a = np.array([2.0 * np.sin(5.0 * t), -1.5 * np.cos(6.0 * t), 1.0 * np.sin(7.0 * t)])
    ang = 0.6 * np.sin(3.0 * t)
    g = 9.81 * np.array([np.sin(ang), 0.3 * np.sin(2.0 * t), -np.cos(ang)])
    return a, g, w, al


CUTOFF = 10.0  # prefilter [Hz]
ORDER = 4
KF = correlation_factor(CUTOFF, FT_SENSOR.rate_hz)


def _run(method, phi, n, rng, noisy, static=False, prefilter=True):
    """Feed n samples; with noise, both sides are prefiltered as in the LeafSystem."""
    filt = Prefilter.butterworth(CUTOFF, FT_SENSOR.rate_hz, ORDER)
    zf = filt.initial_state(126)
    bw = np.sqrt(CUTOFF / (0.5 * FT_SENSOR.rate_hz))
    scale = bw if (noisy and prefilter) else 1.0
    col = regressor_column_noise(SIGMA * scale, IMU.accel_noise_sigma * scale,
                                 SIGMA_OMEGA * scale, SIGMA_ALPHA * scale ** 3)
    st = init_state(method, np.zeros(10), P0, column_noise=col)
    n_w_prev = np.zeros(3)
    for k in range(n):
        a, g, w, al = _motion(0.0 if static else k * DT)
        if static:
            g = np.array([0.0, 0.0, -9.81])
        V_true = data_matrix(a, g, w, al)
        y = V_true @ phi
        V, Z = V_true, V_true
        if noisy:
            # IMU as in the pipeline: white gyro noise, alpha by differencing the gyro
            n_w = rng.normal(scale=SIGMA_OMEGA, size=3)
            y = y + rng.normal(size=6) * SIGMA
            V = data_matrix(a + rng.normal(scale=IMU.accel_noise_sigma, size=3), g,
                            w + n_w, al + (n_w - n_w_prev) / DT)
            n_w_prev = n_w
            Z = data_matrix(a + rng.normal(scale=0.02, size=3), g,
                            w + rng.normal(scale=0.002, size=3),
                            al + rng.normal(scale=0.5, size=3))
            if prefilter:
                zf, out = filt.step(zf, np.concatenate([y, V.ravel(), Z.ravel()]))
                y, V, Z = out[:6], out[6:66].reshape(6, 10), out[66:].reshape(6, 10)
        st = update(st, V, Z if method == EstimatorMethod.RIV else None, y, SIGMA * scale)
    return st


@pytest.mark.parametrize("method", list(EstimatorMethod))
def test_noise_free_data_converges_to_true_phi(method):
    rng = np.random.default_rng(10)
    phi = random_phi(rng)
    st = _run(method, phi, 300, rng, noisy=False)
    np.testing.assert_allclose(st.phi, phi, rtol=1e-4, atol=1e-7)


@pytest.mark.parametrize("method", list(EstimatorMethod))
def test_errors_shrink_with_excitation_time(method):
    rng = np.random.default_rng(11)
    phi = random_phi(rng, mass_range=(0.3, 0.6), com_scale=0.05)
    errs = []
    for n in (100, 1500):
        st = _run(method, phi, n, np.random.default_rng(12), noisy=True)
        errs.append(np.linalg.norm((st.phi - phi)[4:]) / np.linalg.norm(phi[4:]))
    assert errs[1] < 0.5 * errs[0]
    assert errs[1] < 0.05


def test_riv_is_less_biased_than_rls_by_regressor_noise():
    """Without the prefilter the differenced-gyro noise biases RLS; RIV stays consistent."""
    rng = np.random.default_rng(13)
    phi = random_phi(rng, mass_range=(0.3, 0.6), com_scale=0.05)
    e = {}
    for m in (EstimatorMethod.RIV, EstimatorMethod.RLS):
        st = _run(m, phi, 2500, np.random.default_rng(14), noisy=True, prefilter=False)
        e[m] = np.linalg.norm((st.phi - phi)[4:])
    assert e[EstimatorMethod.RIV] < e[EstimatorMethod.RLS]


def test_covariance_reflects_the_error():
    rng = np.random.default_rng(15)
    phi = random_phi(rng, mass_range=(0.3, 0.6), com_scale=0.05)
    st = _run(EstimatorMethod.RIV, phi, 1000, np.random.default_rng(16), noisy=True)
    std = np.sqrt(np.diag(covariance(st)) * KF)
    z = (st.phi - phi) / std
    assert np.all(np.abs(z) < 6.0)


def test_no_excitation_is_reported_unobservable():
    rng = np.random.default_rng(17)
    phi = random_phi(rng)
    st = _run(EstimatorMethod.RIV, phi, 500, rng, noisy=True, static=True)
    assert classify(st.phi, covariance(st), st.n, ObservabilityBounds()) == \
        EstimateStatus.UNOBSERVABLE
    assert classify(st.phi, covariance(st), 0, ObservabilityBounds()) == \
        EstimateStatus.NOT_STARTED


def test_excited_estimate_is_consistent_and_nonphysical_ones_are_flagged():
    X_SO = RigidTransform(RollPitchYaw(0.0, 0.0, 0.7), [0.0, 0.004, 0.15])
    phi = rod_phi_S(X_SO)
    st = _run(EstimatorMethod.RIV, phi, 1000, np.random.default_rng(19), noisy=True)
    assert classify(st.phi, covariance(st), st.n, ObservabilityBounds()) == \
        EstimateStatus.CONSISTENT
    tiny = np.diag(np.full(10, 1e-12))
    neg_mass = phi.copy()
    neg_mass[0] = -0.1
    assert classify(neg_mass, tiny, 10, ObservabilityBounds()) == EstimateStatus.INCONSISTENT
    # a "rod" with one principal moment larger than the sum of the other two
    bad = np.array([1.0, 0, 0, 0, 0.01, 0, 0, 0.01, 0, 0.05])
    assert not is_physical(bad)
    assert is_physical(np.array([1.0, 0, 0, 0, 0.01, 0, 0, 0.01, 0, 0.02]))


def test_typed_errors():
    with pytest.raises(EstimatorArgumentError, match="P0_diag"):
        init_state(EstimatorMethod.RLS, np.zeros(10), -np.ones(10))
    st = init_state(EstimatorMethod.RLS, np.zeros(10), P0)
    with pytest.raises(EstimatorArgumentError, match="6x10"):
        update(st, np.zeros((6, 9)), None, np.zeros(6), SIGMA)
    with pytest.raises(EstimatorArgumentError, match="sigma"):
        update(st, np.zeros((6, 10)), None, np.zeros(6), np.zeros(6))
    with pytest.raises(ConsistencyConfigError, match="max_std_mass"):
        ObservabilityBounds(max_std_mass=0.0)
