"""Excitation for inertial estimation: sinusoids superposed in the hand joints J4..J6.

The estimation trajectory is the OTG transfer (planned with the hand joints' limits reduced
by the excitation's share, and stretched to at least ``lengthen`` times the time-optimal
transfer and ``min_duration``) plus s_i(t) = e(t) A_i sin(2 pi f_i t + phi_i), i = J4..J6,
where the envelope e(t) is a quintic smoothstep ramp-in over ``ramp_time``, 1, and a
ramp-out ending with the stretched transfer at T_end.  e and its first two derivatives
vanish at both ends, so position, velocity and acceleration stay continuous when the
excitation starts, ends, or is cut off by a switch (the OTG then replans from the total
p, v, a).  ``excitation_bounds`` gives conservative bounds of |s|, |s'|, |s''|, |s'''| that
the OTG subtracts from the hand joints' limits, so the sum always respects them.
"""

from dataclasses import dataclass, field, replace

import numpy as np

HAND_JOINTS = (3, 4, 5)  # J4, J5, J6 (0-based)

# Peak magnitudes of the derivatives of S(x) = 10x^3 - 15x^4 + 6x^5 on [0, 1].
_S1_MAX = 15.0 / 8.0
_S2_MAX = 10.0 / np.sqrt(3.0)
_S3_MAX = 60.0


class ExcitationParamError(ValueError):
    """An excitation parameter has the wrong shape, sign or magnitude."""


@dataclass
class ExcitationParams:
    """Sinusoids in J4..J6 (one entry per hand joint); YAML-loadable (``yaml_load_typed``).

    Args:
        amplitude: A_i [rad], >= 0.
        frequency: f_i [Hz], > 0.
        phase: phi_i [rad].
        ramp_time: envelope ramp-in/ramp-out duration [s], > 0.
        min_duration: the excited transfer lasts at least this long [s], >= 2 ramp_time.
        lengthen: ... and at least this factor times the time-optimal transfer [-], >= 1
            (the paper reports about +20 %).
    """

    amplitude: list[float] = field(default_factory=lambda: [0.5, 0.5, 0.5])  # [rad]
    frequency: list[float] = field(default_factory=lambda: [0.7, 0.9, 1.15])  # [Hz]
    phase: list[float] = field(default_factory=lambda: [0.0, 2.1, 4.2])  # [rad]
    ramp_time: float = 0.4
    min_duration: float = 0.8
    lengthen: float = 1.2

    def __post_init__(self):
        self.validate()

    def validate(self) -> None:
        for name in ("amplitude", "frequency", "phase"):
            arr = np.asarray(getattr(self, name), dtype=float)
            if arr.shape != (3,) or not np.all(np.isfinite(arr)):
                raise ExcitationParamError(f"excitation {name} must be 3 finite floats (J4..J6)")
        if np.any(np.asarray(self.amplitude) < 0):
            raise ExcitationParamError("excitation amplitude [rad] must be >= 0")
        if np.any(np.asarray(self.frequency) <= 0):
            raise ExcitationParamError("excitation frequency [Hz] must be > 0")
        if not self.ramp_time > 0:
            raise ExcitationParamError("excitation ramp_time [s] must be > 0")
        if not self.min_duration >= 2 * self.ramp_time:
            raise ExcitationParamError("excitation min_duration [s] must be >= 2 ramp_time")
        if not self.lengthen >= 1.0:
            raise ExcitationParamError("excitation lengthen factor must be >= 1")


def _smoothstep(x: float) -> tuple[float, float, float, float]:
    """S and its derivatives w.r.t. x, clamped outside [0, 1]."""
    if x <= 0.0:
        return 0.0, 0.0, 0.0, 0.0
    if x >= 1.0:
        return 1.0, 0.0, 0.0, 0.0
    x2 = x * x
    return (
        x2 * x * (10.0 - 15.0 * x + 6.0 * x2),
        30.0 * x2 * (1.0 - x) ** 2,
        60.0 * x * (1.0 - x) * (1.0 - 2.0 * x),
        60.0 - 360.0 * x + 360.0 * x2,
    )


