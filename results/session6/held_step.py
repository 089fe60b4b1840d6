"""Diagnosis (session 6): the cost of a known-mode step while the rod is held.

Runs the known-mode cell (3 piston rods, seed 0) to the transfer (+0.1 s), then times SPAN
simulated seconds (default 0.6) and prints the CPU ms per 2 ms step and the hydroelastic
patches (polygons each).  Knobs (environment; each patches one build input of this process):
RIGID_HINT (the parts' rigid-hydroelastic resolution hint [m]), KPSCALE (the arm's in-plant
PD gains times k), WAIT=1 (write the pid to READY_FILE and sleep 1 s before timing, for
``perf record -p`` or ``py-spy record -p``).

    python results/session6/held_step.py

SAP's Newton iterations and line-search evaluations were counted with uprobes (as root;
symbol names of drake 1.58's libdrake.so, found with ``nm -D --defined-only``):

    L=$(readlink -f .venv/lib/python3.12/site-packages/pydrake/lib/libdrake.so)
    perf probe -x $L --no-demangle -a "sdir=$(nm -D --defined-only $L | \
        grep -m1 'SapSolverIdE23CalcSearchDirectionData' | cut -d' ' -f3)"
    perf probe -x $L --no-demangle -a "cline=$(nm -D --defined-only $L | \
        grep -m1 'SapSolverIdE17CalcCostAlongLine' | cut -d' ' -f3)"
    perf stat -e probe_libdrake:sdir,probe_libdrake:cline python results/session6/held_step.py
"""

import json
import os
import time

from pydrake.systems.analysis import Simulator

import diagrams.station as station
import systems.motion.arm_control as arm_control
from diagrams.pile import PileConfig
from systems.supervisor.state import Phase

READY_FILE = "/tmp/held_step.pid"
DT = 0.002


def _apply_knobs() -> None:
    if os.environ.get("KPSCALE"):
        k = float(os.environ["KPSCALE"])
        gains = arm_control.set_arm_pd_gains
        arm_control.set_arm_pd_gains = lambda plant, robot, kp, kd: gains(plant, robot,
                                                                           kp * k, kd * k)
    if os.environ.get("RIGID_HINT"):
        hint = float(os.environ["RIGID_HINT"])
        rigid = station.AddRigidHydroelasticProperties
        station.AddRigidHydroelasticProperties = lambda _, props: rigid(hint, props)


def main() -> None:
    span = float(os.environ.get("SPAN", "0.6"))
    if not span > 0.0:
        raise SystemExit(f"SPAN must be > 0 [s], got {span}")
    _apply_knobs()
    options = station.CellOptions(pile=PileConfig(pile_type="piston_rods", n_parts=3,
                                                  random_seed=0), mode="known")
    cell = station.build_cell(options, None)
    sim = Simulator(cell.diagram)
    ctx = sim.get_mutable_context()
    cell.sleeper.sleep_all(ctx)
    sim.Initialize()
    sup = cell.supervisor.GetMyContextFromRoot(ctx)
    t = 0.0
    while cell.supervisor.get_state(sup).phase is not Phase.TRANSFER and t < 20.0:
        t += 0.01
        sim.AdvanceTo(t)
        cell.sleeper.update(ctx)
    t += 0.1
    sim.AdvanceTo(t)
    if os.environ.get("WAIT"):
        with open(READY_FILE, "w") as f:
            f.write(str(os.getpid()))
        time.sleep(1.0)
    c0, t0 = time.process_time(), t
    while t < t0 + span:
        t += 0.01
        sim.AdvanceTo(t)
        cell.sleeper.update(ctx)
    cpu = time.process_time() - c0
    plant_ctx = cell.plant.GetMyContextFromRoot(ctx)
    res = cell.plant.get_contact_results_output_port().Eval(plant_ctx)
    polygons = [res.hydroelastic_contact_info(i).contact_surface().num_faces()
                for i in range(res.num_hydroelastic_contacts())]
    print(json.dumps({"transfer_from_s": round(t0 - 0.1, 3),
                      "phase_at_end": cell.supervisor.get_state(sup).phase.value,
                      "cpu_ms_per_step": round(1e3 * cpu / ((t - t0) / DT), 3),
                      "patch_polygons": polygons,
                      "point_pairs": res.num_point_pair_contacts()}))


if __name__ == "__main__":
    main()
