"""The drop-bin check looks at the part the gripper carried there: a neighbour that the
depart flung up further than the held part rose (so the depart's test takes it for the
held one) and that fell back into the bin is not the part checked over the drop bin
(unknown objects, session 5, seed 64 attempt 0: counted missed_drop_bin while the held rod
lay in the drop bin)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from models.fixtures.feeder import X_WO_feeder
from models.specs import LAYOUT
from systems.motion.kinematics import fk_gripper
from systems.supervisor.logic import CycleLogic, Targets
from systems.supervisor.state import (
    EndReason,
    EstimateInfo,
    SupervisorConfig,
    SupervisorState,
)
from tests.supervisor.test_logic import DT, FakeCell


class FlungNeighbourTruth:
    """Part A is held 10 mm below G once the jaws close; part B, next to it in the bin,
    rises twice as far as G while G is above the grasp point (flung by the depart) and lies
    back at rest in the bin once G has left."""

    def __init__(self, cell: FakeCell):
        self.cell = cell
        self.p_grasp = None
        self.B0 = None

    def _p_WG(self):
        return fk_gripper(self.cell.q)[:3, 3]

    def part_in_gripper(self):
        return "A"

    def parts_in_bin(self):
        return 2

    def part_positions(self):
        p_WG = self._p_WG()
        if not self.cell.close:
            self.p_grasp = None
            return {"A": p_WG + [0.0, 0.0, -0.3], "B": p_WG + [0.03, 0.0, -0.3]}
        if self.p_grasp is None:  # the jaws just closed on A
            self.p_grasp = p_WG.copy()
            self.B0 = p_WG + [0.03, 0.0, -0.01]
        A = p_WG + [0.0, 0.0, -0.01]
        d = p_WG - self.p_grasp
        near = np.linalg.norm(d[:2]) < 0.05
        B = self.B0 + 2.0 * d if near else self.B0.copy()
        return {"A": A, "B": B}

    def X_GO(self, part):
        return np.eye(4)

    def X_WO(self, part):
        X = np.eye(4)
        X[:3, 3] = self.part_positions()[part]
        return X


def _run(cell, truth, t_end=30.0, mode="unknown"):
    x, y = LAYOUT.drop_bin_center_xy
    logic = CycleLogic(SupervisorConfig(mode=mode, grasp="outer", max_cycles=1),
                       Targets(X_WO_feeder().GetAsMatrix4(), np.array([x, y, 0.13])))
    s, t = SupervisorState(), 0.0
    while t < t_end and s.end is EndReason.RUNNING:
        s = logic.step(s, cell.inputs(t, s, truth))
        t += DT
    return s


def test_the_part_carried_to_the_drop_bin_is_checked_not_a_flung_neighbour():
    cell = FakeCell()
    s = _run(cell, FlungNeighbourTruth(cell))
    rec = s.records[0]
    assert rec.part == "A", rec.part
    assert rec.success and rec.failure == "" and rec.destination == "drop_bin"
    assert s.end is EndReason.CYCLES_DONE


def test_known_mode_without_an_estimate_checks_the_part_it_dropped():
    """Known mode sends a rod whose estimate never became consistent to the drop bin; the
    check there must look at that rod too (session 6's clean-up took the depart snapshot
    only in unknown mode: this machine's benchmark then logged missed_drop_bin for a rod
    lying in the drop bin)."""
    cell = FakeCell()
    s = _run(cell, FlungNeighbourTruth(cell), mode="known")
    rec = s.records[0]
    assert rec.destination == "drop_bin" and rec.part == "A", (rec.destination, rec.part)
    assert not rec.success and rec.failure == "no_estimate", rec.failure


class EstimatingCell(FakeCell):
    """FakeCell whose inertial chain has a consistent estimate at once: known mode places
    into the feeder."""

    def inputs(self, t, s, truth):
        inp = super().inputs(t, s, truth)
        return replace(inp, estimate=EstimateInfo(switch=True, J_KL=0.0, consistent=True),
                       X_GO=lambda: np.eye(4))


class HookedNeighbourTruth(FlungNeighbourTruth):
    """Part B, hooked on A, rises 1.1 times as far as G while G is above the grasp point
    (the depart's test, which takes parts up to 1.15 times G's rise, then prefers it to A)
    and falls back into the bin once G has left."""

    def part_positions(self):
        out = super().part_positions()
        if self.p_grasp is not None:
            d = self._p_WG() - self.p_grasp
            if np.linalg.norm(d[:2]) < 0.05:
                out["B"] = self.B0 + 1.1 * d
        return out

    def X_GO(self, part):  # B is not where the jaws are
        X = np.eye(4)
        if part == "B":
            X[:3, 3] = [0.03, 0.0, 0.0]
        return X


def test_the_part_carried_to_the_feeder_is_checked_not_a_hooked_neighbour():
    """Over the feeder too (bin picking with ring meshes, session 25, seed 58: a hooked
    neighbour lifted higher than the held rod fell back in the transfer, and the rod seated
    in the feeder was judged misplaced against the neighbour)."""
    cell = EstimatingCell()
    s = _run(cell, HookedNeighbourTruth(cell), mode="known")
    rec = s.records[0]
    assert rec.destination == "feeder", rec.destination
    assert rec.part == "A", rec.part
    # the true grasp was logged against A (B's X_GO lies 30 mm off)
    assert rec.p_GO_true_mm == (0.0, 0.0, 0.0), rec.p_GO_true_mm
