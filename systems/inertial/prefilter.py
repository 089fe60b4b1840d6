"""Identical low-pass filtering of both sides of ``y = V phi`` (and of the instruments).

For any linear filter h, ``h * y = (h * V) phi`` holds exactly, whatever the non-linearity of
V in omega, because the model is linear in phi.  Filtering y, every entry of V and every
entry of Z with the same Butterworth low-pass removes most of the F/T noise and nearly
all of the noise of the differenced gyroscope (its spectrum rises with frequency) without
biasing the estimate.  The filtered residuals are correlated over about
``rate / (2 cutoff)`` samples: :func:`correlation_factor` inflates Sigma-phi accordingly.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import butter


class PrefilterConfigError(ValueError):
    """Cutoff not in (0, Nyquist) or a bad order."""


@dataclass(frozen=True)
class Prefilter:
    b: np.ndarray  # numerator (order + 1)
    a: np.ndarray  # denominator (order + 1), a[0] = 1

    @staticmethod
    def butterworth(cutoff_hz: float, rate_hz: float, order: int = 2) -> Prefilter:
        if not 0.0 < cutoff_hz < 0.5 * rate_hz:
            raise PrefilterConfigError(
                f"cutoff_hz must lie in (0, {0.5 * rate_hz}) Hz, got {cutoff_hz!r}"
            )
        if order not in (1, 2, 3, 4):
            raise PrefilterConfigError(f"order must be 1..4, got {order!r}")
        b, a = butter(order, cutoff_hz / (0.5 * rate_hz))
        return Prefilter(np.asarray(b), np.asarray(a))

    @property
    def order(self) -> int:
        return len(self.a) - 1

    def initial_state(self, n_channels: int) -> np.ndarray:
        return np.zeros((self.order, n_channels))

    def initial_state_steady(self, x: np.ndarray) -> np.ndarray:
        """State for which a constant input x is already in steady state."""
        x = np.asarray(x, dtype=float)
        z = np.zeros((self.order, x.size))
        # DF2T steady state for constant input x (output y = x, unit DC gain)
        for i in range(self.order - 1, -1, -1):
            z[i] = (self.b[i + 1] - self.a[i + 1]) * x + (z[i + 1] if i + 1 < self.order else 0)
        return z

    def step(self, z: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """One sample of the transposed direct form II: (new state, filtered output)."""
        y = self.b[0] * x + z[0]
        z_new = np.empty_like(z)
        for i in range(self.order):
            nxt = z[i + 1] if i + 1 < self.order else 0.0
            z_new[i] = self.b[i + 1] * x - self.a[i + 1] * y + nxt
        return z_new, y


def correlation_factor(cutoff_hz: float, rate_hz: float) -> float:
    """Number of correlated filtered samples (>= 1) for the covariance inflation."""
    return max(1.0, rate_hz / (2.0 * cutoff_hz))
