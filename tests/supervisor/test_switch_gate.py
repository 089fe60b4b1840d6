"""The switch's timing rules in known mode: the floor ``min_switch_time`` and the
consistency gate ``max_fit_chi2`` (the switch waits while the inner grasp's model fit
disagrees with the estimate; when the transfer ends first, the part is placed with the
last estimate and the record says so).  CycleLogic against the fake cell of test_logic
(every OTG target reached MOVE_TIME after it was sent), with an estimate that is
consistent and below the J_KL threshold from the start."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from models.fixtures.feeder import X_WO_feeder
from models.specs import LAYOUT
from systems.supervisor.logic import CycleLogic, Targets
from systems.supervisor.state import (
    EndReason,
    EstimateInfo,
    Phase,
    SupervisorConfig,
    SupervisorState,
)
from tests.supervisor.test_logic import DT, MOVE_TIME, FakeCell, FakeTruth

ALWAYS_READY = EstimateInfo(switch=True, J_KL=1.0, consistent=True)


class GatedCell(FakeCell):
    """The fake cell with a switching estimate whose pose fit has chi^2 = chi2(t_rel)."""

    def __init__(self, chi2):
        super().__init__()
        self.chi2 = chi2
        self.asked = []  # (t_rel, chi2) every time the logic read the fit's chi^2

    def inputs(self, t, s, truth):
        inp = super().inputs(t, s, truth)
        t_rel = t - s.transfer_t0 if s.phase is Phase.TRANSFER else math.nan

        def chi2():
            self.asked.append((t_rel, self.chi2(t_rel)))
            return self.chi2(t_rel)

        return replace(inp, estimate=ALWAYS_READY if s.phase is Phase.TRANSFER
                       else EstimateInfo(), X_GO=lambda: np.eye(4), pose_chi2=chi2)


def _cycle_after_transfer(cfg, cell, t_end: float = 6.0):
    """Steps until the first transfer has ended: (its cycle record, the transfer states)."""
    x, y = LAYOUT.drop_bin_center_xy
    logic = CycleLogic(cfg, Targets(X_WO_feeder().GetAsMatrix4(), np.array([x, y, 0.13])))
    s, truth, t, tr = SupervisorState(), FakeTruth(), 0.0, []
    while t < t_end and s.end is EndReason.RUNNING:
        s = logic.step(s, cell.inputs(t, s, truth))
        if s.phase is Phase.TRANSFER:
            tr.append(s)
        elif tr:
            break
        t += DT
    assert tr, "the fake cell never reached the transfer"
    return s.cycle, tr


def _cfg(**kw):
    return SupervisorConfig(mode="known", grasp="outer", **kw)


@pytest.mark.parametrize("floor", [0.1, 0.2])
def test_without_the_gate_the_switch_comes_at_the_floor(floor):
    cell = GatedCell(lambda t: 1e6)  # a terrible fit: ignored without a gate
    cycle, _ = _cycle_after_transfer(_cfg(min_switch_time=floor), cell)
    assert cycle.estimate_gate == "passed"
    assert cycle.switch_time_s == pytest.approx(floor, abs=1.5 * DT)
    assert not cell.asked or all(math.isnan(t) or t >= floor - DT for t, _ in cell.asked)


def test_the_gate_waits_for_a_consistent_fit():
    cell = GatedCell(lambda t: 100.0 if t < 0.2 else 10.0)
    cycle, _ = _cycle_after_transfer(_cfg(min_switch_time=0.1, max_fit_chi2=30.0), cell)
    assert cycle.estimate_gate == "passed"
    assert cycle.switch_time_s == pytest.approx(0.2, abs=1.5 * DT)
    assert cycle.fit_chi2 == 10.0  # the logged chi^2 is the one the switch took
    rejected = [c for t, c in cell.asked if t < 0.2]
    assert rejected and all(c > 30.0 for c in rejected)  # asked while waiting


def test_a_transfer_that_ends_without_a_consistent_fit_says_so():
    cell = GatedCell(lambda t: 100.0)
    cycle, tr = _cycle_after_transfer(_cfg(min_switch_time=0.1, max_fit_chi2=30.0), cell)
    assert math.isnan(cycle.switch_time_s)  # never switched
    assert cycle.estimate_gate == "transfer_end"
    assert cycle.failure != "no_estimate"  # placed with the last estimate, counted
    assert cycle.fit_chi2 == 100.0
    # the gate was asked until the transfer's end
    assert max(t for t, _ in cell.asked if not math.isnan(t)) == pytest.approx(MOVE_TIME,
                                                                              abs=3 * DT)


def test_config_defaults_keep_the_gate_and_the_trace_off():
    cfg = SupervisorConfig()
    assert cfg.max_fit_chi2 == math.inf or cfg.max_fit_chi2 > 0.0
    assert cfg.angle_trace_period == 0.0
