"""BP: an inner grasp that lifts neighbours hooked into the held rod is aborted at the
depart's end, from the F/T load (SupervisorConfig.known_mass).

Seeds 7 and 23 of the bin-picking campaign (this machine, main at cd844c6) seated no rod:
their first depart lifted 2-3 interlocked rods (F/T load 0.46 / 1.11 kg against the rod's
0.389 kg; two rods hanging 70-118 mm above the floor), the estimate of one rod never became
consistent (no_estimate) and the extra rods fell back across the remaining ones (or out of
the bin), leaving no bore the jaws could enter.  Single rods read 0.39-0.41 kg.
"""

from __future__ import annotations

import numpy as np
import pytest

from models.fixtures.feeder import X_WO_feeder
from models.parts import PART_LIBRARY
from models.specs import LAYOUT
from systems.motion.gripper_driver import GripperState
from systems.supervisor.logic import CycleLogic, SupervisorInputs, Targets, lifted_more_than
from systems.supervisor.state import (
    Phase,
    SupervisorConfig,
    SupervisorConfigError,
    SupervisorState,
)
from tests.supervisor.test_drop_shift import _static_wrench

ROD = PART_LIBRARY["piston_rod"].mass
MARGIN = SupervisorConfig().entangled_load_margin


class _NoParts:
    """Ground truth without parts (the supervisor logs from it only)."""

    def part_positions(self):
        return {}


def _inputs(q, f_S, tau_S, gripper=None):
    return SupervisorInputs(t=1.0, q=q, otg=None, gripper=gripper, kinect_seq=0, plan=None,
                            estimate=None, f_S=f_S, arm_in_view=lambda: False,
                            truth=_NoParts(), tau_S=tau_S)


def _load(q, m):
    rng = np.random.default_rng(1)
    f0, tau0 = rng.normal(size=3), 0.1 * rng.normal(size=3)  # the empty tool's wrench
    from systems.motion.kinematics import fk_gripper

    f, tau = _static_wrench(q, m, fk_gripper(q)[:3, 3] + [0.05, 0.0, -0.01], f0, tau0)
    return np.concatenate([f0, tau0]), f, tau


@pytest.mark.parametrize("m, lifted", [(ROD, False), (1.05 * ROD, False),
                                       ((1.0 + MARGIN) * ROD * 1.01, True), (2 * ROD, True)])
def test_the_load_above_one_rod_is_detected(m, lifted):
    q = np.array(SupervisorConfig().home_q)
    ref, f, tau = _load(q, m)
    assert lifted_more_than(ref, _inputs(q, f, tau), ROD, MARGIN) is lifted
    assert lifted_more_than(None, _inputs(q, f, tau), ROD, MARGIN) is False
    assert lifted_more_than(ref, _inputs(q, f, tau), None, MARGIN) is False


def _depart_end(cfg, m):
    q = np.array(cfg.home_q)
    ref, f, tau = _load(q, m)
    x, y = LAYOUT.drop_bin_center_xy
    logic = CycleLogic(cfg, Targets(X_WO_feeder().GetAsMatrix4(), np.array([x, y, 0.13])))
    s = SupervisorState(phase=Phase.DEPART, wrench_ref=ref)
    return logic._on_queue_empty(s, _inputs(q, f, tau, GripperState.OPEN_ON_OBJECT))


def test_the_supervisor_aborts_a_depart_that_lifted_two_rods():
    s = _depart_end(SupervisorConfig(known_mass=ROD), 2 * ROD)
    assert s.phase is Phase.ABORT and s.cycle.failure == "entangled"
    assert s.queue[1].gripper_close is True  # inner grasp: the jaws close to release it
    # without the known mass (the old code) the two rods are carried on to the feeder
    assert _depart_end(SupervisorConfig(), 2 * ROD).phase is Phase.TRANSFER
    assert _depart_end(SupervisorConfig(known_mass=ROD), ROD).phase is Phase.TRANSFER


def test_the_cell_checks_the_load_and_bad_values_are_typed_errors():
    from diagrams.station import ENTANGLED_CHECK

    assert ENTANGLED_CHECK
    for field, value in (("known_mass", -0.1), ("known_mass", float("nan")),
                         ("entangled_load_margin", -0.01)):
        with pytest.raises(SupervisorConfigError, match=field):
            SupervisorConfig(**{field: value})
