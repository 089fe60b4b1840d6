"""Recursive estimators of phi from [f; tau] = V phi: weighted RIV, RLS and RTLS.

All three share one interface, :func:`update` on an :class:`EstimatorState`:

    state = init_state(method, phi0, P0_diag);  state = update(state, V, Z, y, sigma)

with ``V`` the 6 x 10 *regressor* (built from the measured IMU signals: proper
acceleration from the accelerometer, omega from the gyroscope, alpha from differencing the
gyroscope), ``Z`` the 6 x 10 *instrument* (V built from the independently measured,
Kalman-filtered encoder signals through the robot kinematics), ``y`` the measured wrench
(offset- and gripper-compensated) and ``sigma`` the six F/T noise sigmas (weighting
``W = diag(sigma)^-2``).

Weighted recursive instrumental variables (Ljung 1999, Sec. 11.2; Kubus et al. 2007):

    L_k   = P_{k-1} Z^T (Lambda + V P_{k-1} Z^T)^-1,      Lambda = diag(sigma^2)
    phi_k = phi_{k-1} + L_k (y - V phi_{k-1})
    P_k   = P_{k-1} - L_k V P_{k-1}

i.e. ``phi_k`` solves ``(P0^-1 + sum Z^T W V) phi = P0^-1 phi0 + sum Z^T W y``.  Because the
instruments' errors (encoder quantisation, filter lag) are independent of the regressor's
(IMU noise) and of the F/T noise, the estimate is consistent although V is noisy; plain
least squares is biased by the noise in V (errors in variables).  The covariance is the
IV sandwich ``Sigma = s2 * P (P0^-1 + sum Z^T W Z) P^T`` with ``s2`` the running mean of the
whitened squared residual per row (so regressor noise inflates it honestly).

RLS: the same recursion with ``Z = V`` (then ``Sigma = s2 * P``).
RTLS (Kubus et al. 2008): total least squares on the whitened augmented data ``[V, y]``;
the information matrix ``A = sum [V y]^T W [V y]`` (11 x 11) is updated recursively and the
estimate is its smallest eigenvector ``v``, ``phi = -v[:10] / v[10]`` (exact TLS of all data
so far at every step); columns are scaled by ``column_scale`` so that the regressor noise
per column is comparable.  Its covariance uses the LS formula.

Every state also accumulates ``info = sum V^T W V`` for the observability check.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, replace

import numpy as np

RESIDUAL_WINDOW = 250  # samples of the running mean of the residual level


def _resid_mean(state: EstimatorState, e2: float) -> float:
    k = min(state.n + 1, RESIDUAL_WINDOW)
    return state.resid_sum + (e2 / 6.0 - state.resid_sum) / k


class EstimatorMethod(enum.IntEnum):
    RIV = 0
    RLS = 1
    RTLS = 2


class EstimatorArgumentError(ValueError):
    """An estimator input of the wrong shape or a non-positive sigma / prior."""


@dataclass(frozen=True)
class EstimatorState:
    method: EstimatorMethod
    phi: np.ndarray  # (10,)
    P: np.ndarray  # (10, 10) gain matrix (the LS covariance for RLS)
    P0_inv: np.ndarray  # (10, 10) prior information
    S_zz: np.ndarray  # (10, 10) sum Z^T W Z (IV sandwich)
    info: np.ndarray  # (10, 10) sum V^T W V
    A: np.ndarray  # (11, 11) RTLS augmented information
    resid_sum: float  # running mean (window RESIDUAL_WINDOW) of whitened squared residuals
    n: int  # number of samples
    col_scale: np.ndarray  # (10,) RTLS column scaling (1 / column noise)
    # sufficient statistics of the residual of *all* data at the current estimate:
    # sum e^T W e = c_yy - 2 phi^T b_vy + phi^T info phi
    b_vy: np.ndarray = None  # (10,) sum V^T W y
    c_yy: float = 0.0  # sum y^T W y


def init_state(method: EstimatorMethod, phi0, P0_diag, column_noise=None) -> EstimatorState:
    """Prior phi0 with variances P0_diag; ``column_noise`` (10,) scales RTLS columns."""
    phi0 = np.asarray(phi0, dtype=float)
    col = np.ones(10) if column_noise is None else np.asarray(column_noise, dtype=float)
    if col.shape != (10,) or np.any(col <= 0.0):
        raise EstimatorArgumentError("column_noise must be ten positive column noise levels")
    P0_diag = np.asarray(P0_diag, dtype=float)
    if phi0.shape != (10,) or P0_diag.shape != (10,) or np.any(P0_diag <= 0.0):
        raise EstimatorArgumentError(
            "phi0 must be a 10-vector and P0_diag ten positive prior variances"
        )
    P0_inv = np.diag(1.0 / P0_diag)
    return EstimatorState(
        EstimatorMethod(method), phi0.copy(), np.diag(P0_diag), P0_inv, P0_inv.copy(),
        np.zeros((10, 10)), np.zeros((11, 11)), 0.0, 0, 1.0 / col, np.zeros(10), 0.0,
    )


def _check(V, Z, y, sigma):
    V = np.asarray(V, dtype=float)
    Z = V if Z is None else np.asarray(Z, dtype=float)
    y = np.asarray(y, dtype=float)
    sigma = np.asarray(sigma, dtype=float)
    if V.shape != (6, 10) or Z.shape != (6, 10) or y.shape != (6,) or sigma.shape != (6,):
        raise EstimatorArgumentError("V and Z must be 6x10, y and sigma 6-vectors")
    if np.any(sigma <= 0.0):
        raise EstimatorArgumentError(f"sigma must be positive F/T noise sigmas, got {sigma}")
    return V, Z, y, sigma


def _rtls_scale(state: EstimatorState) -> np.ndarray:
    return state.col_scale


def regressor_column_noise(sigma_ft, sigma_accel: float, sigma_omega: float,
                           sigma_alpha: float, omega_typ: float = 3.0) -> np.ndarray:
    """Whitened noise level of each V column (for RTLS column scaling), 10-vector.

    From the F/T sigmas (rows), the accelerometer / gyro / differenced-gyro sigmas and a
    typical angular rate ``omega_typ`` [rad/s] (the omega x omega terms).
    """
    sf = float(np.min(np.asarray(sigma_ft)[:3]))
    st = float(np.min(np.asarray(sigma_ft)[3:]))
    rot = sigma_alpha + 2.0 * omega_typ * sigma_omega
    return np.array([sigma_accel / sf] + [max(rot / sf, sigma_accel / st)] * 3 + [rot / st] * 6)


def update(state: EstimatorState, V, Z, y, sigma) -> EstimatorState:
    """One recursive step; ``Z`` is used by RIV only (pass None for RLS / RTLS)."""
    V, Z, y, sigma = _check(V, Z, y, sigma)
    w = 1.0 / sigma**2
    Lam = np.diag(sigma**2)
    info = state.info + V.T @ (w[:, None] * V)
    state = replace(state, b_vy=state.b_vy + V.T @ (w * y), c_yy=state.c_yy + float(y @ (w * y)))
    method = state.method
    if method == EstimatorMethod.RTLS:
        s = _rtls_scale(state)
        D = np.concatenate([V * s, y[:, None]], axis=1)
        A = state.A + D.T @ (w[:, None] * D)
        v = np.linalg.eigh(A)[1][:, 0]
        if abs(v[10]) > 1e-12:
            phi = -v[:10] / v[10] * s
        else:
            phi = state.phi
        P = np.linalg.inv(state.P0_inv + info)
        e = y - V @ phi
        return replace(state, phi=phi, P=P, info=info, A=A, n=state.n + 1,
                       resid_sum=_resid_mean(state, float(e @ (w * e))))
    if method == EstimatorMethod.RLS:
        Z = V
    P = state.P
    L = P @ Z.T @ np.linalg.inv(Lam + V @ P @ Z.T)
    phi = state.phi + L @ (y - V @ state.phi)
    P = P - L @ V @ P
    S_zz = state.S_zz + Z.T @ (w[:, None] * Z)
    e = y - V @ phi
    return replace(state, phi=phi, P=P, S_zz=S_zz, info=info, n=state.n + 1,
                   resid_sum=_resid_mean(state, float(e @ (w * e))))


def residual_level(state: EstimatorState) -> float:
    """Mean whitened squared residual per row of all data at the current estimate (>= 1).

    From the sufficient statistics, so it measures how well *this* phi explains the data,
    not the (large) a-posteriori residuals of the first samples; 1 when the data fit to
    the F/T noise, larger when the regressor noise or unmodelled forces do not."""
    if state.n == 0:
        return 1.0
    phi = state.phi
    e2 = state.c_yy - 2.0 * float(phi @ state.b_vy) + float(phi @ state.info @ phi)
    return max(1.0, e2 / (6.0 * state.n))


def covariance(state: EstimatorState) -> np.ndarray:
    """Sigma_phi (10 x 10), scaled by the residual level of the data (>= 1)."""
    s2 = residual_level(state)
    if state.method == EstimatorMethod.RIV:
        C = state.P @ state.S_zz @ state.P.T
    else:
        C = np.linalg.inv(state.P0_inv + state.info)
    C = 0.5 * (C + C.T)
    return s2 * C
