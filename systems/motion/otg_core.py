"""Jerk-limited online trajectory generation (ruckig) as a pure step function.

Everything that determines the motion lives in the immutable ``OtgState``: the current
desired sample (p, v, a), the origin of the active plan (the total p, v, a when the target
was accepted), the active target, and the cycle count since then.  The ruckig trajectory is
a pure function of (origin, target, limits) and is only memoised (``OtgPlanner``), so a
copied or reset state reproduces the motion bit for bit.  A new target (a new ``seq``) is
validated and planned from the current sample in the same cycle it is seen, so the very
next sample already follows it (switch latency 1 cycle) and p, v, a stay continuous.
"""

from __future__ import annotations

import atexit
import enum
import weakref
from collections import OrderedDict
from dataclasses import dataclass, replace

import numpy as np
from ruckig import (
    ControlInterface,
    InputParameter,
    Result,
    Ruckig,
    RuckigError,
    Synchronization,
    Trajectory,
)

from models.specs import RX60, RX60Spec
from systems.motion.excitation import (
    HAND_JOINTS,
    ExcitationParamError,
    ExcitationParams,
    excitation_bounds,
    excitation_offset,
    fit_scale,
)
from systems.motion.path import JointPath

N = 6
_HAND = list(HAND_JOINTS)


def _freeze(*arrays) -> None:
    for a in arrays:
        if isinstance(a, np.ndarray):
            a.setflags(write=False)


class TargetMode(enum.Enum):
    POSITION = "position"  # reach q (with velocity v) time-optimally
    VELOCITY = "velocity"  # reach the joint velocity v


class OtgStatus(enum.Enum):
    HOLDING = "holding"  # no target yet: holding the initial configuration
    MOVING = "moving"
    REACHED = "reached"
    LIMIT_STOP = "limit_stop"  # a velocity motion was braked (to rest) before a joint limit


@dataclass(frozen=True)
class JointTarget:
    """A target for the OTG; a new ``seq`` marks a new target."""

    mode: TargetMode
    q: np.ndarray  # (6,) target position [rad] (position mode)
    v: np.ndarray  # (6,) target velocity [rad/s]
    seq: int
    excitation: ExcitationParams | None = None  # hand-joint sinusoids (position mode)
    straight: bool = False  # straight line in joint space (ruckig phase synchronisation)
    a: np.ndarray | None = None  # (6,) target acceleration [rad/s^2] (None: zero)
    path: JointPath | None = None  # follow this joint path to its end (q, v, a: its end)
    limit_scale: float = 1.0  # plan with this share of v, a, j (e.g. a part held by friction)

    def __post_init__(self):  # private read-only copies: safe to share between contexts
        if self.a is None:
            object.__setattr__(self, "a", np.zeros(N))
        for name in ("q", "v", "a"):
            try:
                arr = np.array(getattr(self, name), dtype=float)
            except (TypeError, ValueError):
                arr = np.full(1, np.nan)  # refused by validate_target
            object.__setattr__(self, name, arr)
        _freeze(self.q, self.v, self.a)

    def __deepcopy__(self, memo):  # immutable (read-only arrays): Drake's state copies share it
        return self

    @staticmethod
    def position(q, seq: int, v=None, excitation: ExcitationParams | None = None,
                 straight: bool = False, a=None, limit_scale: float = 1.0):
        v = np.zeros(N) if v is None else v
        return JointTarget(TargetMode.POSITION, q, v, seq, excitation, straight, a, None,
                           limit_scale)

    @staticmethod
    def along(path: JointPath, seq: int):
        """Follow ``path`` from the current state to its end (reached at ``speed_end``)."""
        q, v, a = path.state(path.length, path.speed_end, 0.0)
        return JointTarget(TargetMode.POSITION, q, v, seq, None, False, a, path)

    @staticmethod
    def velocity(v, seq: int):
        return JointTarget(TargetMode.VELOCITY, np.zeros(N), v, seq)


