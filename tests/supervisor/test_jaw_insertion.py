"""The supervisor tells the inertial pose how far the jaws went into the hole (issue 7)."""

import math

import numpy as np
import pytest

from models.specs import LAYOUT
from systems.motion.primitives import PrimitiveConfig
from systems.supervisor.logic import CycleLogic, Targets
from systems.supervisor.state import Phase, SupervisorConfig, SupervisorState
from tests.supervisor.test_logic import DT, FakeCell, FakeTruth


def test_the_jaw_insertion_is_the_planned_travel_beyond_the_reference_point():
    x, y = LAYOUT.drop_bin_center_xy
    logic = CycleLogic(SupervisorConfig(mode="unknown", grasp="outer"),
                       Targets(np.eye(4), np.array([x, y, 0.13])))
    s, cell, truth, t = SupervisorState(), FakeCell(), FakeTruth(), 0.0
    assert math.isnan(s.jaw_insertion)  # nothing planned yet: unknown
    while s.phase is not Phase.APPROACH and t < 5.0:
        s = logic.step(s, cell.inputs(t, s, truth))
        t += DT
    assert s.phase is Phase.APPROACH
    # the fake plan: approach_depth 0.02 m, less the clearance the approach keeps
    assert s.jaw_insertion == pytest.approx(0.02 - PrimitiveConfig().depth_clearance)
