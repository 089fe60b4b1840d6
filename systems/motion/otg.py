"""OtgController: the jerk-limited online trajectory generator as a Drake LeafSystem."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from models.specs import RX60
from systems.motion.otg_core import JointTarget, MotionLimits, N, OtgPlanner, OtgState


class OtgConfigError(ValueError):
    """A constructor argument of OtgController has the wrong form."""


class OtgController(LeafSystem):
    """Time-optimal, jerk-limited joint trajectories (ruckig) at a fixed 2 ms cycle.

    .. pydrake_system::

        name: OtgController
        input_ports:
        - target
        output_ports:
        - q_desired
        - v_desired
        - a_desired
        - state_desired
        - target_reached
        - status

    ``target`` (AbstractValue of ``JointTarget``, optional): a new ``seq`` is validated and,
    if accepted, planned from the current sample in the same cycle, so the next sample
    follows it.  Refused targets leave the motion unchanged; ``status`` says why.  A target
    with a ``path`` (``JointTarget.along``) moves along that joint path (a Cartesian straight
    line of G) to its end; a position target with a non-zero velocity is passed through
    with it (reached when passed) and braked to rest if no new target follows within
    ``OtgPlanner.pass_through_grace``.
    ``q_desired``, ``v_desired``, ``a_desired`` (6 each, rad, rad/s, rad/s^2) and
    ``state_desired`` (12: q, v, for the plant's PD actuators) are the sample to be reached
    at the end of the current cycle.  ``target_reached`` (1: 1.0 when the latest target on
the input was accepted and its motion, excitation included, has ended; 0.0 while moving
and after a refused target).  ``status``
    (AbstractValue of ``OtgState``: status, seq_accepted, seq_rejected, message, ...).

    Args:
        limits: joint position/velocity/acceleration/jerk limits (default: RX60 spec).
        dt: cycle time [s] (default 0.002).
        q0: initial configuration [rad] (held until the first target).
    """

    def __init__(self, limits: MotionLimits | None = None, dt: float = 0.002, q0=None):
        super().__init__()
        self._limits = MotionLimits.from_spec(RX60) if limits is None else limits
        if not isinstance(self._limits, MotionLimits):
            raise OtgConfigError("limits must be a MotionLimits")
        if not (isinstance(dt, float | int) and dt > 0):
            raise OtgConfigError("dt [s] must be a positive float")
        q0 = np.zeros(N) if q0 is None else np.asarray(q0, dtype=float)
        if q0.shape != (N,) or not np.all(np.isfinite(q0)):
            raise OtgConfigError(f"q0 must be {N} finite joint angles [rad]")
        if np.any(q0 < self._limits.q_lower) or np.any(q0 > self._limits.q_upper):
            raise OtgConfigError("q0 must lie inside the joint limits")
        self._planner = OtgPlanner(self._limits, float(dt))
        self._dt = float(dt)
        init = OtgState.hold(q0)
        self._state_index = self.DeclareAbstractState(AbstractValue.Make(init))
        self._x_index = self.DeclareDiscreteState(np.concatenate([q0, np.zeros(N)]))
        self._a_index = self.DeclareDiscreteState(np.zeros(N))
        self._q_index = self.DeclareDiscreteState(q0)
        self._v_index = self.DeclareDiscreteState(np.zeros(N))
        self._reached_index = self.DeclareDiscreteState(np.ones(1))
        self._target_port = self.DeclareAbstractInputPort(
            "target", AbstractValue.Make(JointTarget.position(q0, -1)))
        self.q_desired_port = self.DeclareStateOutputPort("q_desired", self._q_index)
        self.v_desired_port = self.DeclareStateOutputPort("v_desired", self._v_index)
        self.a_desired_port = self.DeclareStateOutputPort("a_desired", self._a_index)
        self.state_desired_port = self.DeclareStateOutputPort("state_desired", self._x_index)
        self.target_reached_port = self.DeclareStateOutputPort(
            "target_reached", self._reached_index)
        self.status_port = self.DeclareAbstractOutputPort(
            "status", lambda: AbstractValue.Make(init), self._calc_status,
            prerequisites_of_calc={self.abstract_state_ticket(self._state_index)})
        self.DeclarePeriodicUnrestrictedUpdateEvent(self._dt, 0.0, self._update)

    @property
    def limits(self) -> MotionLimits:
        return self._limits

    @property
    def dt(self) -> float:
        return self._dt

    @property
    def planner(self) -> OtgPlanner:
        return self._planner

    def get_target_input_port(self):
        return self._target_port

    def _calc_status(self, context, output):
        output.set_value(context.get_abstract_state(self._state_index).get_value())

    def _write(self, state, s: OtgState):
        state.get_mutable_abstract_state(self._state_index).set_value(s)
        state.get_mutable_discrete_state(self._x_index).set_value(np.concatenate([s.p, s.v]))
        state.get_mutable_discrete_state(self._q_index).set_value(s.p)
        state.get_mutable_discrete_state(self._v_index).set_value(s.v)
        state.get_mutable_discrete_state(self._a_index).set_value(s.a)
        reached = s.reached and not s.last_target_rejected
        state.get_mutable_discrete_state(self._reached_index).set_value(
            np.array([1.0 if reached else 0.0]))

    def _update(self, context, state):
        s = context.get_abstract_state(self._state_index).get_value()
        target = None
        if self._target_port.HasValue(context):
            target = self._target_port.Eval(context)
            if target.seq < 0:
                target = None
        self._write(state, self._planner.step(s, target))

    def set_position(self, context, q) -> None:
        """Make ``context`` hold still at q [rad] (e.g. the plant's initial configuration)."""
        s = OtgState.hold(np.asarray(q, dtype=float))
        self._write(context.get_mutable_state(), s)

    def get_otg_state(self, context) -> OtgState:
        return context.get_abstract_state(self._state_index).get_value()
