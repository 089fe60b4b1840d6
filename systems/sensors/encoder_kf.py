"""Encoders: quantisation, then a per-joint Kalman filter giving q, v and a.

Model per joint (constant jerk, white snap of spectral density ``snap_psd``), state
``x = [q, v, a, j]``, measurement the quantised angle with variance ``resolution^2 / 12``.
The filter runs at its steady-state gain (computed once by iterating the Riccati
recursion on the time-scaled system, which is well conditioned), so a step costs a few
multiply-adds per joint.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import factorial

import numpy as np
from pydrake.systems.framework import LeafSystem

from models.specs import ENCODER, EncoderSpec


class EncoderConfigError(ValueError):
    """Non-positive resolution, rate, spectral density or joint count."""


@dataclass(frozen=True)
class EncoderKfParams:
    rate_hz: float = 500.0  # [Hz]
    snap_psd: float = 1.0e6  # white snap spectral density [(rad/s^4)^2 / Hz]

    def __post_init__(self):
        if not (self.rate_hz > 0 and self.snap_psd > 0):
            raise EncoderConfigError("rate_hz and snap_psd must be positive")


def quantize(q: np.ndarray, resolution: float) -> np.ndarray:
    return resolution * np.round(np.asarray(q) / resolution)


def _model(dt: float, snap_psd: float):
    F = np.array([[dt**(j - i) / factorial(j - i) if j >= i else 0.0 for j in range(4)]
                  for i in range(4)])
    # exact discretisation of white snap on a 4th-order integrator
    Q = np.array([[snap_psd * dt**(7 - i - j) / ((7 - i - j) * factorial(3 - i)
                                                 * factorial(3 - j)) for j in range(4)]
                  for i in range(4)])
    return F, Q


def steady_state_gain(dt: float, resolution: float, snap_psd: float) -> np.ndarray:
    """Steady-state Kalman gain K (4,) of the constant-jerk model."""
    if not (dt > 0 and resolution > 0 and snap_psd > 0):
        raise EncoderConfigError("dt, resolution and snap_psd must be positive")
    F, Q = _model(dt, snap_psd)
    T = np.diag([1.0, dt, dt**2, dt**3])  # x = T x_s
    Ti = np.linalg.inv(T)
    Fs, Qs = Ti @ F @ T, Ti @ Q @ Ti.T
    H = np.array([1.0, 0.0, 0.0, 0.0])
    R = resolution**2 / 12.0
    P = np.eye(4) * R
    for _ in range(20000):
        Pp = Fs @ P @ Fs.T + Qs
        K = Pp @ H / (H @ Pp @ H + R)
        P_new = Pp - np.outer(K, H @ Pp)
        if np.max(np.abs(P_new - P)) < 1e-12 * np.max(np.abs(P)):
            P = P_new
            break
        P = P_new
    return T @ K


@dataclass(frozen=True)
class EncoderKalman:
    F: np.ndarray
    K: np.ndarray

    @staticmethod
    def make(params: EncoderKfParams, resolution: float) -> EncoderKalman:
        dt = 1.0 / params.rate_hz
        return EncoderKalman(_model(dt, params.snap_psd)[0],
                             steady_state_gain(dt, resolution, params.snap_psd))

    def step(self, x: np.ndarray, z: np.ndarray) -> np.ndarray:
        """x (4, n) [q, v, a, j] per joint, z (n,) quantised angles -> new x."""
        xp = self.F @ x
        return xp + np.outer(self.K, z - xp[0])


class EncoderKalmanFilter(LeafSystem):
    """
    .. pydrake_system::

        name: EncoderKalmanFilter
        input_ports:
        - q_true
        output_ports:
        - q_v_a

    Args:
        n_joints: number of joints.
        spec: encoder resolution [rad].
        params: rate [Hz] and the model's snap spectral density.

    ``q_true`` are the joint angles [rad] (the plant's positions); the filter quantises
    them and outputs ``q_v_a`` = [q (n), v (n), a (n)] estimates.  The filter is
    initialised on its first sample (zero velocity).
    """

    def __init__(self, n_joints: int, spec: EncoderSpec = ENCODER,
                 params: EncoderKfParams = EncoderKfParams()):
        super().__init__()
        if int(n_joints) < 1:
            raise EncoderConfigError(f"n_joints must be >= 1, got {n_joints}")
        self._n = n = int(n_joints)
        self._res = spec.resolution
        self._kf = EncoderKalman.make(params, spec.resolution)
        self.q_true_input = self.DeclareVectorInputPort("q_true", n)
        self._state = self.DeclareDiscreteState(4 * n + 1)  # x (4 x n), initialised flag
        self.DeclarePeriodicDiscreteUpdateEvent(1.0 / params.rate_hz, 0.0, self._update)
        self.q_v_a_output = self.DeclareVectorOutputPort(
            "q_v_a", 3 * n, lambda c, o: o.SetFromVector(
                c.get_discrete_state(self._state).value()[:3 * n]))

    def _update(self, context, discrete_state):
        s = context.get_discrete_state(self._state).value()
        n = self._n
        z = quantize(self.q_true_input.Eval(context), self._res)
        if s[-1] == 0.0:
            x = np.zeros((4, n))
            x[0] = z
        else:
            x = self._kf.step(s[:4 * n].reshape(4, n), z)
        discrete_state.get_mutable_vector(self._state).SetFromVector(
            np.concatenate([x.ravel(), [1.0]]))