@dataclass(frozen=True)
class MotionLimits:
    q_lower: np.ndarray
    q_upper: np.ndarray
    v_max: np.ndarray
    a_max: np.ndarray
    j_max: np.ndarray

    @staticmethod
    def from_plant(plant, robot, spec: RX60Spec = RX60) -> MotionLimits:
        """Position and velocity limits read from the plant's arm joints, acceleration and
        jerk limits from ``spec`` (the plant has none)."""
        idx = [plant.GetJointByName(n, robot.rx60).position_start()
               for n in robot.arm_joint_names]
        vdx = [plant.GetJointByName(n, robot.rx60).velocity_start()
               for n in robot.arm_joint_names]
        return MotionLimits(plant.GetPositionLowerLimits()[idx],
                            plant.GetPositionUpperLimits()[idx],
                            plant.GetVelocityUpperLimits()[vdx],
                            np.array(spec.a_max), np.array(spec.j_max))

    @staticmethod
    def from_spec(spec: RX60Spec = RX60, scale: float = 1.0) -> MotionLimits:
        """Limits of ``spec``; ``scale`` in (0, 1] scales v, a and j (not positions)."""
        if not 0.0 < scale <= 1.0:
            raise ValueError("limit scale must be in (0, 1]")
        return MotionLimits(spec.q_lower_array, spec.q_upper_array,
                            scale * np.array(spec.v_max), scale * np.array(spec.a_max),
                            scale * np.array(spec.j_max))


@dataclass(frozen=True)
class OtgState:
    p: np.ndarray  # (6,) desired position sample [rad]
    v: np.ndarray  # (6,) [rad/s]
    a: np.ndarray  # (6,) [rad/s^2]
    origin: np.ndarray  # (18,) p, v, a at the start of the active plan
    target: JointTarget | None
    k: int  # samples taken since the plan started
    T_end: float  # end of the excitation [s since plan start]; 0 without excitation
    duration: float  # ruckig duration of the active plan [s]
    seq_seen: int  # latest target seq seen on the input
    seq_accepted: int  # seq of the active target
    status: OtgStatus
    reached: bool = False  # the active plan (and its excitation) has ended
    seq_rejected: int = -1  # latest refused seq (the previous motion went on)
    message: str = ""  # why seq_rejected was refused, or why a limit stop happened
    passed: bool = False  # braking after a pass-through target that had no successor

    def __post_init__(self):
        _freeze(self.p, self.v, self.a, self.origin)

    def __deepcopy__(self, memo):  # immutable (read-only arrays): Drake's state copies share it
        return self

    @property
    def last_target_rejected(self) -> bool:
        return self.seq_rejected == self.seq_seen and self.seq_seen != self.seq_accepted

    @staticmethod
    def hold(q) -> OtgState:
        q = np.asarray(q, dtype=float).copy()
        z = np.zeros(N)
        return OtgState(q, z, z.copy(), np.concatenate([q, z, z]), None, 0, 0.0, 0.0,
                        -1, -1, OtgStatus.HOLDING, True)


def _over_limit(quantity: str, x: np.ndarray, x_max: np.ndarray, limit: str, unit: str,
                tol: float) -> str:
    """'' if |x| <= x_max (+ tol) in every joint, else a message naming the first joint."""
    bad = np.nonzero(np.abs(x) > x_max + tol)[0]
    if not bad.size:
        return ""
    j = bad[0]
    return (f"target {quantity} of J{j + 1} = {x[j]:.4g} {unit} exceeds "
            f"{limit} = {x_max[j]:.4g} {unit}")


