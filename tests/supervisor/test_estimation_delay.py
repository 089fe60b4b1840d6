"""The estimation starts ``estimation_delay`` after the transfer start (known mode), and the
estimator calibrates while the gripper is empty: CycleLogic against the fake cell of
test_logic (an ideal OTG reaching every target MOVE_TIME after it was sent)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from models.fixtures.feeder import X_WO_feeder
from models.specs import LAYOUT
from systems.supervisor.cell_supervisor import estimator_mode
from systems.supervisor.logic import CycleLogic, Targets
from systems.supervisor.state import (
    EndReason,
    Phase,
    SupervisorConfig,
    SupervisorConfigError,
    SupervisorState,
)
from tests.supervisor.test_logic import DT, MOVE_TIME, FakeCell, FakeTruth

CALIBRATE, ESTIMATE, IDLE = 1.0, 2.0, 0.0


def _run_known(cfg: SupervisorConfig, t_end: float = 6.0):
    """Steps until the first transfer has ended; [(t, state after the step)]."""
    x, y = LAYOUT.drop_bin_center_xy
    logic = CycleLogic(cfg, Targets(X_WO_feeder().GetAsMatrix4(), np.array([x, y, 0.13])))
    s, truth, cell, t = SupervisorState(), FakeTruth(), FakeCell(), 0.0
    trace, transferred = [], False
    while t < t_end and s.end is EndReason.RUNNING:
        s = logic.step(s, cell.inputs(t, s, truth))
        trace.append((t, s))
        if s.phase is Phase.TRANSFER:
            transferred = True
        elif transferred:
            break
        t += DT
    return trace


@pytest.fixture(scope="module")
def default_trace():
    return _run_known(SupervisorConfig(mode="known", grasp="outer"))


def _transfer(trace):
    steps = [(t, s) for t, s in trace if s.phase is Phase.TRANSFER]
    assert steps, "the fake cell never reached the transfer"
    return steps


@pytest.mark.parametrize("delay", [0.0, 0.08, 0.2])
def test_estimation_starts_the_delay_after_the_transfer_start(delay):
    trace = _run_known(SupervisorConfig(mode="known", grasp="outer", estimation_delay=delay))
    tr = _transfer(trace)
    t0 = tr[0][1].transfer_t0
    assert t0 == pytest.approx(tr[0][0])  # the transfer started at its first step
    active = [t for t, s in tr if s.estimation_active]
    assert active, "the estimation never started"
    # the first step at which t - t0 >= delay (the logic runs every DT; delay 0: next step)
    expected = t0 + max(DT, math.ceil(delay / DT - 1e-6) * DT)
    assert active[0] == pytest.approx(expected, abs=1e-9)
    for t, s in tr:
        if t < expected - 1e-9:
            assert not s.estimation_active and estimator_mode(s) == IDLE
            assert s.estimation_pending
    # then on, without a break, until the estimation trajectory ends (no switch in this
    # fake cell: the transfer's one target is reached MOVE_TIME after it was sent)
    n = len(active)
    assert active == pytest.approx([expected + i * DT for i in range(n)], abs=1e-9)
    assert all(estimator_mode(s) == ESTIMATE for t, s in tr if s.estimation_active)
    assert active[-1] - t0 == pytest.approx(MOVE_TIME, abs=2.5 * DT)


def test_a_delay_longer_than_the_transfer_never_starts_the_estimation():
    trace = _run_known(SupervisorConfig(mode="known", grasp="outer",
                                        estimation_delay=MOVE_TIME + 0.1))
    tr = _transfer(trace)
    assert not any(s.estimation_active for _, s in tr)
    t_end, after = trace[-1]
    assert after.phase is not Phase.TRANSFER
    assert not after.estimation_pending and not after.estimation_active
    assert after.cycle.failure == "no_estimate"


def test_estimator_calibrates_while_the_gripper_is_empty(default_trace):
    seen = set()
    for _, s in default_trace:
        seen.add(s.phase)
        mode = estimator_mode(s)
        if s.phase in (Phase.START, Phase.CALIBRATE, Phase.WAIT_PLAN, Phase.STANDBY,
                       Phase.APPROACH):
            assert mode == CALIBRATE, s.phase
        elif s.phase in (Phase.GRASP, Phase.DEPART):
            assert mode == IDLE, s.phase
    # (the first image is ready when the calibration ends: no wait, no standby)
    assert {Phase.START, Phase.CALIBRATE, Phase.APPROACH, Phase.GRASP, Phase.DEPART,
            Phase.TRANSFER} <= seen


@pytest.mark.parametrize("phase,expected", [
    (Phase.START, CALIBRATE), (Phase.CALIBRATE, CALIBRATE), (Phase.WAIT_PLAN, CALIBRATE),
    (Phase.STANDBY, CALIBRATE),
    (Phase.APPROACH, CALIBRATE),
    (Phase.GRASP, IDLE), (Phase.DEPART, IDLE), (Phase.TRANSFER, IDLE), (Phase.PLACE, IDLE),
    (Phase.RELEASE, IDLE), (Phase.RETREAT, IDLE), (Phase.ABORT, IDLE),
])
def test_estimator_mode_per_phase(phase, expected):
    assert estimator_mode(SupervisorState(phase=phase)) == expected
    # an active estimation wins whatever the phase says
    assert estimator_mode(SupervisorState(phase=phase, estimation_active=True)) == ESTIMATE


@pytest.mark.parametrize("value", [-0.01, 3.0, 4.0, "0.1"])
def test_config_rejects_a_bad_estimation_delay(value):
    with pytest.raises(SupervisorConfigError, match="estimation_delay"):
        SupervisorConfig(estimation_delay=value)  # the default estimation_timeout is 3 s
    SupervisorConfig(estimation_delay=0.0)
    SupervisorConfig(estimation_delay=2.9)
    with pytest.raises(SupervisorConfigError, match="estimation_delay"):
        SupervisorConfig(estimation_delay=1.0, estimation_timeout=1.0)
