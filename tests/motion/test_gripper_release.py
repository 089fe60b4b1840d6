"""The gripper driver waits for the jaws to let go: ``opening_at_command``.

A pneumatic jaw pressed against a bore's wall (inner grasp) stays where it is for a while
after the valve switches: still jaws right after a command are not yet "settled" until they
have left the opening they had at the command (by more than ``opening_tol``), or reached the
commanded end of the stroke, or ``start_timeout`` passed.
"""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from models.specs import GRIPPER
from systems.motion.gripper_driver import (
    GripperDriver,
    GripperDriverConfigError,
    GripperDriverParams,
    GripperState,
    classify_gripper,
)

P = GripperDriverParams()
O_MIN, O_MAX = GRIPPER.opening_min, GRIPPER.opening_max
O_BORE = 0.5 * (O_MIN + O_MAX)  # jaws against a wall somewhere mid-stroke [m]
# times after the command: past the settle time, and either side of the start timeout
T_EARLY = 0.5 * (P.settle_time + P.start_timeout)
T_LATE = P.start_timeout + 0.01


def _cls(close, opening, t, o0, rate=0.0):
    return classify_gripper(close, opening, rate, t, P, GRIPPER, opening_at_command=o0)


def test_parameters_are_consistent_with_the_cases():
    assert P.settle_time < T_EARLY < P.start_timeout < T_LATE
    assert O_MIN + 3 * P.opening_tol < O_BORE < O_MAX - 3 * P.opening_tol


@pytest.mark.parametrize("close,moving,stalled", [
    (True, GripperState.CLOSING, GripperState.CLOSED_ON_OBJECT),
    (False, GripperState.OPENING, GripperState.OPEN_ON_OBJECT),
])
def test_pressed_jaws_are_moving_until_the_start_timeout(close, moving, stalled):
    # the jaws have not left the wall yet: unchanged opening, no rate
    assert _cls(close, O_BORE, T_EARLY, O_BORE) is moving
    assert _cls(close, O_BORE, P.start_timeout - 1e-6, O_BORE) is moving
    # less than opening_tol away is still "not left"
    assert _cls(close, O_BORE + (-0.5 if close else 0.5) * P.opening_tol, T_EARLY,
                O_BORE) is moving
    # they never let go: after the timeout the jaws are stalled on the object
    assert _cls(close, O_BORE, T_LATE, O_BORE) is stalled
    # without a latched opening (commanded long ago / unknown): settled at once
    assert _cls(close, O_BORE, T_EARLY, None) is stalled
    assert _cls(close, O_BORE, T_EARLY, np.nan) is stalled


def test_jaws_that_moved_and_stalled_at_the_end_are_settled_before_the_timeout():
    # release of an inner grasp: closed on nothing at the minimum
    assert _cls(True, O_MIN, T_EARLY, O_BORE) is GripperState.CLOSED_EMPTY
    # release of an outer grasp: open at the maximum
    assert _cls(False, O_MAX, T_EARLY, O_BORE) is GripperState.OPEN
    # moved by more than opening_tol and stalled elsewhere: on an object
    d = 2.0 * P.opening_tol
    assert _cls(True, O_BORE - d, T_EARLY, O_BORE) is GripperState.CLOSED_ON_OBJECT
    assert _cls(False, O_BORE + d, T_EARLY, O_BORE) is GripperState.OPEN_ON_OBJECT
    # a rate above rate_tol is moving whatever the opening
    assert _cls(True, O_BORE - d, T_EARLY, O_BORE, rate=-2 * P.rate_tol) is GripperState.CLOSING


@pytest.mark.parametrize("close,end,moving,settled", [
    (True, O_MIN, GripperState.CLOSING, GripperState.CLOSED_EMPTY),
    (False, O_MAX, GripperState.OPENING, GripperState.OPEN),
])
def test_already_at_the_commanded_end_settles_after_the_settle_time(close, end, moving,
                                                                    settled):
    assert _cls(close, end, 0.5 * P.settle_time, end) is moving
    assert _cls(close, end, P.settle_time + 1e-6, end) is settled


