"""Analytic inverse kinematics of the RX60 (spherical wrist, shoulder offset d3).

Decoupling: the wrist centre p_wc = p_WF - d6 z_F fixes J1..J3 in closed form
(2 shoulder branches x 2 elbow branches), the wrist rotation R_36 = R_W3^T R_WF fixes
J4..J6 as ZYZ Euler angles (2 wrist branches): up to 8 branches.  Because J4 and J6 span
+-270 deg, each branch may have 2*pi-shifted variants of q4/q6 inside the limits; these
are returned too (``include_wraps``), and the solution closest to the current
configuration (Euclidean in joint space) is chosen.  Wrist singularity (sin q5 = 0):
only q4 + q6 (or q4 - q6) is defined; q4 is then taken from ``q_now``.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field

import numpy as np

from models.specs import RX60, RX60Spec
from systems.motion.kinematics import R_W3, X_FG, invert_pose

_TWO_PI = 2.0 * np.pi
_SING_EPS = 1e-10  # |sin q5| below this is treated as the wrist singularity


class IkStatus(enum.Enum):
    OK = "ok"
    UNREACHABLE = "unreachable"  # the wrist centre is outside the arm's workspace
    OUT_OF_LIMITS = "out_of_limits"  # reachable, but every solution violates a joint limit
    INVALID_INPUT = "invalid_input"  # not a finite rigid pose


@dataclass(frozen=True)
class IkResult:
    status: IkStatus
    q: np.ndarray | None  # the chosen solution (closest to q_now), or None
    solutions: list[np.ndarray] = field(default_factory=list)  # all within limits
    message: str = ""

    @property
    def ok(self) -> bool:
        return self.status is IkStatus.OK


class UnreachablePoseError(ValueError):
    """Raised by ``solve_ik_or_raise`` when a pose has no solution within limits."""


def _wrap_pi(x: float) -> float:
    return (x + math.pi) % _TWO_PI - math.pi


def _arm_branches(p_wc: np.ndarray, spec: RX60Spec) -> list[tuple[float, float, float]]:
    """(q1, q2, q3) for the wrist-centre position, [] if out of reach."""
    px, py, pz = (float(x) for x in p_wc)
    r2 = px * px + py * py
    if r2 < spec.d3 * spec.d3:
        return []
    s = math.sqrt(r2 - spec.d3 * spec.d3)
    z1 = pz - spec.d1
    out = []
    for x1 in (s, -s):
        q1 = _wrap_pi(math.atan2(py, px) - math.atan2(spec.d3, x1))
        c3 = (x1 * x1 + z1 * z1 - spec.a2**2 - spec.d4**2) / (2.0 * spec.a2 * spec.d4)
        if abs(c3) > 1.0 + 1e-12:
            continue
        c3 = min(1.0, max(-1.0, c3))
        s3_abs = math.sqrt(max(0.0, 1.0 - c3 * c3))
        for s3 in (s3_abs, -s3_abs):
            q3 = math.atan2(s3, c3)
            k1 = spec.a2 + spec.d4 * c3
            k2 = spec.d4 * s3
            q2 = _wrap_pi(math.atan2(x1, z1) - math.atan2(k2, k1))
            out.append((q1, q2, q3))
    return out


def _wrist_branches(R: np.ndarray, q4_now: float) -> list[tuple[float, float, float]]:
    """ZYZ angles (q4, q5, q6) with Rz(q4) Ry(q5) Rz(q6) = R."""
    s5_abs = np.hypot(R[0, 2], R[1, 2])
    c5 = R[2, 2]
    if s5_abs < _SING_EPS:
        # q5 = 0: R = Rz(q4 + q6); q5 = pi: R = Rz(q4 - q6) Ry(pi).
        q5 = 0.0 if c5 > 0 else np.pi
        phi = np.arctan2(R[1, 0], R[0, 0]) if c5 > 0 else np.arctan2(-R[0, 1], -R[0, 0])
        q4 = q4_now
        q6 = _wrap_pi(phi - q4) if c5 > 0 else _wrap_pi(q4 - phi)
        return [(q4, q5, q6)]
    out = []
    for sign in (1.0, -1.0):
        q5 = np.arctan2(sign * s5_abs, c5)
        q4 = np.arctan2(sign * R[1, 2], sign * R[0, 2])
        q6 = np.arctan2(sign * R[2, 1], -sign * R[2, 0])
        out.append((q4, q5, q6))
    return out


_K = np.array([-1.0, 0.0, 1.0])
# q4/q6 shifts by -2 pi, 0, +2 pi (+-4 pi never fits: the +-270 deg ranges are < 4 pi wide)
_WRAP_OFFSETS = np.zeros((9, 6))
_WRAP_OFFSETS[:, 3] = np.repeat(_K, 3) * _TWO_PI
_WRAP_OFFSETS[:, 5] = np.tile(_K, 3) * _TWO_PI


WRAP_MARGIN = 0.6  # [rad]


def solve_ik_flange(
    X_WF: np.ndarray,
    q_now: np.ndarray | None = None,
    spec: RX60Spec = RX60,
    include_wraps: bool = True,
    limit_tol: float = 1e-12,
    wrist_room: bool = True,
) -> IkResult:
    """All joint solutions for a flange pose X_WF (4x4), filtered by the joint limits.

    Returns in ``IkResult.q`` the solution closest to ``q_now`` (default: q = 0) among those
    on the same elbow branch (sign of q3) as ``q_now``, if any; ``solutions`` lists them
    all in that order.  With ``wrist_room`` (the default, for a motion's target), solutions
    whose J4 or J6 comes within ``WRAP_MARGIN`` of a limit rank after the others; without
    it (the knots of a path, which must follow one branch continuously), only the elbow
    branch and the distance count.
    """
    X_WF = np.asarray(X_WF, dtype=float)
    q_ref = np.zeros(spec.n_joints) if q_now is None else np.asarray(q_now, dtype=float)
    if X_WF.shape != (4, 4) or not np.all(np.isfinite(X_WF)):
        return IkResult(IkStatus.INVALID_INPUT, None, [], "X_WF must be a finite 4x4 pose")
    R_WF = X_WF[:3, :3]
    if np.linalg.norm(R_WF.T @ R_WF - np.eye(3)) > 1e-6 or np.linalg.det(R_WF) < 0:
        return IkResult(IkStatus.INVALID_INPUT, None, [], "X_WF rotation is not orthonormal")
    p_wc = X_WF[:3, 3] - spec.d6 * R_WF[:, 2]
    arms = _arm_branches(p_wc, spec)
    if not arms:
        return IkResult(
            IkStatus.UNREACHABLE, None, [],
            f"wrist centre {np.round(p_wc, 4).tolist()} m is outside the RX60 workspace",
        )
    lo = spec.q_lower_array - limit_tol
    hi = spec.q_upper_array + limit_tol
    branches = []
    for q1, q2, q3 in arms:
        R36 = R_W3(np.array([q1, q2, q3])).T @ R_WF
        for q4, q5, q6 in _wrist_branches(R36, float(q_ref[3])):
            branches.append((q1, q2, q3, q4, q5, q6))
    cands = np.array(branches)
    if include_wraps:
        cands = (cands[:, None, :] + _WRAP_OFFSETS[None]).reshape(-1, 6)
    cands = cands[np.all((cands >= lo) & (cands <= hi), axis=1)]
    if len(cands) == 0:
        return IkResult(
            IkStatus.OUT_OF_LIMITS, None, [],
            "pose is reachable but every IK branch violates a joint limit",
        )
    # Rank: same elbow branch (sign of q3) as q_ref first, then the joint-space distance.
    # A nearer solution on the other elbow branch is the arm swinging over the top: a long,
    # wide motion the cell never wants when a same-branch solution exists.
    def mismatch(i: int) -> np.ndarray:
        if abs(q_ref[i]) < 1e-9:
            return np.zeros(len(cands))
        return (np.sign(cands[:, i]) != np.sign(q_ref[i])).astype(float)

    # Then prefer J4/J6 turns (of the +-270 deg range, 2 pi apart) that keep WRAP_MARGIN to
    # their limits, so the wrist keeps room for the estimation trajectory's sinusoids.
    wrist = cands[:, [3, 5]]
    def is_cramped(w):
        return np.any((w - lo[[3, 5]] < WRAP_MARGIN) | (hi[[3, 5]] - w < WRAP_MARGIN), axis=-1)

    # (a wrist already cramped at q_ref is where the robot is: then only distance counts)
    cramped = (is_cramped(wrist) & ~is_cramped(q_ref[[3, 5]])).astype(float)
    if not wrist_room:
        cramped[:] = 0.0
    dist = np.sum((cands - q_ref) ** 2, axis=1)
    cands = cands[np.lexsort((dist, cramped, mismatch(2)))]
    sols = list(cands)
    return IkResult(IkStatus.OK, sols[0], sols, "")


def solve_ik_gripper(
    X_WG: np.ndarray, q_now: np.ndarray | None = None, spec: RX60Spec = RX60, **kwargs
) -> IkResult:
    """IK for the gripper frame G (jaw-tip centre), via X_WF = X_WG X_GF."""
    X_WG = np.asarray(X_WG, dtype=float)
    if X_WG.shape != (4, 4) or not np.all(np.isfinite(X_WG)):
        return IkResult(IkStatus.INVALID_INPUT, None, [], "X_WG must be a finite 4x4 pose")
    return solve_ik_flange(X_WG @ invert_pose(X_FG()), q_now, spec, **kwargs)


def solve_ik_or_raise(X_WG: np.ndarray, q_now: np.ndarray | None = None) -> np.ndarray:
    """Gripper IK that raises ``UnreachablePoseError`` (with the reason) on failure."""
    res = solve_ik_gripper(X_WG, q_now)
    if not res.ok:
        raise UnreachablePoseError(f"gripper pose X_WG: {res.status.value}: {res.message}")
    return res.q
