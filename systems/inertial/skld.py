"""Invariant features f = [m, I1, I2, I3], the scaled unscented transform (Julier 2002)
and the symmetric Kullback-Leibler divergence J_KL of Eq. 7.

``Sigma_fQ`` of the reference: ``sigma_m = rel_sigma_mass * m`` and ``sigma_Ii =
max(rel_sigma_inertia * Ii, abs_sigma_inertia)``, independent.  The SkldConfig defaults
are the widths the estimate has when its angle error has come down to 1 deg, measured on
tuning trials (``benchmarks.inertial_tuning``; see SkldConfig): a manufacturing
tolerance (a few per cent) is far wider than any estimate good enough to act on, and an
estimate narrower than the reference is penalised as much as a wider one.
Because Eq. 7 contains ``tr(Sigma_fo^-1 Sigma_fQ)``, J_KL is small only when the estimate's
spread is comparable to the reference's: the switch latches the first time it falls below
the threshold.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from systems.inertial.consistency import com_and_central_inertia


class UnscentedArgumentError(ValueError):
    """Bad unscented-transform parameters or a non-square / non-PSD covariance."""


@dataclass(frozen=True)
class UnscentedParams:
    alpha: float = 0.5  # spread of the sigma points (0, 1] [-]
    beta: float = 2.0  # prior-knowledge parameter, 2 is optimal for Gaussians [-]
    kappa: float = 0.0  # secondary scaling [-]

    def __post_init__(self):
        if not 0.0 < self.alpha <= 1.0:
            raise UnscentedArgumentError(f"alpha must lie in (0, 1], got {self.alpha!r}")


def inertial_features(phi: np.ndarray) -> np.ndarray:
    """f = [m, I1, I2, I3] with the principal moments about the COM sorted ascending."""
    _, I_C = com_and_central_inertia(phi)
    return np.concatenate([[phi[0]], np.linalg.eigvalsh(I_C)])


_UPPER = (4, 5, 6, 5, 7, 8, 6, 8, 9)  # phi indices of the inertia matrix's rows [xx..zz]


def inertial_features_batch(phis: np.ndarray) -> np.ndarray:
    """``inertial_features`` of each row of ``phis`` (k, 10) at once -> (k, 4): the same
    parallel-axis theorem and one stacked ``eigvalsh`` (the 500 Hz SKLD's 21 sigma
    points in one call instead of 21)."""
    phis = np.asarray(phis, dtype=float)
    m = phis[:, 0]
    c = phis[:, 1:4] / m[:, None]
    I_S = phis[:, _UPPER].reshape(-1, 3, 3)
    cc = np.einsum("ki,ki->k", c, c)
    shift = cc[:, None, None] * np.eye(3) - c[:, :, None] * c[:, None, :]
    I_C = I_S - m[:, None, None] * shift
    I_C = 0.5 * (I_C + np.swapaxes(I_C, 1, 2))
    return np.concatenate([m[:, None], np.linalg.eigvalsh(I_C)], axis=1)


def _sqrt_psd(S: np.ndarray) -> np.ndarray:
    w, U = np.linalg.eigh(0.5 * (S + S.T))
    if w[0] < -1e-9 * max(1.0, abs(w[-1])):
        raise UnscentedArgumentError("covariance must be positive semi-definite")
    return U * np.sqrt(np.clip(w, 0.0, None))


def scaled_unscented_transform(fn, mean, cov, params: UnscentedParams = UnscentedParams(),
                               batched: bool = False):
    """Mean and covariance of fn(x) for x ~ N(mean, cov) by the scaled UT (2n+1 points).

    ``batched``: ``fn`` maps all sigma points at once, (2n+1, n) -> (2n+1, m), instead of
    one point (n,) -> (m,)."""
    mean = np.asarray(mean, dtype=float)
    cov = np.asarray(cov, dtype=float)
    n = mean.size
    if cov.shape != (n, n):
        raise UnscentedArgumentError(f"cov must be {n}x{n}, got {cov.shape}")
    lam = params.alpha**2 * (n + params.kappa) - n
    L = _sqrt_psd((n + lam) * cov)
    pts = np.vstack([mean, mean + L.T, mean - L.T])
    wm = np.full(2 * n + 1, 0.5 / (n + lam))
    wc = wm.copy()
    wm[0] = lam / (n + lam)
    wc[0] = wm[0] + 1.0 - params.alpha**2 + params.beta
    Y = np.asarray(fn(pts), dtype=float) if batched else np.array([fn(p) for p in pts])
    mu = wm @ Y
    d = Y - mu
    return mu, (wc[:, None] * d).T @ d


def feature_distribution(phi, Sigma_phi, params: UnscentedParams = UnscentedParams()):
    """(f_o, Sigma_fo) of the estimate by the scaled unscented transform."""
    return scaled_unscented_transform(inertial_features_batch, phi, Sigma_phi, params,
                                      batched=True)


def reference_covariance(f_Q, rel_sigma_mass: float = 0.01, rel_sigma_inertia: float = 0.02,
                         abs_sigma_inertia=0.0) -> np.ndarray:
    """diag(sigma^2): relative tolerances, the moments' sigmas at least ``abs_sigma_inertia``
    [kg m^2] (a long part's smallest moment is tiny; its absolute error is what matters):
    one floor for all moments, or one per moment (I1, I2, I3 ascending)."""
    f_Q = np.asarray(f_Q, dtype=float)
    rel = np.array([rel_sigma_mass] + [rel_sigma_inertia] * (f_Q.size - 1))
    sig = rel * f_Q
    floor = np.asarray(abs_sigma_inertia, dtype=float)
    if floor.ndim > 1 or (floor.ndim == 1 and floor.size != f_Q.size - 1) or np.any(floor < 0):
        raise ValueError(f"abs_sigma_inertia must be a sigma >= 0 [kg m^2] or one per moment "
                         f"({f_Q.size - 1}), got {abs_sigma_inertia!r}")
    sig[1:] = np.maximum(sig[1:], floor)
    return np.diag(sig**2)


def floor_at_reference(Sigma_fo, Sigma_fQ) -> np.ndarray:
    """Sigma_fo with each feature's variance raised to at least the reference's (the
    missing variance added on the diagonal: stays PSD, keeps the wider features and their
    correlations).  The reference widths are the precision an estimate needs (the widths
    at which its angle error is 1 deg on the tuning trials); an estimate more precise in
    one feature (in some grasps one principal moment is excited far better, 7-8x narrower
    than the reference on the tuning seed 0) is as good as one with the reference's
    width, but Eq. 7's ``tr(Sigma_fo^-1 Sigma_fQ)`` would penalise it."""
    So = np.asarray(Sigma_fo, dtype=float)
    gap = np.clip(np.diag(np.asarray(Sigma_fQ, dtype=float)) - np.diag(So), 0.0, None)
    return So + np.diag(gap)


def symmetric_kl(f_o, Sigma_fo, f_Q, Sigma_fQ) -> float:
    """J_KL of Eq. 7 for two Gaussians N(f_o, Sigma_fo) and N(f_Q, Sigma_fQ)."""
    df = np.asarray(f_o, dtype=float) - np.asarray(f_Q, dtype=float)
    Io = np.linalg.inv(Sigma_fo)
    IQ = np.linalg.inv(Sigma_fQ)
    n = df.size
    return 0.5 * float(
        df @ (IQ + Io) @ df + np.trace(IQ @ Sigma_fo + Io @ Sigma_fQ - 2.0 * np.eye(n))
    )
