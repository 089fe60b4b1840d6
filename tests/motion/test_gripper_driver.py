"""Gripper driver: classification rule and the LeafSystem on synthetic jaw signals."""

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
LO, HI = GRIPPER.opening_min, GRIPPER.opening_max


@pytest.mark.parametrize(
    "close, opening, rate, t_cmd, expected",
    [
        (True, 0.04, -0.5, 1.0, GripperState.CLOSING),
        (True, LO, 0.0, 1.0, GripperState.CLOSED_EMPTY),
        (True, 0.03, 0.0, 1.0, GripperState.CLOSED_ON_OBJECT),
        (True, HI, 0.0, 0.001, GripperState.CLOSING),  # just commanded, not moving yet
        (False, 0.03, 0.6, 1.0, GripperState.OPENING),
        (False, HI, 0.0, 1.0, GripperState.OPEN),
        (False, 0.014, 0.0, 1.0, GripperState.OPEN_ON_OBJECT),
        (False, LO, 0.0, 0.001, GripperState.OPENING),
    ],
)
def test_classification_rule(close, opening, rate, t_cmd, expected):
    assert classify_gripper(close, opening, rate, t_cmd, P) is expected


def _jaw(opening, rate):
    return np.array([opening / 2, opening / 2, rate / 2, rate / 2])


def _synthetic_grasp(object_width):
    """A first-order-lag jaw (time constant = the spec's stroke time) that stops at the
    object; returns the driver's state sequence after a close command at t = 0.1 s."""
    driver = GripperDriver()
    ctx = driver.CreateDefaultContext()
    sim = Simulator(driver, ctx)
    dt, opening, states = 0.002, HI, []
    for k in range(300):
        t = k * dt
        cmd = 1.0 if t >= 0.1 else 0.0
        driver.command_port.FixValue(ctx, [cmd])
        target = LO if driver.valve_command_port.Eval(ctx)[0] > 0.5 else HI
        rate = (target - opening) / GRIPPER.stroke_time
        new = opening + rate * dt
        if new < object_width:
            new, rate = object_width, 0.0
        opening = new
        driver.jaw_state_port.FixValue(ctx, _jaw(opening, rate))
        sim.AdvanceTo(t + dt)
        states.append(driver.gripper_state_port.Eval(ctx))
    return states, driver, ctx


def test_close_on_object_sequence():
    states, driver, ctx = _synthetic_grasp(0.03)
    assert states[0] is GripperState.OPEN
    assert GripperState.CLOSING in states
    assert states[-1] is GripperState.CLOSED_ON_OBJECT
    i_close = states.index(GripperState.CLOSING)
    assert all(s is GripperState.OPEN for s in states[:i_close])
    assert driver.jaw_opening_port.Eval(ctx)[0] == pytest.approx(0.03)
    assert driver.valve_command_port.Eval(ctx)[0] == 1.0


def test_close_on_nothing_ends_closed_empty():
    states, *_ = _synthetic_grasp(0.0)
    assert states[-1] is GripperState.CLOSED_EMPTY


def test_command_change_is_latched_in_the_context_and_resets():
    driver = GripperDriver()
    ctx = driver.CreateDefaultContext()
    driver.command_port.FixValue(ctx, [1.0])
    driver.jaw_state_port.FixValue(ctx, _jaw(HI, 0.0))
    sim = Simulator(driver, ctx)
    sim.AdvanceTo(0.004)
    assert driver.valve_command_port.Eval(ctx)[0] == 1.0
    assert driver.gripper_state_port.Eval(ctx) is GripperState.CLOSING  # settle window
    fresh = driver.CreateDefaultContext()
    driver.jaw_state_port.FixValue(fresh, _jaw(HI, 0.0))
    assert driver.valve_command_port.Eval(fresh)[0] == 0.0
    assert driver.gripper_state_port.Eval(fresh) is GripperState.OPEN


def test_config_errors():
    with pytest.raises(GripperDriverConfigError, match="period"):
        GripperDriver(period=0.0)
    with pytest.raises(GripperDriverConfigError, match="rate_tol"):
        GripperDriverParams(rate_tol=-1.0)
