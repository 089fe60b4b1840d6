"""Shared start of the session-24 probes: the known-mode benchmark cell (4 rods, seed 0,
2 picks), advanced in the sleeper's check periods like ``diagrams.cell_run``."""

import time

import diagrams.station as station
from diagrams.cell_run import start_cell
from diagrams.pile import PileConfig


class Cell:
    def __init__(self, **options):
        self.options = station.CellOptions(
            pile=PileConfig(pile_type="piston_rods", n_parts=4, random_seed=0),
            mode="known", cycles=2, **options)
        self.cell, self.sim, self.ctx = start_cell(self.options)
        self.plant = self.cell.plant
        self.pc = self.plant.GetMyMutableContextFromRoot(self.ctx)
        self._scratch = self.plant.CreateDefaultContext()
        self.t = 0.0

    def advance_to(self, t_end: float) -> None:
        period = self.options.sleep.period
        while self.t < t_end - 1e-9:
            self.t = round(self.t + period, 9)
            self.sim.AdvanceTo(self.t)
            self.cell.sleeper.update(self.ctx)

    def awake(self) -> int:
        return int((~self.cell.sleeper.asleep).sum())

    def plant_step_ms(self, repeat: int = 20) -> float:
        """CPU [ms] of the plant's discrete update alone from the current state (which is
        restored afterwards)."""
        x = self.plant.GetPositionsAndVelocities(self.pc).copy()
        out = self._scratch.get_mutable_state()
        c0 = time.process_time()
        for _ in range(repeat):
            self.plant.SetPositionsAndVelocities(self.pc, x)  # invalidates the caches
            self.plant.CalcForcedUnrestrictedUpdate(self.pc, out)
        ms = 1e3 * (time.process_time() - c0) / repeat
        self.plant.SetPositionsAndVelocities(self.pc, x)
        return ms