def validate_target(target: JointTarget, limits: MotionLimits, tol: float = 1e-9) -> str:
    """'' if ``target`` is acceptable, else a message naming the offending quantity."""
    if not isinstance(target, JointTarget):
        return f"target must be a JointTarget, got {type(target).__name__}"
    for name, x in (("q", target.q), ("v", target.v), ("a", target.a)):
        if np.shape(x) != (N,) or not np.all(np.isfinite(x)):
            return f"target {name} must be {N} finite floats"
    if not (isinstance(target.limit_scale, float | int) and 0.0 < target.limit_scale <= 1.0):
        return f"target limit_scale must be in (0, 1], got {target.limit_scale!r}"
    msg = _over_limit("acceleration", target.a, limits.a_max, "a_max", "rad/s^2", tol)
    if msg:
        return msg
    if target.path is not None:
        if not isinstance(target.path, JointPath):
            return "target path must be a JointPath"
        if target.excitation is not None or target.mode is not TargetMode.POSITION:
            return "a path target must be a position target without excitation"
        q = target.path.q
        bad = np.nonzero(np.any((q < limits.q_lower - tol) | (q > limits.q_upper + tol), axis=0))[0]
        if bad.size:
            return f"target path leaves the position limits of J{bad[0] + 1}"
    msg = _over_limit("velocity", target.v, limits.v_max, "v_max", "rad/s", tol)
    if msg:
        return msg
    if target.mode is TargetMode.POSITION:
        bad = np.nonzero((target.q < limits.q_lower - tol) | (target.q > limits.q_upper + tol))[0]
        if bad.size:
            j = bad[0]
            return (f"target position of J{j + 1} = {target.q[j]:.4g} rad is outside "
                    f"[{limits.q_lower[j]:.4g}, {limits.q_upper[j]:.4g}] rad")
    elif target.excitation is not None:
        return "excitation is only allowed with position targets"
    if target.excitation is not None:
        if not isinstance(target.excitation, ExcitationParams):
            return "target excitation must be an ExcitationParams"
        try:
            target.excitation.validate()
        except ExcitationParamError as err:
            return str(err)
    return ""


def excitation_limits(limits: MotionLimits, exc: ExcitationParams | None = None):
    """(v, a, j) [rad/s, rad/s^2, rad/s^3] left for a joint move: the limits, less the
    excitation's bounds on the hand joints."""
    v, a, j = limits.v_max.copy(), limits.a_max.copy(), limits.j_max.copy()
    if exc is not None:
        b = excitation_bounds(exc)
        v[_HAND] -= b[1]
        a[_HAND] -= b[2]
        j[_HAND] -= b[3]
    return v, a, j


def target_state_fits(limits: MotionLimits, target: JointTarget) -> bool:
    """Whether ruckig accepts the target's (v, a) under the limits the OTG plans a joint
    move to it with (``limit_scale`` of them, less a superposed excitation's share unless
    it is fitted): a target state from which the motion would have come faster than those
    limits (e.g. a line entry speed planned for the full limits) is refused
    (ErrorInvalidInput)."""
    exc = target.excitation
    v, a, j = (x * target.limit_scale for x in
               excitation_limits(limits, None if exc is None or exc.fit else exc))
    inp = InputParameter(N)
    inp.current_position = target.q
    inp.current_velocity = np.zeros(N)
    inp.current_acceleration = np.zeros(N)
    inp.target_position, inp.target_velocity, inp.target_acceleration = \
        target.q, target.v, target.a
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = v, a, j
    try:
        return bool(inp.validate(False, True))
    except RuckigError:
        return False


def _over_speed(v: np.ndarray, v_max: np.ndarray, tol: float = 1e-9) -> bool:
    return bool(np.any(np.abs(v) > v_max * (1.0 + tol)))


def _smoothstep_with_derivatives(x: float) -> tuple[float, float, float]:
    """S(x) = 10x^3 - 15x^4 + 6x^5 clamped to [0, 1], and S', S''."""
    if x <= 0.0:
        return 0.0, 0.0, 0.0
    if x >= 1.0:
        return 1.0, 0.0, 0.0
    return (x**3 * (10 - 15 * x + 6 * x * x), 30 * x * x * (1 - x) ** 2,
            60 * x * (1 - x) * (1 - 2 * x))


