"""PneumaticGripper: binary valve -> force-limited, lagged jaw actuation forces."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from systems.gripper.pneumatic_model import (
    PneumaticParams,
    PneumaticTypeError,
    jaw_force,
    step_reference,
)


class PneumaticGripper(LeafSystem):
    """Pneumatic parallel-jaw gripper actuator (model in ``pneumatic_model``).

    .. pydrake_system::

        name: PneumaticGripper
        input_ports:
        - command
        - jaw_state
        output_ports:
        - jaw_forces
        - opening

    Ports:
        command: (1,) valve command, close = 1, open = 0 (>= 0.5 means close).
        jaw_state: (4,) [x_left, x_right, v_left, v_right], the gripper model instance's
            state output (x = inner-face distance from the centre [m], v [m/s]).
        jaw_forces: (2,) actuation forces [N] along each jaw's opening direction, for the
            gripper instance's actuation input port.
        opening: (1,) measured inner-face distance x_left + x_right [m].

    Discrete state (updated every ``params.time_step``): the reference half-opening
    x_ref [m].  Args: ``params`` (PneumaticParams), ``initially_closed`` (bool).
    """

    def __init__(self, params: PneumaticParams | None = None, initially_closed: bool = False):
        super().__init__()
        if params is None:
            params = PneumaticParams()
        if not isinstance(params, PneumaticParams):
            raise PneumaticTypeError(
                f"params must be a PneumaticParams, got {type(params).__name__}")
        if not isinstance(initially_closed, bool | np.bool_):
            raise PneumaticTypeError(
                f"initially_closed must be a bool, got {initially_closed!r}")
        self._p = params
        x0 = params.x_closed if initially_closed else params.x_open
        self._x_ref = self.DeclareDiscreteState(BasicVector([x0]))
        self._command = self.DeclareVectorInputPort("command", 1)
        self._jaw_state = self.DeclareVectorInputPort("jaw_state", 4)
        self._forces = self.DeclareVectorOutputPort("jaw_forces", 2, self._calc_forces)
        self._opening = self.DeclareVectorOutputPort("opening", 1, self._calc_opening)
        self.DeclarePeriodicDiscreteUpdateEvent(params.time_step, 0.0, self._update)

    @property
    def params(self) -> PneumaticParams:
        return self._p

    def get_command_input_port(self):
        return self._command

    def get_jaw_state_input_port(self):
        return self._jaw_state

    def get_jaw_forces_output_port(self):
        return self._forces

    def get_opening_output_port(self):
        return self._opening

    def set_reference(self, context, half_opening: float) -> None:
        """Set the reference half-opening x_ref [m] in ``context`` (e.g. to match jaws)."""
        context.get_mutable_discrete_state(self._x_ref).SetAtIndex(0, float(half_opening))

    def _close(self, context) -> bool:
        return bool(self._command.Eval(context)[0] >= 0.5)

    def _update(self, context, discrete_state) -> None:
        x_ref = context.get_discrete_state(self._x_ref).GetAtIndex(0)
        discrete_state.get_mutable_vector(self._x_ref).SetAtIndex(
            0, step_reference(self._p, x_ref, self._close(context)))

    def _calc_forces(self, context, output) -> None:
        x_ref = context.get_discrete_state(self._x_ref).GetAtIndex(0)
        close = self._close(context)
        x = self._jaw_state.Eval(context)
        output.SetAtIndex(0, jaw_force(self._p, x_ref, close, x[0]))
        output.SetAtIndex(1, jaw_force(self._p, x_ref, close, x[1]))

    def _calc_opening(self, context, output) -> None:
        x = self._jaw_state.Eval(context)
        output.SetAtIndex(0, x[0] + x[1])