def _driver_rig(opening, close_initially=False):
    drv = GripperDriver(closed_initially=close_initially)
    ctx = drv.CreateDefaultContext()
    drv.jaw_state_port.FixValue(ctx, [0.5 * opening, 0.5 * opening, 0.0, 0.0])
    drv.command_port.FixValue(ctx, [float(close_initially)])
    sim = Simulator(drv, ctx)
    return drv, ctx, sim


def _state(drv, ctx):
    return drv.gripper_state_port.Eval(ctx)


def test_driver_latches_the_opening_at_the_command_change():
    """Inner grasp held (valve open, jaws against the bore at O_BORE), then released."""
    drv, ctx, sim = _driver_rig(O_BORE)
    sim.AdvanceTo(0.1)
    assert _state(drv, ctx) is GripperState.OPEN_ON_OBJECT
    drv.command_port.FixValue(ctx, [1.0])  # release: close
    t_cmd = ctx.get_time()
    sim.AdvanceTo(t_cmd + T_EARLY)
    assert drv.valve_command_port.Eval(ctx)[0] == 1.0
    assert _state(drv, ctx) is GripperState.CLOSING  # pressed: not let go yet
    # the latched value is the opening at the command (not a later one)
    drv.jaw_state_port.FixValue(ctx, [0.5 * O_BORE - 0.25 * P.opening_tol] * 2 + [0.0, 0.0])
    assert _state(drv, ctx) is GripperState.CLOSING  # 0.5 opening_tol from it
    drv.jaw_state_port.FixValue(ctx, [0.5 * O_BORE - P.opening_tol] * 2 + [0.0, 0.0])
    assert _state(drv, ctx) is GripperState.CLOSED_ON_OBJECT  # 2 opening_tol from it
    drv.jaw_state_port.FixValue(ctx, [0.5 * O_MIN, 0.5 * O_MIN, 0.0, 0.0])
    sim.AdvanceTo(ctx.get_time() + 0.01)  # (the command is unchanged: no new latch)
    assert _state(drv, ctx) is GripperState.CLOSED_EMPTY
    # jaws that never leave the wall: settled on the object after start_timeout
    drv.jaw_state_port.FixValue(ctx, [0.5 * O_BORE, 0.5 * O_BORE, 0.0, 0.0])
    assert _state(drv, ctx) is GripperState.CLOSING
    sim.AdvanceTo(t_cmd + P.start_timeout + 0.01)
    assert _state(drv, ctx) is GripperState.CLOSED_ON_OBJECT


def test_driver_latches_again_at_the_next_change_and_set_command_clears_it():
    drv, ctx, sim = _driver_rig(O_MIN, close_initially=True)
    sim.AdvanceTo(0.1)
    assert _state(drv, ctx) is GripperState.CLOSED_EMPTY
    # open with the jaws at the minimum: they must leave it
    drv.command_port.FixValue(ctx, [0.0])
    t_cmd = ctx.get_time()
    sim.AdvanceTo(t_cmd + T_EARLY)
    assert _state(drv, ctx) is GripperState.OPENING
    # they opened into a bore's wall: settled there before the timeout
    drv.jaw_state_port.FixValue(ctx, [0.5 * O_BORE, 0.5 * O_BORE, 0.0, 0.0])
    assert _state(drv, ctx) is GripperState.OPEN_ON_OBJECT
    # now close while pressed at O_BORE: the new latch is O_BORE, not O_MIN
    drv.command_port.FixValue(ctx, [1.0])
    t_cmd = ctx.get_time()
    sim.AdvanceTo(t_cmd + T_EARLY)
    assert _state(drv, ctx) is GripperState.CLOSING
    # set_command: as if commanded long ago, nothing latched: settled at once
    drv.set_command(ctx, True)
    assert _state(drv, ctx) is GripperState.CLOSED_ON_OBJECT


@pytest.mark.parametrize("value", [0.0, -0.1])
def test_params_reject_a_non_positive_start_timeout(value):
    with pytest.raises(GripperDriverConfigError, match="start_timeout"):
        GripperDriverParams(start_timeout=value)
