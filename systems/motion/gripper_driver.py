"""Gripper driver: open/close commands to the pneumatic valve, and the gripper's state.

``classify_gripper`` is the pure rule: with the valve closing, moving jaws are CLOSING,
stalled jaws are CLOSED_EMPTY at the minimum opening and CLOSED_ON_OBJECT elsewhere; with
the valve opening, moving jaws are OPENING, stalled jaws are OPEN at the maximum opening
and OPEN_ON_OBJECT elsewhere (an inner grasp: jaws opened against a bore's wall).  Right
after a command change the jaws have not started yet, so for ``settle_time`` the state is
CLOSING/OPENING regardless of the rate, and until the jaws have moved by
``opening_tol`` from where they were at the command (or reached the commanded end of the
stroke, or ``start_timeout`` passed): a pneumatic jaw pressed against a bore's wall takes
~0.1 s to let go after the valve switches, and a still jaw then is not yet "settled".
"""

import enum
from dataclasses import dataclass

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem

from models.specs import GRIPPER, GripperSpec


class GripperState(enum.Enum):
    OPENING = "opening"
    CLOSING = "closing"
    OPEN = "open"
    CLOSED_ON_OBJECT = "closed_on_object"
    CLOSED_EMPTY = "closed_empty"
    OPEN_ON_OBJECT = "open_on_object"  # inner grasp: opened against an object


class GripperDriverConfigError(ValueError):
    """A GripperDriver parameter has the wrong sign or size."""


@dataclass
class GripperDriverParams:
    """Classification tolerances (YAML-loadable with ``yaml_load_typed``)."""

    rate_tol: float = 0.005  # |d opening / dt| below this counts as stalled [m/s]
    opening_tol: float = 0.001  # distance to the stroke ends that counts as "at the end" [m]
    settle_time: float = 0.02  # after a command change the jaws count as moving [s]
    # until they have moved (or reached the commanded end), at most this long [s]
    start_timeout: float = 0.3

    def __post_init__(self):
        self.validate()

    def validate(self) -> None:
        for name in ("rate_tol", "opening_tol", "settle_time", "start_timeout"):
            if not getattr(self, name) > 0:
                raise GripperDriverConfigError(f"GripperDriverParams.{name} must be > 0")


_DEFAULT_PARAMS = GripperDriverParams()


def classify_gripper(close: bool, opening: float, rate: float, time_since_command: float,
                     params: GripperDriverParams | None = None,
                     spec: GripperSpec = GRIPPER,
                     opening_at_command: float | None = None) -> GripperState:
    """The gripper state from the valve command, jaw opening [m] and its rate [m/s]
    (``opening_at_command`` [m]: where the jaws were when the command changed)."""
    params = _DEFAULT_PARAMS if params is None else params
    moving = abs(rate) > params.rate_tol or time_since_command < params.settle_time
    if not moving and opening_at_command is not None and np.isfinite(opening_at_command) \
            and time_since_command < params.start_timeout:
        at_end = (opening <= spec.opening_min + params.opening_tol if close
                  else opening >= spec.opening_max - params.opening_tol)
        moving = not at_end and abs(opening - opening_at_command) < params.opening_tol
    if close:
        if moving:
            return GripperState.CLOSING
        if opening <= spec.opening_min + params.opening_tol:
            return GripperState.CLOSED_EMPTY
        return GripperState.CLOSED_ON_OBJECT
    if moving:
        return GripperState.OPENING
    if opening >= spec.opening_max - params.opening_tol:
        return GripperState.OPEN
    return GripperState.OPEN_ON_OBJECT


class GripperDriver(LeafSystem):
    """Latches the open/close command for the valve and reports the gripper state.

    .. pydrake_system::

        name: GripperDriver
        input_ports:
        - command
        - jaw_state
        output_ports:
        - valve_command
        - jaw_opening
        - gripper_state

    ``command`` (1): 1 = close, 0 = open (thresholded at 0.5).  ``jaw_state`` (4): the
    gripper model instance's state [q_left, q_right, v_left, v_right] (each jaw's
    translation is half the opening).  ``valve_command`` (1): the latched command for the
    ``PneumaticGripper`` (close = 1).  ``jaw_opening`` (1) [m], ``gripper_state``
    (AbstractValue of ``GripperState``).

    Args:
        period: update period [s] (the cell's 2 ms cycle).
        params: classification tolerances.
        spec: the gripper's stroke limits.
        closed_initially: initial valve state.
    """

    def __init__(self, period: float = 0.002, params: GripperDriverParams | None = None,
                 spec: GripperSpec = GRIPPER, closed_initially: bool = False):
        super().__init__()
        if not period > 0:
            raise GripperDriverConfigError("GripperDriver period [s] must be > 0")
        self._params = GripperDriverParams() if params is None else params
        self._params.validate()
        self._spec = spec
        # discrete state: [latched command (0/1), time of the last change [s]]
        self._cmd_index = self.DeclareDiscreteState(np.array([float(closed_initially)]))
        self._t_index = self.DeclareDiscreteState(np.array([-np.inf]))
        self._o_index = self.DeclareDiscreteState(np.array([np.nan]))  # opening at command
        self.command_port = self.DeclareVectorInputPort("command", 1)
        self.jaw_state_port = self.DeclareVectorInputPort("jaw_state", 4)
        self.valve_command_port = self.DeclareStateOutputPort("valve_command", self._cmd_index)
        self.jaw_opening_port = self.DeclareVectorOutputPort(
            "jaw_opening", 1, self._calc_opening)
        self.gripper_state_port = self.DeclareAbstractOutputPort(
            "gripper_state", lambda: AbstractValue.Make(GripperState.OPEN), self._calc_state)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)

    def set_command(self, context, close: bool) -> None:
        """Latch ``close`` in ``context`` as if it had been commanded long ago."""
        context.get_mutable_discrete_state(self._cmd_index).SetAtIndex(0, float(close))
        context.get_mutable_discrete_state(self._t_index).SetAtIndex(0, -np.inf)
        context.get_mutable_discrete_state(self._o_index).SetAtIndex(0, np.nan)

    def _update(self, context, discrete_state):
        if not self.command_port.HasValue(context):
            return
        cmd = 1.0 if self.command_port.Eval(context)[0] > 0.5 else 0.0
        if cmd != context.get_discrete_state(self._cmd_index).get_value()[0]:
            discrete_state.get_mutable_vector(self._cmd_index).SetAtIndex(0, cmd)
            discrete_state.get_mutable_vector(self._t_index).SetAtIndex(0, context.get_time())
            x = self.jaw_state_port.Eval(context)
            discrete_state.get_mutable_vector(self._o_index).SetAtIndex(0, x[0] + x[1])

    def _calc_opening(self, context, output: BasicVector):
        x = self.jaw_state_port.Eval(context)
        output.SetAtIndex(0, x[0] + x[1])

    def _calc_state(self, context, output):
        x = self.jaw_state_port.Eval(context)
        close = context.get_discrete_state(self._cmd_index).get_value()[0] > 0.5
        dt = context.get_time() - context.get_discrete_state(self._t_index).get_value()[0]
        o0 = context.get_discrete_state(self._o_index).get_value()[0]
        output.set_value(classify_gripper(close, x[0] + x[1], x[2] + x[3], dt,
                                          self._params, self._spec, opening_at_command=o0))
