"""Diagnosis (session 23, issue 6): how much of a cell step is the plant's own step.

Runs the default benchmark's known-mode cell (4 piston rods, seed 0, 2 picks).  At each
sample time it advances the whole Diagram 50 steps of 2 ms, timing each step (CPU), and
records the plant's state after every step; then it times the plant's discrete update
alone (SAP, its contact queries and the actuation inputs it evaluates), 5 times from
each of those 50 states.  The difference is what the rest of the Diagram costs per step:
the Python LeafSystems, the sensors, Drake's event dispatch and cache bookkeeping.

    python results/session23/step_split.py [--times 0.5 1.3 ...]

One JSON line per sample time, then a summary line.
"""

import argparse
import json
import statistics
import time

import diagrams.station as station
from diagrams.cell_run import start_cell
from diagrams.pile import PileConfig

STEP = 0.002


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--times", type=float, nargs="+",
                    default=[0.5, 1.3, 2.5, 4.8, 5.5, 8.5, 9.5, 10.8, 12.5, 14.8, 16.3])
    ap.add_argument("--steps", type=int, default=50)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    options = station.CellOptions(pile=PileConfig(pile_type="piston_rods", n_parts=4,
                                                  random_seed=0), mode="known", cycles=2)
    cell, sim, ctx = start_cell(options)
    plant = cell.plant
    pc = plant.GetMyMutableContextFromRoot(ctx)
    sup = cell.supervisor.GetMyContextFromRoot(ctx)
    scratch = plant.CreateDefaultContext()
    out_state = scratch.get_mutable_state()
    t, period = 0.0, options.sleep.period
    rows = []
    for t0 in sorted(args.times):
        while t < t0 - 1e-9:
            t = round(t + period, 9)
            sim.AdvanceTo(t)
            cell.sleeper.update(ctx)
        states, diagram_s = [], []
        for _ in range(args.steps):
            c0 = time.process_time()
            t = round(t + STEP, 9)
            sim.AdvanceTo(t)
            diagram_s.append(time.process_time() - c0)
            states.append(plant.GetPositionsAndVelocities(pc).copy())
        x_end = states[-1]
        plant_s = []
        for x in states:
            c0 = time.process_time()
            for _ in range(args.repeat):
                plant.SetPositionsAndVelocities(pc, x)  # invalidates the plant's caches
                plant.CalcForcedUnrestrictedUpdate(pc, out_state)
            plant_s.append((time.process_time() - c0) / args.repeat)
        plant.SetPositionsAndVelocities(pc, x_end)  # the run goes on from where it was
        cell.sleeper.update(ctx)
        d_ms, p_ms = 1e3 * statistics.fmean(diagram_s), 1e3 * statistics.fmean(plant_s)
        rows.append({"t": t0, "phase": cell.supervisor.get_state(sup).phase.value,
                     "awake": int((~cell.sleeper.asleep).sum()),
                     "diagram_ms_per_step": round(d_ms, 2), "plant_ms_per_step": round(p_ms, 2),
                     "rest_ms_per_step": round(d_ms - p_ms, 2)})
        print(json.dumps(rows[-1]), flush=True)
    rest = [r["rest_ms_per_step"] for r in rows]
    print(json.dumps({"samples": len(rows),
                      "rest_ms_per_step_median": round(statistics.median(rest), 2),
                      "plant_share_of_cpu": round(sum(r["plant_ms_per_step"] for r in rows)
                                                  / sum(r["diagram_ms_per_step"] for r in rows),
                                                  3)}))


if __name__ == "__main__":
    main()
