"""The top of the place descent is logged (known mode): how far the part turned in the jaws
since the estimate (the transfer's share of ``grasp_drift_deg``) and where it hangs against
its target, before the feeder can touch it."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydrake.math import RotationMatrix

from models.fixtures.feeder import X_WO_feeder
from systems.motion.gripper_driver import GripperState
from systems.motion.otg_core import JointTarget, OtgState
from systems.planner.types import BestPose, PlanStatus
from systems.supervisor.logic import CycleLogic, SupervisorInputs, Targets
from systems.supervisor.state import (
    EstimateInfo,
    Phase,
    Step,
    SupervisorConfig,
    SupervisorState,
)

TARGET = X_WO_feeder().GetAsMatrix4()


def _X(yaw_deg: float, p) -> np.ndarray:
    X = np.eye(4)
    X[:3, :3] = RotationMatrix.MakeZRotation(math.radians(yaw_deg)).matrix()
    X[:3, 3] = p
    return X


class Truth:
    def __init__(self, X_GO, X_WO):
        self._X_GO, self._X_WO = X_GO, X_WO

    def part_in_gripper(self):
        return "rod"

    def parts_in_bin(self):
        return 1

    def X_GO(self, part):
        return self._X_GO

    def X_WO(self, part):
        return self._X_WO


def _step_into_place(truth, X_GO_true_est):
    """One step of a transfer whose next queued step is the place descent."""
    logic = CycleLogic(SupervisorConfig(), Targets(TARGET, np.zeros(3)))
    q = np.array(SupervisorConfig().home_q)
    place = Step(Phase.PLACE, target=JointTarget.position(q, 7))
    s = SupervisorState(phase=Phase.TRANSFER, queue=(place,), grasped_part="rod",
                        X_GO_true_est=X_GO_true_est, place_target=TARGET)
    inp = SupervisorInputs(
        t=1.0, q=q, otg=OtgState.hold(q), gripper=GripperState.OPEN_ON_OBJECT,
        kinect_seq=0, plan=BestPose(PlanStatus.NOT_REQUESTED, None, 0, 0.0, 0.0, 0.0),
        estimate=EstimateInfo(), f_S=np.zeros(3), arm_in_view=lambda: True, truth=truth)
    return logic.step(s, inp)


def test_the_drift_and_the_offset_at_the_top_of_the_place_descent_are_logged():
    X_WO = TARGET.copy()  # 60 mm above the seat, 3 / -4 mm off, turned -2 deg
    X_WO[:3, :3] = TARGET[:3, :3] @ _X(-2.0, np.zeros(3))[:3, :3]
    X_WO[:3, 3] += [0.003, -0.004, 0.06]
    s = _step_into_place(Truth(_X(5.0, [0.0, 0.002, 0.01]), X_WO),
                         X_GO_true_est=_X(0.0, [0.0, 0.0, 0.01]))
    assert s.phase is Phase.PLACE
    c = s.cycle
    assert c.transfer_drift_deg == pytest.approx(5.0, abs=1e-9)
    assert c.transfer_drift_mm == pytest.approx(2.0, abs=1e-9)
    assert c.preplace_offset_mm == pytest.approx(5.0, abs=1e-9)  # x-y only: 3-4-5
    assert c.preplace_yaw_error_deg == pytest.approx(2.0, abs=1e-9)
    assert math.isnan(c.grasp_drift_deg)  # that one is logged at the release
    assert {"transfer_drift_deg", "preplace_offset_mm"} <= set(c.to_json())


def test_nothing_is_logged_without_an_estimate():
    s = _step_into_place(Truth(_X(5.0, [0.0, 0.0, 0.01]), TARGET), X_GO_true_est=None)
    assert s.phase is Phase.PLACE and math.isnan(s.cycle.transfer_drift_deg)
    assert math.isnan(s.cycle.preplace_offset_mm)
