"""Session 25 probe: why session 22's CENIC cell (``results/session22/cenic_cell_probe.py``:
a continuous plant, no jaw coupler) aborts every approach.  Prints, during the first
approach of the known-mode cell (3 rods, seed 0), the jaws' positions and the F/T force's
change |f_S - f_ref| that the supervisor compares with ``collision_force`` (25 N), for the
discrete SAP cell as it is (``sap``) or the continuous CENIC one (``cenic``).

    python results/session25/probes/cenic_abort.py sap|cenic
"""

import runpy
import sys

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig

import systems.supervisor.logic as logic

KIND = sys.argv[1] if len(sys.argv) > 1 else "sap"
if KIND not in ("sap", "cenic"):
    raise SystemExit(f"kind must be sap or cenic, got {KIND!r}")
sys.argv = ["cenic_cell_probe.py", KIND]
probe = runpy.run_path("results/session22/cenic_cell_probe.py", run_name="probe")
station, PileConfig, Phase = probe["station"], probe["PileConfig"], probe["Phase"]
_step = logic.CycleLogic.step
_fails = []


def _logged_step(self, s, inp):
    if s.phase is Phase.APPROACH and s.f_ref is not None:
        print(f"  t={inp.t:.3f} |f_S - f_ref| = {np.linalg.norm(inp.f_S - s.f_ref):6.2f} N "
              f"(limit {self.cfg.collision_force}), f_S = {np.round(inp.f_S, 2)}")
    return _step(self, s, inp)


_fail = logic.CycleLogic._fail


def _logged_fail(self, s, t, cause, q):
    _fails.append((round(t, 3), cause))
    return _fail(self, s, t, cause, q)


logic.CycleLogic.step = _logged_step
logic.CycleLogic._fail = _logged_fail


def main() -> None:
    options = station.CellOptions(pile=PileConfig(pile_type="piston_rods", n_parts=3,
                                                  random_seed=0), mode="known")
    cell = station.build_cell(options, None)
    sim = Simulator(cell.diagram)
    ctx = sim.get_mutable_context()
    if KIND == "cenic":
        ApplySimulatorConfig(SimulatorConfig(integration_scheme="cenic", max_step_size=0.002,
                                             use_error_control=False), sim)
    cell.sleeper.sleep_all(ctx)
    sim.Initialize()
    plant = cell.plant
    pc = plant.GetMyContextFromRoot(ctx)
    jaws = [plant.GetJointByName(n) for n in ("jaw_left_joint", "jaw_right_joint")]
    sup = cell.supervisor.GetMyContextFromRoot(ctx)
    t, seen = 0.0, False
    while t < 1.5 and not _fails:
        t = round(t + 0.01, 6)
        sim.AdvanceTo(t)
        cell.sleeper.update(ctx)
        phase = cell.supervisor.get_state(sup).phase
        seen |= phase is Phase.APPROACH
        print(f"t={t:.2f} {phase.value:10s} jaws {[round(j.get_translation(pc), 4) for j in jaws]}"
              f" m, {[round(j.get_translation_rate(pc), 3) for j in jaws]} m/s")
        if seen and phase is not Phase.APPROACH:
            break
    print(f"{KIND}: failures {_fails or 'none'} by t = {t:.2f} s")


if __name__ == "__main__":
    main()