def _calculate(otg: Ruckig, inp: InputParameter, traj: Trajectory) -> tuple[Trajectory, Result]:
    """ruckig's calculate; an input it refuses (RuckigError) is a Result error, and so is a
    result code its Python enum does not name (ruckig's ErrorTrajectoryDuration, -101: the
    trajectory longer than its numerical limit, which the binding raises as a ValueError)."""
    try:
        return traj, otg.calculate(inp, traj)
    except RuckigError:
        return traj, Result.ErrorInvalidInput
    except ValueError:
        return traj, Result.Error


_PLANNERS: weakref.WeakSet = weakref.WeakSet()


@atexit.register
def _release_ruckig_objects() -> None:
    """Free ruckig objects before interpreter exit (Drake keeps Python systems alive
    until then, and nanobind would otherwise print leak warnings)."""
    for planner in list(_PLANNERS):
        planner._cache.clear()
        planner._last = None
        planner._otg = None
        planner._otg1 = None


class OtgPlanner:
    """ruckig wrapper: ``step(state, target) -> state`` at a fixed cycle ``dt``."""

    def __init__(self, limits: MotionLimits, dt: float = 0.002, cache_size: int = 16,
                 pass_through_grace: float = 0.01):
        if not dt > 0:
            raise ValueError("OTG cycle time dt [s] must be > 0")
        if not pass_through_grace >= 0:
            raise ValueError("OTG pass_through_grace [s] must be >= 0")
        self.limits = limits
        self.dt = float(dt)
        self.pass_through_grace = float(pass_through_grace)
        self.path_capture = 0.02  # farthest joint offset [rad] from a path to enter it
        self.path_fade_time = 0.04  # velocity/acceleration residuals fade out over this [s]
        self.path_min_rest = 0.01  # shortest rest of a path that is followed [m]
        self._otg1 = Ruckig(1, self.dt)
        self._otg = Ruckig(N, self.dt)
        self._cache: OrderedDict[bytes, tuple[Trajectory, Result]] = OrderedDict()
        self._cache_size = cache_size
        # (origin, target, entry) of the last _plan call: a motion samples the same plan at
        # every cycle with the very same (immutable) origin array and target, so an
        # identity check skips building the cache key (~15 us a cycle)
        self._last: tuple | None = None
        _PLANNERS.add(self)

    def plan(self, origin: np.ndarray, target: JointTarget) -> tuple[Trajectory, Result]:
        """The (memoised) ruckig trajectory from ``origin`` (p, v, a) to ``target``."""
        return self._plan(origin, target)[:2]

    def excitation_of(self, origin: np.ndarray, target: JointTarget) -> ExcitationParams | None:
        """The excitation as superposed on the plan from ``origin`` to ``target``: with
        ``fit``, the amplitudes scaled to what fits (``excitation.fit_scale``)."""
        return self._plan(origin, target)[2]

    def _calc(self, origin, target, exc=None, minimum_duration=None, share=None):
        v, a, j = (x * target.limit_scale for x in excitation_limits(self.limits, exc))
        if share is not None:  # the hand joints planned with share x their limits
            v[_HAND] *= share
            a[_HAND] *= share
            j[_HAND] *= share
        inp = InputParameter(N)
        inp.current_position = origin[:N]
        inp.current_velocity = origin[N:2 * N]
        inp.current_acceleration = origin[2 * N:]
        inp.target_position = target.q
        inp.target_velocity = target.v
        inp.target_acceleration = target.a
        inp.max_velocity = v
        inp.max_acceleration = a
        inp.max_jerk = j
        if target.mode is TargetMode.VELOCITY:
            inp.control_interface = ControlInterface.Velocity
        if target.straight:
            inp.synchronization = Synchronization.Phase  # falls back to Time if impossible
        if minimum_duration is not None:
            inp.minimum_duration = minimum_duration
        return _calculate(self._otg, inp, Trajectory(N))

    def _samples(self, origin, traj) -> np.ndarray:
        """(n, 18): origin, then p, v, a at dt, 2 dt, ... up to the first t >= duration."""
        n = int(np.ceil(traj.duration / self.dt - 1e-9))
        rows = [origin] + [np.concatenate(traj.at_time(k * self.dt)[:3])
                           for k in range(1, n + 1)]
        return np.array(rows)

    def _hand_share(self, origin, target, T: float, iterations: int = 12) -> np.ndarray:
        """Per hand joint the smallest share (of v, a, j limits, in [0.05, 1]) with which
        the joint alone still reaches its target within T: the rest is the excitation's."""
        lim = self.limits
        share = np.ones(3)
        otg = Ruckig(1, self.dt)
        for i, j in enumerate(_HAND):
            def duration(r, j=j):
                inp = InputParameter(1)
                inp.current_position = [origin[j]]
                inp.current_velocity = [origin[N + j]]
                inp.current_acceleration = [origin[2 * N + j]]
                inp.target_position = [target.q[j]]
                inp.target_velocity = [target.v[j]]
                inp.target_acceleration = [target.a[j]]
                r = r * target.limit_scale
                inp.max_velocity = [r * lim.v_max[j]]
                inp.max_acceleration = [r * lim.a_max[j]]
                inp.max_jerk = [r * lim.j_max[j]]
                traj = Trajectory(1)
                # (a refused input, e.g. the target state outside the reduced limits, is
                # an error result: _calculate)
                ok = _calculate(otg, inp, traj)[1] in (Result.Working, Result.Finished)
                return traj.duration if ok else np.inf
            # the target's own velocity and acceleration must fit into the share
            sc = target.limit_scale
            lo = min(1.0, max(0.05, abs(target.v[j]) / (sc * lim.v_max[j]) * 1.001,
                              abs(target.a[j]) / (sc * lim.a_max[j]) * 1.001))
            hi = 1.0
            if duration(lo) <= T:
                share[i] = lo
                continue
            for _ in range(iterations):
                mid = 0.5 * (lo + hi)
                lo, hi = (lo, mid) if duration(mid) <= T else (mid, hi)
            share[i] = hi
        return share

    def _fit(self, origin, target, exc):
        """The shortest plan (to within ``stretch_step``) on which k_i >= fit_floor, between
        the time-optimal one and ``max_lengthen`` x it, and the excitation with amplitudes
        k_i A_i.  At each duration T the hand joints are planned with the smallest share of
        their limits that keeps T (``_hand_share``): the excitation gets the rest."""
        lim = self.limits

        def attempt(T, T0):
            share = self._hand_share(origin, target, T)
            traj, result = self._calc(origin, target, None, T if T > T0 else None, share)
            if result not in (Result.Working, Result.Finished):  # full hand limits then
                traj, result = self._calc(origin, target, None, T if T > T0 else None)
            if result not in (Result.Working, Result.Finished):
                return traj, result, np.zeros(3), True
            H = self._samples(origin, traj)
            k = fit_scale(exc, H[:, :N], H[:, N:2 * N], H[:, 2 * N:], self.dt, lim.q_lower,
                          lim.q_upper, lim.v_max, lim.a_max, lim.j_max, traj.duration)
            return traj, result, k, bool(np.all(k >= exc.fit_floor))

        def done(r):
            amplitude = [float(x) for x in np.asarray(exc.amplitude) * r[2]]
            return r[0], r[1], replace(exc, amplitude=amplitude)

        T0 = self._calc(origin, target)[0].duration
        lo = max(exc.lengthen * T0, exc.min_duration)
        best = attempt(lo, T0)
        if best[3]:
            return done(best)
        hi = max(exc.max_lengthen * T0, lo)
        best = attempt(hi, T0)
        if not best[3]:
            return done(best)  # the best there is: smaller amplitudes, within the limits
        while hi > lo * (1.0 + exc.stretch_step):
            mid = 0.5 * (lo + hi)
            r = attempt(mid, T0)
            if r[3]:
                hi, best = mid, r
            else:
                lo = mid
        return done(best)

    def _plan(self, origin: np.ndarray, target: JointTarget):
        last = self._last
        if last is not None and last[0] is origin and last[1] is target \
                and not origin.flags.writeable:
            return last[2]
        entry = self._plan_keyed(origin, target)
        self._last = (origin, target, entry)
        return entry

    def _plan_keyed(self, origin: np.ndarray, target: JointTarget):
        exc = target.excitation
        key = (origin.tobytes() + target.q.tobytes() + target.v.tobytes() + target.a.tobytes()
               + target.mode.value.encode() + repr(exc).encode() + bytes([target.straight])
               + (target.path.key if target.path is not None else b"")
               + repr(float(target.limit_scale)).encode())
        hit = self._cache.get(key)
        if hit is not None:
            self._cache.move_to_end(key)
            return hit
        if target.path is not None:
            entry = self._plan_path(origin, target)
        elif exc is None:
            entry = (*self._calc(origin, target), None, None)
        elif exc.fit:
            entry = (*self._fit(origin, target, exc), None)
        else:
            # stretch the transfer: at least lengthen x the time-optimal one (paper: ~+20 %)
            fastest, _ = self.plan(origin, replace(target, excitation=None))
            entry = (*self._calc(origin, target, exc,
                                 max(exc.lengthen * fastest.duration, exc.min_duration)), exc,
                     None)
        self._cache[key] = entry
        if len(self._cache) > self._cache_size:
            self._cache.popitem(last=False)
        return entry

    def _plan_path(self, origin: np.ndarray, target: JointTarget):
        """1-D profile along the path from the point s0 nearest to origin's position.

        The residual (origin minus the path state there) is absorbed so that p, v, a stay
        continuous: the position offset dp decays along the path, dp (1 - S(x)), x = (s -
        s0) / (length - s0) with the quintic smoothstep S (no jump at the end, a jerk of
        order |dp| l'^3 / length^3); the velocity and acceleration residuals (tiny: the
        part across the path) fade out in time over ``path_fade_time``.  An origin farther
        than ``path_capture`` from the path, or too near its end: a joint move to its end.
        """
        path = target.path
        p0, v0, a0 = origin[:N], origin[N:2 * N], origin[2 * N:]
        s0 = path.project(p0)
        d1, d2 = path.eval(s0, 1), path.eval(s0, 2)
        n2 = float(d1 @ d1)
        sd0 = float(d1 @ v0) / n2
        sdd0 = float(d1 @ (a0 - d2 * sd0 * sd0)) / n2
        qp, qv, qa = path.state(s0, sd0, sdd0)
        dp = p0 - qp
        if np.abs(dp).max() > self.path_capture or path.length - s0 < self.path_min_rest:
            traj, result = self._calc(origin, replace(target, path=None, straight=True))
            return traj, result, None, None
        inp = InputParameter(1)
        inp.current_position, inp.current_velocity, inp.current_acceleration = [s0], [sd0], [sdd0]
        inp.target_position, inp.target_velocity = [path.length], [path.speed_end]
        inp.target_acceleration = [0.0]
        inp.max_velocity, inp.max_acceleration, inp.max_jerk = [path.v_l], [path.a_l], [path.j_l]
        resid = (s0, dp, v0 - qv, a0 - qa)
        return (*_calculate(self._otg1, inp, Trajectory(1)), None, resid)

    def _path_sample(self, target, traj, resid, t):
        s, sd, sdd = (x[0] for x in traj.at_time(t)[:3])
        path = target.path
        p, v, a = path.state(s, sd, sdd)
        s0, dp, dv, da = resid
        lam = path.length - s0
        S = _smoothstep_with_derivatives((s - s0) / lam)
        w0, w1, w2 = 1.0 - S[0], -S[1] / lam, -S[2] / lam**2
        p, v, a = p + dp * w0, v + dp * w1 * sd, a + dp * (w2 * sd * sd + w1 * sdd)
        Tf = self.path_fade_time
        if t < Tf:
            u = t / Tf
            b = np.array([
                [Tf * (u - 6 * u**3 + 8 * u**4 - 3 * u**5),
                 Tf**2 * (u**2 - 3 * u**3 + 3 * u**4 - u**5) / 2],
                [1 - 18 * u**2 + 32 * u**3 - 15 * u**4,
                 Tf * (2 * u - 9 * u**2 + 12 * u**3 - 5 * u**4) / 2],
                [(-36 * u + 96 * u**2 - 60 * u**3) / Tf,
                 (2 - 18 * u + 36 * u**2 - 20 * u**3) / 2],
            ])
            r = np.stack([dv, da])
            p, v, a = p + b[0] @ r, v + b[1] @ r, a + b[2] @ r
        return p, v, a

    def _check_plan(self, traj: Trajectory, result: Result, target: JointTarget,
                    exc: ExcitationParams | None = None, resid=None) -> str:
        if result not in (Result.Working, Result.Finished):
            return f"ruckig could not plan the trajectory ({result.name})"
        if resid is not None:
            return ""  # a path: its knots were checked against the limits (validate_target)
        ext = traj.position_extrema
        lo = np.array([b.min for b in ext])
        hi = np.array([b.max for b in ext])
        if exc is not None:
            A = np.asarray(exc.amplitude)
            lo[_HAND] -= A
            hi[_HAND] += A
        bad = np.nonzero((lo < self.limits.q_lower - 1e-9) | (hi > self.limits.q_upper + 1e-9))[0]
        if bad.size:
            j = bad[0]
            return (f"trajectory to the target would leave the limits of J{j + 1}: "
                    f"[{lo[j]:.4g}, {hi[j]:.4g}] not in "
                    f"[{self.limits.q_lower[j]:.4g}, {self.limits.q_upper[j]:.4g}] rad")
        return ""

    def _sample(self, origin, target, k, T_end):
        traj, _, exc, resid = self._plan(origin, target)
        t = k * self.dt
        if resid is not None:
            return (*self._path_sample(target, traj, resid, t), traj.duration)
        p, v, a = (np.array(x) for x in traj.at_time(t))
        if exc is not None and T_end > 0:
            s = excitation_offset(exc, t, T_end)
            p[_HAND] += s[0]
            v[_HAND] += s[1]
            a[_HAND] += s[2]
        return p, v, a, traj.duration

    def _accept(self, state: OtgState, target: JointTarget, status=OtgStatus.MOVING,
                message: str = "") -> OtgState | str:
        origin = np.concatenate([state.p, state.v, state.a])
        traj, result, exc, resid = self._plan(origin, target)
        err = self._check_plan(traj, result, target, exc, resid)
        if err:
            return err
        T_end = traj.duration if target.excitation is not None else 0.0
        return replace(state, origin=origin, target=target, k=0, T_end=T_end,
                       duration=traj.duration, seq_accepted=target.seq, status=status,
                       message=message, passed=False)

    def step(self, state: OtgState, target: JointTarget | None, _guard: bool = True) -> OtgState:
        """One cycle: accept a new target (if any), then advance by ``dt``."""
        if target is not None and target.seq != state.seq_seen:
            state = replace(state, seq_seen=target.seq)
            err = validate_target(target, self.limits)
            new = err or self._accept(state, target)
            if isinstance(new, str):
                state = replace(state, seq_rejected=target.seq, message=new)
            else:
                state = new
        if state.target is None:
            return state
        k = state.k + 1
        p, v, a, duration = self._sample(state.origin, state.target, k, state.T_end)
        if _guard and state.target.path is not None and _over_speed(v, self.limits.v_max):
            # a path sample past a joint's speed limit (entered faster than the path allows,
            # or a path the knots' checks missed): brake to rest from the last sample
            return self._emergency_brake(state, v)
        # a velocity target (or a position target passed with a velocity) keeps moving at
        # its end: check every cycle that braking from the next sample stays within limits
        moving_on = bool(np.any(state.target.v != 0))
        if _guard and moving_on and not self._can_stop(p, v, a):
            braked = self._brake(state, OtgStatus.LIMIT_STOP,
                                 f"target seq {state.seq_accepted}: braked before a joint limit")
            if not isinstance(braked, str):
                return braked
        t = k * self.dt
        done = bool(t >= duration - 1e-12 and t >= state.T_end)
        if done and moving_on and state.target.mode is TargetMode.POSITION \
                and t - duration > self.pass_through_grace + 1e-12:
            # a pass-through target (reached with its velocity) and no next target within
            # the grace time: brake to rest instead of coasting on (still "reached")
            braked = self._brake(state, OtgStatus.REACHED,
                                 f"target seq {state.seq_accepted} passed through, no next "
                                 "target: braking to rest", passed=True)
            if not isinstance(braked, str):
                return braked
        status = state.status
        if status is not OtgStatus.LIMIT_STOP:
            status = OtgStatus.REACHED if done or state.passed else OtgStatus.MOVING
        return replace(state, p=p, v=v, a=a, k=k, status=status, reached=done or state.passed)

    def _emergency_brake(self, state: OtgState, v_next: np.ndarray) -> OtgState:
        """Brake to rest from ``state`` (within the limits) instead of taking the path sample
        whose speed ``v_next`` passes v_max; if ruckig cannot plan the stop either, hold the
        last position at rest (the arm's tracking takes the step).  The target counts as
        refused (``seq_rejected``): its motion did not reach its end."""
        j = int(np.argmax(np.abs(v_next) / self.limits.v_max))
        message = (f"target seq {state.seq_accepted}: its path would turn J{j + 1} at "
                   f"{v_next[j]:.4g} rad/s, past v_max {self.limits.v_max[j]:.4g}: braked")
        braked = self._brake(state, OtgStatus.LIMIT_STOP, message,
                             seq_rejected=state.seq_accepted)
        if not isinstance(braked, str):
            return braked
        z = np.zeros(N)
        return replace(state, v=z, a=z, origin=np.concatenate([state.p, z, z]), target=None,
                       k=0, T_end=0.0, duration=0.0, status=OtgStatus.LIMIT_STOP,
                       reached=True, seq_rejected=state.seq_accepted,
                       message=message + f" (held: {braked})")

    def _brake(self, state: OtgState, status: OtgStatus, message: str,
               **marks) -> OtgState | str:
        """The first cycle of a jerk-limited stop to rest from ``state``'s sample (its
        target seq kept, ``marks`` set on the state), or why ruckig cannot plan it."""
        stop = JointTarget.velocity(np.zeros(N), state.seq_accepted)
        braking = self._accept(state, stop, status, message)
        if isinstance(braking, str):
            return braking
        return self.step(replace(braking, seq_seen=state.seq_seen, **marks), None, _guard=False)

    def _can_stop(self, p, v, a) -> bool:
        """True if braking to rest from (p, v, a) stays inside the joint limits."""
        stop = JointTarget.velocity(np.zeros(N), -1)
        inp = InputParameter(N)
        inp.control_interface = ControlInterface.Velocity
        inp.current_position, inp.current_velocity, inp.current_acceleration = p, v, a
        inp.target_velocity = np.zeros(N)
        inp.target_acceleration = np.zeros(N)
        inp.max_velocity = self.limits.v_max
        inp.max_acceleration = self.limits.a_max
        inp.max_jerk = self.limits.j_max
        traj, result = _calculate(self._otg, inp, Trajectory(N))
        return not self._check_plan(traj, result, stop)
