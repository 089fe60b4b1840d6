"""Physical consistency and observability of an estimate phi-hat (with Sigma-phi).

An estimate is passed on only if it is observable (the data reduced every parameter's
standard deviation below an absolute bound: no excitation leaves the inertia at its prior)
and physical: m > 0, the inertia about the COM positive definite and its principal moments
satisfying the triangle inequality (I1 + I2 >= I3 for every ordering).  With a covariance
the inertia tests are statistical: a principal moment (or the triangle slack) counts as
violated only if it is below zero by more than ``k_sigma`` of its standard deviation
(bounded above by twice the largest std of the inertia entries about S, a conservative
first-order bound): a long part's smallest moment (the piston rod's 8e-5 kg m^2) is
within the noise of a short estimation and must not make a good estimate "inconsistent",
while a negative mass or a clearly violated triangle inequality still does.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np

from systems.inertial.data_matrix import inertia_matrix


class EstimateStatus(enum.IntEnum):
    NOT_STARTED = 0  # no data yet
    UNOBSERVABLE = 1  # excitation insufficient: some parameter still near its prior
    INCONSISTENT = 2  # observable but not a physical body
    CONSISTENT = 3


class ConsistencyConfigError(ValueError):
    """A non-positive observability bound."""


@dataclass(frozen=True)
class ObservabilityBounds:
    max_std_mass: float = 0.05  # [kg]
    max_std_first_moment: float = 5e-3  # std of m c [kg m]
    max_std_inertia: float = 5e-4  # std of the inertia entries about S [kg m^2]
    # relative slack of I1 + I2 >= I3 [-]; flat parts are near the bound (the piston rod's
    # margin is 2.4 %), so the slack must exceed the estimate's relative error of I3
    triangle_tolerance: float = 0.05
    k_sigma: float = 3.0  # statistical slack of the inertia tests [-]

    def __post_init__(self):
        for k, v in self.__dict__.items():
            if not v > 0.0:
                raise ConsistencyConfigError(f"{k} must be positive, got {v!r}")


def com_and_central_inertia(phi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """COM p_SC [m] and the inertia about the COM in S (parallel-axis theorem)."""
    m = float(phi[0])
    c = np.asarray(phi[1:4]) / m
    I_C = inertia_matrix(phi) - m * (c @ c * np.eye(3) - np.outer(c, c))
    return c, 0.5 * (I_C + I_C.T)


def is_observable(Sigma_phi: np.ndarray, bounds: ObservabilityBounds) -> bool:
    std = np.sqrt(np.clip(np.diag(Sigma_phi), 0.0, None))
    return bool(
        std[0] <= bounds.max_std_mass
        and np.all(std[1:4] <= bounds.max_std_first_moment)
        and np.all(std[4:10] <= bounds.max_std_inertia)
    )


def is_physical(phi: np.ndarray, triangle_tolerance: float = 0.05,
                sigma_moment: float = 0.0) -> bool:
    """m > 0, I_C positive definite and the triangle inequality, each with a slack of
    ``sigma_moment`` [kg m^2] (0: the strict test)."""
    if not np.all(np.isfinite(phi)) or phi[0] <= 0.0:
        return False
    _, I_C = com_and_central_inertia(phi)
    ev = np.linalg.eigvalsh(I_C)
    if ev[0] <= -sigma_moment or (sigma_moment == 0.0 and ev[0] <= 0.0):
        return False
    return bool(ev[0] + ev[1] >= ev[2] * (1.0 - triangle_tolerance) - sigma_moment)


def classify(phi: np.ndarray, Sigma_phi: np.ndarray, n_samples: int,
             bounds: ObservabilityBounds) -> EstimateStatus:
    if n_samples == 0:
        return EstimateStatus.NOT_STARTED
    if not is_observable(Sigma_phi, bounds):
        return EstimateStatus.UNOBSERVABLE
    std_I = float(np.sqrt(np.max(np.clip(np.diag(Sigma_phi)[4:10], 0.0, None))))
    if not is_physical(phi, bounds.triangle_tolerance, bounds.k_sigma * 2.0 * std_I):
        return EstimateStatus.INCONSISTENT
    return EstimateStatus.CONSISTENT
