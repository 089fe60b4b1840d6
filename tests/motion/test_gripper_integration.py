"""GripperDriver with the robot developer's PneumaticGripper and the plant's jaws."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from models.specs import GRIPPER
from systems.motion.gripper_driver import GripperState
from systems.motion.tracking_rig import PAYLOAD_WIDTH, build_tracking_rig, init_rig_context

Q0 = np.array([0.0, 0.4, 1.6, 0.0, 1.1, 0.0])


def _states(rig, ctx, sim, t_end):
    states = []
    driver_ctx = rig.driver.GetMyContextFromRoot(ctx)
    while sim.get_context().get_time() < t_end - 1e-9:
        sim.AdvanceTo(sim.get_context().get_time() + 0.01)
        states.append(rig.driver.gripper_state_port.Eval(driver_ctx))
    return states, rig.driver.jaw_opening_port.Eval(driver_ctx)[0]


def test_holding_a_part_is_closed_on_object_and_opening_releases_it():
    rig = build_tracking_rig(0.4, None, Q0)
    ctx = init_rig_context(rig, Q0, close=True)
    sim = Simulator(rig.diagram, ctx)
    states, opening = _states(rig, ctx, sim, 0.2)
    assert states[-1] is GripperState.CLOSED_ON_OBJECT
    # the compliant jaw pads yield under 60 N: the opening is a little below the width
    assert PAYLOAD_WIDTH - 2e-3 < opening <= PAYLOAD_WIDTH
    rig.diagram.GetInputPort("gripper_command").FixValue(ctx, [0.0])
    states, opening = _states(rig, ctx, sim, 0.6)
    assert states[0] is GripperState.OPENING and states[-1] is GripperState.OPEN
    assert opening == pytest.approx(GRIPPER.opening_max, abs=1e-3)


def test_closing_on_nothing_ends_closed_empty():
    rig = build_tracking_rig(0.0, None, Q0)
    ctx = init_rig_context(rig, Q0, close=False)
    sim = Simulator(rig.diagram, ctx)
    states, _ = _states(rig, ctx, sim, 0.1)
    assert states[-1] is GripperState.OPEN
    rig.diagram.GetInputPort("gripper_command").FixValue(ctx, [1.0])
    states, opening = _states(rig, ctx, sim, 0.5)
    assert GripperState.CLOSING in states and states[-1] is GripperState.CLOSED_EMPTY
    assert opening == pytest.approx(GRIPPER.opening_min, abs=1e-3)
