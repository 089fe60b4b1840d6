"""Probe (session 22, issue 6): the known-mode cell with a continuous plant integrated by
CENIC in fixed 2 ms steps, against the cell as it is (discrete SAP plant), on the held rod.

Not the cell: the patches below change its physics (a continuous plant, the IMU's step-start
frame check bypassed).  It measures only what a held step would cost.

    python results/session22/cenic_cell_probe.py sap
    python results/session22/cenic_cell_probe.py cenic
"""

import json
import os
import sys
import time

from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig

import diagrams.cell_models as cell_models
import diagrams.station as station
import systems.sensors.imu as imu
from diagrams.pile import PileConfig
from systems.supervisor.state import Phase

DT = 0.002
KIND = sys.argv[1] if len(sys.argv) > 1 else "sap"
if KIND not in ("sap", "cenic"):
    raise SystemExit(f"kind must be sap or cenic, got {KIND!r}")
if KIND == "cenic":
    _config = cell_models.cell_plant_config

    def _continuous(*args, **kwargs):
        config = _config(*args, **kwargs)
        config.time_step = 0.0
        return config

    cell_models.cell_plant_config = _continuous
    _imu_init = imu.ImuNoise.__init__

    def _imu(self, spec=imu.IMU, random_seed=0, body_index=None, R_BI=None,
             plant_time_step=None):
        _imu_init(self, spec, random_seed, body_index, R_BI,
                  None if body_index is None else 1.0 / spec.rate_hz)

    imu.ImuNoise.__init__ = _imu
    # a continuous plant takes no constraints: the jaws' coupler is left out (they close
    # independently, each with its own cylinder force)
    from pydrake.multibody.plant import MultibodyPlant
    MultibodyPlant.AddCouplerConstraint = lambda self, *args, **kwargs: None


def main() -> None:
    span = float(os.environ.get("SPAN", "0.6"))
    options = station.CellOptions(pile=PileConfig(pile_type="piston_rods", n_parts=3,
                                                  random_seed=0), mode="known")
    cell = station.build_cell(options, None)
    sim = Simulator(cell.diagram)
    ctx = sim.get_mutable_context()
    if KIND == "cenic":
        ApplySimulatorConfig(SimulatorConfig(integration_scheme="cenic", max_step_size=DT,
                                             use_error_control=False), sim)
    if os.environ.get("SLEEP", "1") == "1":
        cell.sleeper.sleep_all(ctx)
    sim.Initialize()
    sup = cell.supervisor.GetMyContextFromRoot(ctx)
    t, c_start = 0.0, time.process_time()
    phases = []
    while cell.supervisor.get_state(sup).phase is not Phase.TRANSFER and t < 20.0:
        t += 0.01
        sim.AdvanceTo(t)
        if os.environ.get("SLEEP", "1") == "1":
            cell.sleeper.update(ctx)
        ph = cell.supervisor.get_state(sup).phase.value
        if not phases or phases[-1][0] != ph:
            phases.append((ph, round(t, 2)))
    to_transfer_cpu = time.process_time() - c_start
    t += 0.1
    sim.AdvanceTo(t)
    c0, t0 = time.process_time(), t
    while t < t0 + span:
        t += 0.01
        sim.AdvanceTo(t)
        if os.environ.get("SLEEP", "1") == "1":
            cell.sleeper.update(ctx)
    cpu = time.process_time() - c0
    print(json.dumps({"kind": KIND, "phases": phases,
                      "cpu_s_to_transfer": round(to_transfer_cpu, 2),
                      "phase_at_end": cell.supervisor.get_state(sup).phase.value,
                      "held_cpu_ms_per_2ms": round(1e3 * cpu / ((t - t0) / DT), 3)}))


if __name__ == "__main__":
    main()
