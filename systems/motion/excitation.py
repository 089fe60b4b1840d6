"""Excitation for inertial estimation: sinusoids superposed in the hand joints J4..J6.

The estimation trajectory is the OTG transfer plus s_i(t) = e(t) k_i A_i sin(2 pi f_i t +
phi_i), i = J4..J6, where the envelope e(t) is a quintic smoothstep ramp-in over
``ramp_time``, 1, and a ramp-out ending with the transfer at T_end.  e and its first two
derivatives vanish at both ends, so position, velocity and acceleration stay continuous
when the excitation starts, ends, or is cut off by a switch (the OTG then replans from the
total p, v, a).

Two ways to make room for it (``ExcitationParams.fit``):

* ``fit=True``: superpose on the plain time-optimal transfer.  ``fit_scale`` gives, per
  hand joint, the largest k_i <= 1 for which the sampled sum (the OTG's 2 ms samples)
  stays within the joint's position, velocity, acceleration and jerk limits.  Only if some
  k_i stays below ``fit_floor`` is the transfer stretched (in steps of ``stretch_step`` up
  to ``max_lengthen`` times the time-optimal one) until it fits: the lengthening comes
  from the excitation only where it does not fit into the plain transfer.
* ``fit=False`` (k_i = 1): the transfer is planned with the hand joints' limits reduced by
  the conservative ``excitation_bounds`` and stretched to at least ``lengthen`` times the
  time-optimal transfer and ``min_duration``.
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
        fit: superpose on the plain transfer, amplitudes scaled to the joints' headroom.
        fit_floor: with ``fit``, stretch the transfer until every k_i >= fit_floor [-],
            in [0, 1] (0: never stretch).
        max_lengthen: ... but at most to this factor times the time-optimal one [-],
            >= lengthen.
        stretch_step: relative step of that stretch [-], > 0.
    """

    amplitude: list[float] = field(default_factory=lambda: [0.5, 0.5, 0.5])  # [rad]
    frequency: list[float] = field(default_factory=lambda: [0.7, 0.9, 1.15])  # [Hz]
    phase: list[float] = field(default_factory=lambda: [0.0, 2.1, 4.2])  # [rad]
    ramp_time: float = 0.4
    min_duration: float = 0.8
    lengthen: float = 1.2
    fit: bool = False
    fit_floor: float = 0.5
    max_lengthen: float = 1.5
    stretch_step: float = 0.02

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
        if not 0.0 <= self.fit_floor <= 1.0:
            raise ExcitationParamError("excitation fit_floor must be in [0, 1]")
        if not self.max_lengthen >= self.lengthen:
            raise ExcitationParamError("excitation max_lengthen must be >= lengthen (>= 1)")
        if not self.stretch_step > 0:
            raise ExcitationParamError("excitation stretch_step [-] must be > 0")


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


def excitation_offsets(params: ExcitationParams, t, T_end: float) -> np.ndarray:
    """Vectorised ``excitation_offset``: (4, n, 3) for the n times ``t``."""
    t = np.asarray(t, dtype=float)
    Tr = params.ramp_time

    def smooth(x):
        inner = (x > 0.0) & (x < 1.0)
        x = np.clip(x, 0.0, 1.0)
        x2 = x * x
        return np.stack([x2 * x * (10.0 - 15.0 * x + 6.0 * x2), 30.0 * x2 * (1.0 - x) ** 2,
                         60.0 * x * (1.0 - x) * (1.0 - 2.0 * x),
                         np.where(inner, 60.0 - 360.0 * x + 360.0 * x2, 0.0)])

    a = smooth(t / Tr) * np.array([1.0, 1.0 / Tr, Tr**-2, Tr**-3])[:, None]
    b = smooth((T_end - t) / Tr) * np.array([1.0, -1.0 / Tr, Tr**-2, -(Tr**-3)])[:, None]
    e = [x[:, None] for x in _product(a, b)]
    w = 2.0 * np.pi * np.asarray(params.frequency, dtype=float)
    A = np.asarray(params.amplitude, dtype=float)
    arg = w[None, :] * t[:, None] + np.asarray(params.phase, dtype=float)[None, :]
    sn, cs = np.sin(arg), np.cos(arg)
    u = (A * sn, A * w * cs, -A * w**2 * sn, -A * w**3 * cs)
    inside = ((t > 0.0) & (t < T_end))[None, :, None]
    return np.stack(_product(e, u)) * inside


def fit_scale(params: ExcitationParams, p, v, a, dt: float, q_lower, q_upper, v_max, a_max,
              j_max, T_end: float | None = None) -> np.ndarray:
    """Largest k_i in [0, 1] per hand joint such that the transfer's samples plus k_i
    times the excitation stay within the limits.

    p, v, a: (n, 6) samples at t = 0, dt, ..., (n - 1) dt (the first row is the start, the
    last one at or after the excitation's end T_end, default (n - 1) dt); limits: (6,).  The
    checked quantities are those of the OTG's output: position, velocity, acceleration and
    the jerk as the change of a over one cycle / dt.
    """
    hand = list(HAND_JOINTS)
    p, v, a = (np.asarray(x, dtype=float)[:, hand] for x in (p, v, a))
    lo, hi, vm, am, jm = (np.asarray(x, dtype=float)[hand]
                          for x in (q_lower, q_upper, v_max, a_max, j_max))
    n = p.shape[0]
    S = excitation_offsets(params, dt * np.arange(n), (n - 1) * dt if T_end is None else T_end)

    def room(x, y, lower, upper):  # largest k >= 0 with lower <= x + k y <= upper
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.where(y > 0, (upper - x) / y, np.where(y < 0, (lower - x) / y, np.inf))
        return np.clip(r.min(axis=0), 0.0, None)

    k = np.ones(3)
    k = np.minimum(k, room(p, S[0], lo, hi))
    k = np.minimum(k, room(v, S[1], -vm, vm))
    k = np.minimum(k, room(a, S[2], -am, am))
    k = np.minimum(k, room(np.diff(a, axis=0), np.diff(S[2], axis=0), -jm * dt, jm * dt))
    return k * (1.0 - 1e-9)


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


def estimation_excitation() -> ExcitationParams:
    """The cell's estimation excitation: 1.5 / 2.0 / 2.5 Hz in J4 / J5 / J6 (the inertial
    rig's spectrum), superposed on the plain time-optimal transfer (``fit``) with at most
    0.15 rad each and a 0.3 s ramp; the transfer is stretched (at most to 1.5 x) only while
    some joint gets less than 30 % of that (0.045 rad).  On the typical bin-to-feeder
    transfer (``benchmarks.motion``) the amplitudes that fit are about 0.05 / 0.065 /
    0.15 rad with no lengthening: J4 turns by pi there and has the least headroom."""
    return ExcitationParams(amplitude=[0.15, 0.15, 0.15], frequency=[1.5, 2.0, 2.5],
                            phase=[0.0, 2.1, 4.2], ramp_time=0.3, min_duration=0.6,
                            lengthen=1.0, fit=True, fit_floor=0.3, max_lengthen=1.5,
                            stretch_step=0.01)
