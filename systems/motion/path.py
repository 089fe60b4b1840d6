"""Joint paths of Cartesian straight lines, followed by a 1-D jerk-limited profile.

A ``JointPath`` is the IK of a straight segment of G sampled at knots l_i (metres along the
line) with the exact tangents dq/dl there (IK at l +- 0.1 mm), interpolated by a cubic
Hermite spline q(l).  The OTG (``otg_core``) moves along it with a 1-D ruckig profile l(t)
from the current speed to ``speed_end``: q = q(l), v = q'(l) l', a = q''(l) l'^2 + q'(l) l'',
so G stays on the line (to the spline's interpolation error, ``max_line_deviation``) at
every speed and passes the knots without stopping.  The 1-D limits ``v_l``, ``a_l``,
``j_l`` are ``share`` of what the joints allow along the path, the curvature terms
(q'' l'^2, q''' l'^3 + 3 q'' l' l'') subtracted with their largest values.
"""

from __future__ import annotations

import bisect
import hashlib
from dataclasses import dataclass

import numpy as np

N = 6


class JointPathError(ValueError):
    """A joint path's knots, tangents or limits have the wrong shape or values."""


def _basis(u: np.ndarray, order: int) -> np.ndarray:
    """Cubic Hermite basis (h00, h10, h01, h11) or its derivative w.r.t. u: (4, n)."""
    u = np.asarray(u, dtype=float)
    one = np.ones_like(u)
    if order == 0:
        return np.stack([2 * u**3 - 3 * u**2 + 1, u**3 - 2 * u**2 + u, -2 * u**3 + 3 * u**2,
                         u**3 - u**2])
    if order == 1:
        return np.stack([6 * u**2 - 6 * u, 3 * u**2 - 4 * u + 1, -6 * u**2 + 6 * u,
                         3 * u**2 - 2 * u])
    if order == 2:
        return np.stack([12 * u - 6, 6 * u - 4, -12 * u + 6, 6 * u - 2])
    return np.stack([12 * one, 6 * one, -12 * one, 6 * one])


