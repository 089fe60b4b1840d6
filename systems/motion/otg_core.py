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
from ruckig import ControlInterface, InputParameter, Result, Ruckig, Synchronization, Trajectory

from models.specs import RX60, RX60Spec
from systems.motion.excitation import (
    HAND_JOINTS,
    ExcitationParamError,
    ExcitationParams,
    excitation_bounds,
    excitation_offset,
)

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

    def __post_init__(self):  # private read-only copies: safe to share between contexts
        for name in ("q", "v"):
            try:
                arr = np.array(getattr(self, name), dtype=float)
            except (TypeError, ValueError):
                arr = np.full(1, np.nan)  # refused by validate_target
            object.__setattr__(self, name, arr)
        _freeze(self.q, self.v)

    def __deepcopy__(self, memo):  # immutable (read-only arrays): Drake's state copies share it
        return self

    @staticmethod
    def position(q, seq: int, v=None, excitation: ExcitationParams | None = None,
                 straight: bool = False):
        v = np.zeros(N) if v is None else v
        return JointTarget(TargetMode.POSITION, q, v, seq, excitation, straight)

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


def validate_target(target: JointTarget, limits: MotionLimits, tol: float = 1e-9) -> str:
    """'' if ``target`` is acceptable, else a message naming the offending quantity."""
    if not isinstance(target, JointTarget):
        return f"target must be a JointTarget, got {type(target).__name__}"
    for name, x in (("q", target.q), ("v", target.v)):
        if np.shape(x) != (N,) or not np.all(np.isfinite(x)):
            return f"target {name} must be {N} finite floats"
    bad = np.nonzero(np.abs(target.v) > limits.v_max + tol)[0]
    if bad.size:
        j = bad[0]
        return (f"target velocity of J{j + 1} = {target.v[j]:.4g} rad/s exceeds "
                f"v_max = {limits.v_max[j]:.4g} rad/s")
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


_PLANNERS: weakref.WeakSet = weakref.WeakSet()


@atexit.register
def _release_ruckig_objects() -> None:
    """Free ruckig objects before interpreter exit (Drake keeps Python systems alive
    until then, and nanobind would otherwise print leak warnings)."""
    for planner in list(_PLANNERS):
        planner._cache.clear()
        planner._otg = None


class OtgPlanner:
    """ruckig wrapper: ``step(state, target) -> state`` at a fixed cycle ``dt``."""

    def __init__(self, limits: MotionLimits, dt: float = 0.002, cache_size: int = 16):
        if not dt > 0:
            raise ValueError("OTG cycle time dt [s] must be > 0")
        self.limits = limits
        self.dt = float(dt)
        self._otg = Ruckig(N, self.dt)
        self._cache: OrderedDict[bytes, tuple[Trajectory, Result]] = OrderedDict()
        self._cache_size = cache_size
        _PLANNERS.add(self)

    def _hand_limits(self, exc: ExcitationParams | None):
        v, a, j = self.limits.v_max.copy(), self.limits.a_max.copy(), self.limits.j_max.copy()
        if exc is not None:
            b = excitation_bounds(exc)
            v[_HAND] -= b[1]
            a[_HAND] -= b[2]
            j[_HAND] -= b[3]
        return v, a, j

    def plan(self, origin: np.ndarray, target: JointTarget) -> tuple[Trajectory, Result]:
        """The (memoised) ruckig trajectory from ``origin`` (p, v, a) to ``target``."""
        exc = target.excitation
        key = (origin.tobytes() + target.q.tobytes() + target.v.tobytes()
               + target.mode.value.encode() + repr(exc).encode() + bytes([target.straight]))
        hit = self._cache.get(key)
        if hit is not None:
            self._cache.move_to_end(key)
            return hit
        v, a, j = self._hand_limits(exc)
        inp = InputParameter(N)
        inp.current_position = origin[:N]
        inp.current_velocity = origin[N:2 * N]
        inp.current_acceleration = origin[2 * N:]
        inp.target_position = target.q
        inp.target_velocity = target.v
        inp.target_acceleration = np.zeros(N)
        inp.max_velocity = v
        inp.max_acceleration = a
        inp.max_jerk = j
        if target.mode is TargetMode.VELOCITY:
            inp.control_interface = ControlInterface.Velocity
        if target.straight:
            inp.synchronization = Synchronization.Phase  # falls back to Time if impossible
        if exc is not None:
            # stretch the transfer: at least lengthen x the time-optimal one (paper: ~+20 %)
            fastest, _ = self.plan(origin, replace(target, excitation=None))
            inp.minimum_duration = max(exc.lengthen * fastest.duration, exc.min_duration)
        traj = Trajectory(N)
        result = self._otg.calculate(inp, traj)
        self._cache[key] = (traj, result)
        if len(self._cache) > self._cache_size:
            self._cache.popitem(last=False)
        return traj, result

    def _check_plan(self, traj: Trajectory, result: Result, target: JointTarget) -> str:
        if result not in (Result.Working, Result.Finished):
            return f"ruckig could not plan the trajectory ({result.name})"
        ext = traj.position_extrema
        lo = np.array([b.min for b in ext])
        hi = np.array([b.max for b in ext])
        if target.excitation is not None:
            A = np.asarray(target.excitation.amplitude)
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
        traj, _ = self.plan(origin, target)
        t = k * self.dt
        p, v, a = (np.array(x) for x in traj.at_time(t))
        if target.excitation is not None and T_end > 0:
            s = excitation_offset(target.excitation, t, T_end)
            p[_HAND] += s[0]
            v[_HAND] += s[1]
            a[_HAND] += s[2]
        return p, v, a, traj.duration

    def _accept(self, state: OtgState, target: JointTarget, status=OtgStatus.MOVING,
                message: str = "") -> OtgState | str:
        origin = np.concatenate([state.p, state.v, state.a])
        traj, result = self.plan(origin, target)
        err = self._check_plan(traj, result, target)
        if err:
            return err
        T_end = traj.duration if target.excitation is not None else 0.0
        return replace(state, origin=origin, target=target, k=0, T_end=T_end,
                       duration=traj.duration, seq_accepted=target.seq, status=status,
                       message=message)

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
        # a velocity target (or a position target passed with a velocity) keeps moving at
        # its end: check every cycle that braking from the next sample stays within limits
        moving_on = bool(np.any(state.target.v != 0))
        if _guard and moving_on and not self._can_stop(p, v, a):
            stop = JointTarget.velocity(np.zeros(N), state.seq_accepted)
            braking = self._accept(state, stop, OtgStatus.LIMIT_STOP,
                                   f"target seq {state.seq_accepted}: braked before a joint limit")
            if not isinstance(braking, str):
                return self.step(replace(braking, seq_seen=state.seq_seen), None, _guard=False)
        t = k * self.dt
        done = bool(t >= duration - 1e-12 and t >= state.T_end)
        status = state.status
        if status is not OtgStatus.LIMIT_STOP:
            status = OtgStatus.REACHED if done else OtgStatus.MOVING
        return replace(state, p=p, v=v, a=a, k=k, status=status, reached=done)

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
        traj = Trajectory(N)
        result = self._otg.calculate(inp, traj)
        return not self._check_plan(traj, result, stop)
