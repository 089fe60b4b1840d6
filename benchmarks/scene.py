"""Scene benchmark (issue 2 section 6): ``python -m benchmarks.scene`` prints one JSON object.

Figures (wall clock on whatever machine runs this; provisional on a shared machine):
  * ``rtf``: real-time factor (simulated / wall time) of the settled cell with a pile of
    ``--parts`` (default 20) ``mix`` parts and the robot holding still, median of
    ``--runs`` (default 5) runs of ``--sim-time`` (default 1) simulated seconds each,
    with the sleeping parts on (``CellOptions.sleep``, the default) and off
    (``SleepConfig(enabled=False)``) side by side (``rtf`` is the one with sleeping on,
    as the cell runs).
  * ``depth_frame_ms``: one depth frame through the whole Kinect chain (n_average x
    (render + noise), the NaN-aware mean, the marker correction) in the cell's static
    scene: ``diagrams.kinect.time_depth_frame``, median of ``--runs``.

What is simulated for ``rtf``: the full Diagram of ``diagrams.station.build_cell`` (plant
with the settled pile, arm PD + OTG, pneumatic gripper and driver, Kinect chain, planner,
supervisor), advanced like ``diagrams.cell_run.run_cell`` does (steps of the sleep period,
the PartSleeper updated between them).  The supervisor's state in the Context is set to
ended before the run, so it never starts a cycle: the OTG holds the home pose, the arm's
controllers and the plant still run every step, the Kinect never acquires (it only renders
while acquiring, so rendering is not in ``rtf``: see ``depth_frame_ms``).  Without the
inertial chain (unknown mode): it only runs during a transfer.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import time

import numpy as np
from pydrake.systems.analysis import Simulator

from diagrams.kinect import cell_scene, time_depth_frame
from diagrams.pile import PileConfig, part_body
from diagrams.sleep import SleepConfig
from diagrams.station import CellOptions, build_cell
from systems.supervisor.state import EndReason


class SceneBenchmarkError(ValueError):
    """A benchmark argument is out of range."""


def hold_still(cell, context) -> None:
    """End the supervisor in ``context`` before it starts: the robot stays at home."""
    sup = cell.supervisor
    if sup.num_abstract_states() != 1:
        raise RuntimeError(f"expected the supervisor's one abstract state, found "
                           f"{sup.num_abstract_states()}")
    sup_context = sup.GetMyMutableContextFromRoot(context)
    state = sup.get_state(sup_context)
    sup_context.get_mutable_abstract_state(0).set_value(
        dataclasses.replace(state, end=EndReason.CYCLES_DONE))


def still_cell_rtf(options: CellOptions, sim_time: float) -> dict:
    """Build the cell (a fresh one per run: the PartSleeper keeps per-Context bookkeeping),
    hold the robot still and simulate ``sim_time`` [s] like ``run_cell``.  Returns the
    real-time factor, the wall times and how many parts slept at the end."""
    t0 = time.perf_counter()
    cell = build_cell(options)
    simulator = Simulator(cell.diagram)
    context = simulator.get_mutable_context()
    hold_still(cell, context)
    cell.sleeper.sleep_all(context)
    simulator.Initialize()
    init_s = time.perf_counter() - t0
    t, period = 0.0, cell.options.sleep.period
    t1 = time.perf_counter()
    while t < sim_time - 1e-9:
        t = min(t + period, sim_time)
        simulator.AdvanceTo(t)
        cell.sleeper.update(context)
    wall = time.perf_counter() - t1
    plant_context = cell.plant.GetMyContextFromRoot(context)
    asleep = sum(1 for m in cell.part_instances
                 if any(cell.plant.get_joint(j).is_locked(plant_context)
                        for j in cell.plant.GetJointIndices(m)))
    drift = [np.linalg.norm(cell.plant.EvalBodyPoseInWorld(plant_context, part_body(
        cell.plant, m)).translation() - X.translation())
        for m, X in zip(cell.part_instances, cell.pile.X_WO)]
    q = cell.plant.GetPositions(plant_context, cell.robot.rx60)
    q_home = np.array([cell.plant.GetJointByName(n, cell.robot.rx60).get_default_angle()
                       for n in cell.robot.arm_joint_names])
    return {"rtf": sim_time / wall, "wall_s": wall, "build_s": init_s,
            "parts_asleep_at_end": asleep, "parts": len(cell.part_instances),
            "arm_drift_rad": float(np.max(np.abs(q - q_home))),
            "part_drift_m": float(max(drift))}


def machine() -> dict:
    return {"nproc": os.cpu_count(), "load_average_1_5_15": [round(x, 2)
                                                             for x in os.getloadavg()]}


def run(n_parts: int = 20, runs: int = 5, sim_time: float = 1.0, seed: int = 0) -> dict:
    if runs < 1:
        raise SceneBenchmarkError(f"runs must be an int >= 1, got {runs!r}")
    if not sim_time > 0:
        raise SceneBenchmarkError(f"sim_time must be > 0 [s], got {sim_time!r}")
    before = machine()
    pile = PileConfig(pile_type="mix", n_parts=n_parts, random_seed=seed)
    variants = {"sleep_on": CellOptions(pile=pile, mode="unknown", random_seed=seed),
                "sleep_off": CellOptions(pile=pile, mode="unknown", random_seed=seed,
                                         sleep=SleepConfig(enabled=False))}
    rows: dict[str, list[dict]] = {k: [] for k in variants}
    for _ in range(runs):  # interleaved, so both see the same load on a shared machine
        for name, options in variants.items():
            rows[name].append(still_cell_rtf(options, sim_time))
    frame = time_depth_frame(cell_scene, n_runs=runs)

    def med(name, key):
        return round(float(np.median([r[key] for r in rows[name]])), 3)

    return {
        "rtf": med("sleep_on", "rtf"),
        "rtf_sleep_on": med("sleep_on", "rtf"),
        "rtf_sleep_off": med("sleep_off", "rtf"),
        "rtf_runs": {k: [round(r["rtf"], 3) for r in v] for k, v in rows.items()},
        "parts_asleep_at_end": {k: v[-1]["parts_asleep_at_end"] for k, v in rows.items()},
        "arm_drift_rad_max": round(max(r["arm_drift_rad"] for v in rows.values() for r in v),
                                   6),
        "part_drift_m_max": {k: round(max(r["part_drift_m"] for r in v), 5)
                             for k, v in rows.items()},
        "build_s_median": med("sleep_on", "build_s"),
        "depth_frame_ms": round(frame["total_ms"], 1),
        "depth_frame_cpu_ms": round(frame["cpu_total_ms"], 1),
        "depth_frame_stages_ms": {k: round(frame[f"{k}_ms"], 2)
                                  for k in ("render", "noise", "average", "correction")},
        "n_average": frame["n_average"],
        "measured": (f"rtf: the cell of diagrams.station.build_cell (unknown mode, "
                     f"{n_parts}-part settled 'mix' pile, seed {seed}) with its supervisor "
                     f"ended before the start, so the arm holds its home pose; "
                     f"{sim_time} s simulated per run (a fresh build each), median of {runs}; "
                     "stepped like "
                     "run_cell (sleep period, PartSleeper updates); no Meshcat, no "
                     "rendering (the Kinect renders only while acquiring). depth_frame_ms: "
                     "diagrams.kinect.time_depth_frame on the cell's static scene."),
        "n_parts": n_parts, "runs": runs, "sim_time_s": sim_time, "random_seed": seed,
        "machine": {**machine(), "load_average_before": before["load_average_1_5_15"],
                    "note": "shared machine, timings provisional"},
    }


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.scene",
                                 description=__doc__.splitlines()[0])
    ap.add_argument("--parts", type=int, default=20, help="parts in the pile")
    ap.add_argument("--runs", type=int, default=5, help="runs per figure (medians)")
    ap.add_argument("--sim-time", type=float, default=1.0, help="simulated time per run [s]")
    ap.add_argument("--seed", type=int, default=1, help="random seed of the pile")
    ap.add_argument("--quick", action="store_true", help="2 runs of 0.5 s")
    args = ap.parse_args(argv)
    if args.parts < 1:
        ap.error(f"--parts must be >= 1, got {args.parts}")
    runs, sim_time = (2, 0.5) if args.quick else (args.runs, args.sim_time)
    try:
        out = run(args.parts, runs, sim_time, args.seed)
    except SceneBenchmarkError as error:
        ap.error(str(error))
    print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