@dataclass(frozen=True, eq=False)
class JointPath:
    """q(l) on [0, length]; immutable (shared by targets and OTG states)."""

    l: np.ndarray  # (m,) knots [m], increasing from 0
    q: np.ndarray  # (m, 6) joint positions at the knots [rad]
    dq: np.ndarray  # (m, 6) tangents dq/dl at the knots [rad/m]
    v_l: float  # speed limit along the path [m/s]
    a_l: float  # acceleration limit along the path [m/s^2]
    j_l: float  # jerk limit along the path [m/s^3]
    speed_start: float  # l' at l = 0 [m/s] (the speed the path is entered with)
    speed_end: float  # l' at l = length [m/s]

    def __post_init__(self):
        for name in ("l", "q", "dq"):
            arr = np.array(getattr(self, name), dtype=float)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        m = self.l.shape[0]
        if self.l.ndim != 1 or m < 2 or self.l[0] != 0.0 or np.any(np.diff(self.l) <= 0):
            raise JointPathError("path knots l [m] must be >= 2 increasing values from 0")
        if self.q.shape != (m, N) or self.dq.shape != (m, N):
            raise JointPathError(f"path q and dq must be ({m}, {N}) arrays [rad, rad/m]")
        if not np.all(np.isfinite(self.q)) or not np.all(np.isfinite(self.dq)):
            raise JointPathError("path q and dq must be finite")
        if not (self.v_l > 0 and self.a_l > 0 and self.j_l > 0):
            raise JointPathError("path limits v_l, a_l, j_l [m/s, m/s^2, m/s^3] must be > 0")
        if not (0 <= self.speed_start <= self.v_l + 1e-12
                and 0 <= self.speed_end <= self.v_l + 1e-12):
            raise JointPathError("path speed_start, speed_end [m/s] must be in [0, v_l]")
        h = hashlib.sha1()
        for x in (self.l, self.q, self.dq, np.array([self.v_l, self.a_l, self.j_l,
                                                     self.speed_start, self.speed_end])):
            h.update(np.ascontiguousarray(x).tobytes())
        object.__setattr__(self, "key", h.digest())
        object.__setattr__(self, "_knots", [float(x) for x in self.l])

    def __deepcopy__(self, memo):
        return self

    def __repr__(self) -> str:
        return f"JointPath(length={self.length:.4g} m, knots={self.l.size})"

    @property
    def length(self) -> float:
        return float(self.l[-1])

    def _segment(self, s: np.ndarray):
        i = np.clip(np.searchsorted(self.l, s, side="right") - 1, 0, self.l.size - 2)
        h = self.l[i + 1] - self.l[i]
        return i, h, (s - self.l[i]) / h  # u outside [0, 1] extrapolates the end segments

    def eval(self, s, order: int = 0) -> np.ndarray:
        """d^order q / dl^order at the arc lengths s: (n, 6) (or (6,) for a scalar s)."""
        scalar = np.ndim(s) == 0
        s = np.atleast_1d(np.asarray(s, dtype=float))
        i, h, u = self._segment(s)
        B = _basis(u, order) / h[None, :] ** order
        hm = h[:, None]
        out = (B[0][:, None] * self.q[i] + B[1][:, None] * hm * self.dq[i]
               + B[2][:, None] * self.q[i + 1] + B[3][:, None] * hm * self.dq[i + 1])
        return out[0] if scalar else out

    def state(self, s: float, sd: float, sdd: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Joint p, v, a at arc length s moving with l' = sd, l'' = sdd (the OTG's per-cycle
        sample: scalar code, about 10x faster than three ``eval`` calls)."""
        m = self.l.size
        i = min(max(bisect.bisect_right(self._knots, s) - 1, 0), m - 2)
        h = self._knots[i + 1] - self._knots[i]
        u = (s - self._knots[i]) / h
        u2, u3 = u * u, u * u * u
        q0, q1, m0, m1 = self.q[i], self.q[i + 1], h * self.dq[i], h * self.dq[i + 1]
        p = ((2 * u3 - 3 * u2 + 1) * q0 + (u3 - 2 * u2 + u) * m0 + (3 * u2 - 2 * u3) * q1
             + (u3 - u2) * m1)
        d1 = ((6 * u2 - 6 * u) * q0 + (3 * u2 - 4 * u + 1) * m0 + (6 * u - 6 * u2) * q1
              + (3 * u2 - 2 * u) * m1) / h
        d2 = ((12 * u - 6) * q0 + (6 * u - 4) * m0 + (6 - 12 * u) * q1 + (6 * u - 2) * m1) / (h * h)
        return p, d1 * sd, d2 * (sd * sd) + d1 * sdd

    def project(self, p: np.ndarray, iterations: int = 8) -> float:
        """The arc length of the point of the path nearest to the joint position p."""
        p = np.asarray(p, dtype=float)
        s = float(self.l[np.argmin(np.linalg.norm(self.q - p, axis=1))])
        for _ in range(iterations):
            r = self.eval(s) - p
            d1, d2 = self.eval(s, 1), self.eval(s, 2)
            f, df = float(d1 @ r), float(d2 @ r + d1 @ d1)
            if df <= 0:
                break
            s = float(np.clip(s - f / df, 0.0, self.length))
        return s

    def dense(self, n_per_segment: int = 8) -> np.ndarray:
        """Arc lengths that sample every spline segment (knots included)."""
        u = np.linspace(0.0, 1.0, n_per_segment + 1)[:-1]
        s = (self.l[:-1, None] + np.diff(self.l)[:, None] * u[None, :]).ravel()
        return np.append(s, self.length)


def path_limits(l, q, dq, v_max, a_max, j_max, share: float) -> tuple[float, float, float]:
    """(v_l, a_l, j_l): ``share`` of the speed, acceleration and jerk along the path that
    every joint allows at every point of the path (dense samples of the spline), the
    curvature terms taken at full speed and acceleration."""
    tmp = JointPath(l, q, dq, 1.0, 1.0, 1.0, 0.0, 0.0)
    s = tmp.dense(16)
    d1, d2, d3 = (np.abs(tmp.eval(s, k)) for k in (1, 2, 3))  # (n, 6) each
    v_max, a_max, j_max = (np.asarray(x, dtype=float)[None, :] for x in (v_max, a_max, j_max))

    def cap(room, d):
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.where(d > 1e-12, room / d, np.inf)
        return float(np.min(r))

    # speed: the joints' speed limits, and at most half of a_max (j_max) for the
    # centripetal terms q2 l'^2 (q3 l'^3), qk = d^k q / dl^k
    v_curv = min(cap(0.5 * a_max, d2) ** 0.5, cap(0.5 * j_max, d3) ** (1.0 / 3.0))
    v_l = share * min(cap(v_max, d1), v_curv)
    # a = q2 l'^2 + q1 l'': what is left after the centripetal part at full speed
    a_l = share * cap(a_max - d2 * v_l**2, d1)
    # jerk = q3 l'^3 + 3 q2 l' l'' + q1 l'(3) : what the first two leave
    j_room = j_max - d3 * v_l**3 - 3 * d2 * v_l * a_l
    if np.any(j_room <= 0):
        raise JointPathError("path curvature leaves no jerk at the speed/acceleration limit")
    j_l = share * cap(j_room, d1)
    return v_l, a_l, j_l


def stop_distance(v: float, a_max: float, j_max: float) -> float:
    """Distance of a jerk-limited stop from speed v at zero acceleration (the same as a
    start from rest to v) [m]."""
    if v <= 0:
        return 0.0
    if v >= a_max**2 / j_max:
        return 0.5 * v * (v / a_max + a_max / j_max)
    return v * np.sqrt(v / j_max)


def reachable_speed(distance: float, a_max: float, j_max: float) -> float:
    """The largest speed from which a jerk-limited stop fits into ``distance`` [m/s]."""
    lo, hi = 0.0, 1.0
    while stop_distance(hi, a_max, j_max) < distance:
        hi *= 2.0
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if stop_distance(mid, a_max, j_max) <= distance else (lo, mid)
    return lo