def _product(g, h):
    """Derivatives (0..3) of g*h from those of g and h (Leibniz)."""
    return (
        g[0] * h[0],
        g[1] * h[0] + g[0] * h[1],
        g[2] * h[0] + 2 * g[1] * h[1] + g[0] * h[2],
        g[3] * h[0] + 3 * g[2] * h[1] + 3 * g[1] * h[2] + g[0] * h[3],
    )


def envelope(t: float, T_end: float, ramp_time: float) -> tuple[float, float, float, float]:
    """e(t) and its time derivatives 1..3: ramp in on [0, T_r], out on [T_end - T_r, T_end]."""
    Tr = ramp_time
    a = _smoothstep(t / Tr)
    a = (a[0], a[1] / Tr, a[2] / Tr**2, a[3] / Tr**3)
    b = _smoothstep((T_end - t) / Tr)
    b = (b[0], -b[1] / Tr, b[2] / Tr**2, -b[3] / Tr**3)
    return _product(a, b)


def excitation_offset(params: ExcitationParams, t: float, T_end: float) -> np.ndarray:
    """(4, 3) array: s, s', s'', s''' of J4..J6 at time t since the excitation started."""
    out = np.zeros((4, 3))
    if t <= 0.0 or t >= T_end:
        return out
    e = envelope(t, T_end, params.ramp_time)
    for i in range(3):
        w = 2.0 * np.pi * params.frequency[i]
        A = params.amplitude[i]
        arg = w * t + params.phase[i]
        s, c = np.sin(arg), np.cos(arg)
        u = (A * s, A * w * c, -A * w * w * s, -A * w**3 * c)
        out[:, i] = _product(e, u)
    return out


def excitation_bounds(params: ExcitationParams) -> np.ndarray:
    """(4, 3): conservative bounds of |s|, |s'|, |s''|, |s'''| per hand joint."""
    Tr = params.ramp_time
    e1, e2, e3 = _S1_MAX / Tr, _S2_MAX / Tr**2, _S3_MAX / Tr**3
    A = np.asarray(params.amplitude, dtype=float)
    w = 2.0 * np.pi * np.asarray(params.frequency, dtype=float)
    return np.vstack([
        A,
        A * (e1 + w),
        A * (e2 + 2 * e1 * w + w**2),
        A * (e3 + 3 * e2 * w + 3 * e1 * w**2 + w**3),
    ])


def scale_to_limits(
    params: ExcitationParams, v_max, a_max, j_max, share: float = 0.6
) -> ExcitationParams:
    """Scale the amplitudes so that each bound is at most ``share`` of the hand limits."""
    if not 0.0 < share < 1.0:
        raise ExcitationParamError("excitation share of the limits must be in (0, 1)")
    b = excitation_bounds(params)
    lim = np.vstack([
        np.asarray(v_max, dtype=float)[list(HAND_JOINTS)],
        np.asarray(a_max, dtype=float)[list(HAND_JOINTS)],
        np.asarray(j_max, dtype=float)[list(HAND_JOINTS)],
    ])
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(b[1:] > 0, share * lim / b[1:], np.inf)
    k = np.minimum(1.0, ratio.min(axis=0))
    A = [float(x) for x in np.asarray(params.amplitude) * k]
    return replace(params, amplitude=A)


def default_excitation(v_max, a_max, j_max, share: float = 0.8) -> ExcitationParams:
    """The default sinusoids (0.7/0.9/1.15 Hz, spread phases, +20 % transfer time) scaled
    so that they take ``share`` of the hand joints' v/a/j limits.  Chosen by measuring the
    data-matrix condition number over bin-to-feeder transfers (share 0.5..0.9, several
    frequency sets): about 3-4x lower than the plain transfer's, see benchmarks.motion."""
    return scale_to_limits(ExcitationParams(), v_max, a_max, j_max, share)
