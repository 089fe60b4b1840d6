"""Diagnosis (session 22, issue 6): where the known-mode cell's step time goes, over a run.

Runs the default benchmark's known-mode cell (4 piston rods, seed 0, 2 picks) and prints, per
0.1 s of simulated time, the supervisor's phase, the CPU ms per 2 ms step, the awake parts
(floating joints not locked by the sleeper), and the hydroelastic patches and polygons split
into those touching the jaws and the rest.  The last line sums the CPU by those classes.

    python results/session22/step_timeline.py [--cycles 2] [--parts 4] [--seed 0]
"""

import argparse
import dataclasses
import json
import time

import diagrams.station as station
from diagrams.cell_run import start_cell
from diagrams.pile import PileConfig
from systems.supervisor.state import Phase


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cycles", type=int, default=2)
    ap.add_argument("--parts", type=int, default=4)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--max-time", type=float, default=30.0)
    ap.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE",
                    help="a CellOptions override, as benchmarks.cell --set")
    args = ap.parse_args()
    options = station.CellOptions(pile=PileConfig(pile_type="piston_rods", n_parts=args.parts,
                                                  random_seed=args.seed), mode="known",
                                  cycles=args.cycles)
    if args.set:
        from benchmarks.cell import parse_overrides  # noqa: PLC0415
        options = dataclasses.replace(options, **parse_overrides(args.set))
    cell, sim, ctx = start_cell(options)
    plant = cell.plant
    pctx = plant.GetMyContextFromRoot(ctx)
    sup = cell.supervisor.GetMyContextFromRoot(ctx)
    jaws = {g for j in cell.robot.jaw_joints
            for g in plant.GetCollisionGeometriesForBody(j.child_body())}
    floating = [plant.get_joint(j) for j in plant.GetJointIndices()
                if plant.get_joint(j).num_velocities() == 6]
    t, period = 0.0, options.sleep.period
    chunk, rows, next_row = 0.1, [], 0.1
    c_chunk = time.process_time()
    while t < args.max_time and cell.supervisor.get_state(sup).phase is not Phase.DONE:
        t = round(t + period, 9)
        sim.AdvanceTo(t)
        cell.sleeper.update(ctx)
        if t + 1e-9 >= next_row:
            cpu = time.process_time() - c_chunk
            res = plant.get_contact_results_output_port().Eval(pctx)
            jaw_poly = other_poly = jaw_n = other_n = 0
            for i in range(res.num_hydroelastic_contacts()):
                cs = res.hydroelastic_contact_info(i).contact_surface()
                if cs.id_M() in jaws or cs.id_N() in jaws:
                    jaw_n, jaw_poly = jaw_n + 1, jaw_poly + cs.num_faces()
                else:
                    other_n, other_poly = other_n + 1, other_poly + cs.num_faces()
            rows.append({"t": round(t, 2), "phase": cell.supervisor.get_state(sup).phase.value,
                         "ms_per_step": round(1e3 * cpu / (chunk / 0.002), 2),
                         "awake": sum(not j.is_locked(pctx) for j in floating),
                         "jaw_patches": jaw_n, "jaw_polygons": jaw_poly,
                         "other_patches": other_n, "other_polygons": other_poly,
                         "point_pairs": res.num_point_pair_contacts()})
            print(json.dumps(rows[-1]), flush=True)
            next_row = round(next_row + chunk, 9)
            c_chunk = time.process_time()
    total = sum(r["ms_per_step"] for r in rows)
    by = {}
    for r in rows:
        key = ("jaws" if r["jaw_patches"] else "no_jaws") + (
            "+others" if r["other_patches"] else "")
        by.setdefault(key, [0, 0.0])
        by[key][0] += 1
        by[key][1] += r["ms_per_step"]
    print(json.dumps({"chunks": len(rows), "mean_ms_per_step": round(total / len(rows), 2),
                      "by_contact": {k: {"chunks": n, "share_of_cpu": round(c / total, 3),
                                         "mean_ms_per_step": round(c / n, 2)}
                                     for k, (n, c) in by.items()}}))


if __name__ == "__main__":
    main()
