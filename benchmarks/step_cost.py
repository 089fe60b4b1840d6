"""Where a cell step's CPU goes: ``python -m benchmarks.step_cost`` prints one JSON object.

Runs the cell of ``benchmarks.cell`` (one mode, the same pile, seed and options, so the same
run) and, every 0.1 s of simulated time (``diagrams.cell_run.CHUNK``), times the plant's
discrete update alone -- SAP, its contact queries and the actuation inputs it pulls --
``--repeat`` times from the state the run is in (then restores it: the run goes on as it
was; a test checks that the records are the same).  Beside it, the CPU of the whole
Diagram's steps over the chunk that follows (the probe's own time left out).  Figures:

  * ``plant_share_of_cpu``: summed plant-alone estimate / summed Diagram CPU over the run;
  * ``by_awake``: per number of awake parts (0, 1, 2+): chunks, the Diagram's and the
    plant's ms per 2 ms step (medians) and their difference, the rest of the Diagram
    (Python systems, sensors, the Kinect when it acquires, Drake's event dispatch);
  * ``by_phase``: the same per supervisor phase;
  * ``rtf_cpu``: simulated time over the Diagram's CPU time (the probe's left out);
  * ``rtf_plant_only``: simulated time over the plant-alone estimate: the real-time factor
    the run could reach if everything but the plant's step cost nothing (a ceiling);
  * ``chunks`` (with ``--chunks``): every chunk's row.

``--plot FILE.png`` draws every chunk: the plant's share and the rest of the Diagram per
step over simulated time, the phases, the awake parts and the real-time line.

``--mode both`` runs the two modes of ``benchmarks.cell`` one after the other and adds the
two figures over both (``benchmarks.cell``'s ``rtf`` also sums both modes).

The plant is timed at the chunk's first state only, so a row is an estimate; over a run
the errors average out.  Timings are CPU time (``time.process_time``).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

from benchmarks.cell import MODES, mode_options, parse_overrides
from diagrams.cell_run import run_cell

STEP = 0.002  # the plant's time step [s]


class StepCostProbe:
    """The ``progress`` and ``probe`` callbacks of ``run_cell`` that measure the split."""

    def __init__(self, repeat: int = 3):
        if repeat < 1:
            raise ValueError(f"repeat must be an int >= 1, got {repeat!r}")
        self.repeat = repeat
        self.rows: list[dict] = []
        self._scratch = None
        self._pending = None  # (t, plant ms, awake) of the last probe
        self._cpu_mark = None

    def progress(self, t, state) -> None:
        now = time.process_time()
        if self._pending is not None and self._cpu_mark is not None:
            t0, plant_ms, awake = self._pending
            steps = max(round((t - t0) / STEP), 1)
            self.rows.append({"t": round(t0, 3), "phase": state.phase.value, "awake": awake,
                              "steps": steps,
                              "diagram_ms_per_step": 1e3 * (now - self._cpu_mark) / steps,
                              "plant_ms_per_step": plant_ms})

    def probe(self, t, cell, context) -> None:
        plant = cell.plant
        pc = plant.GetMyMutableContextFromRoot(context)
        if self._scratch is None:
            self._scratch = plant.CreateDefaultContext()
        out = self._scratch.get_mutable_state()
        x = plant.GetPositionsAndVelocities(pc).copy()
        c0 = time.process_time()
        for _ in range(self.repeat):
            plant.SetPositionsAndVelocities(pc, x)  # invalidates the plant's caches
            plant.CalcForcedUnrestrictedUpdate(pc, out)
        plant_ms = 1e3 * (time.process_time() - c0) / self.repeat
        plant.SetPositionsAndVelocities(pc, x)
        self._pending = (t, plant_ms, int((~cell.sleeper.asleep).sum()))
        self._cpu_mark = time.process_time()

    def summary(self) -> dict:
        rows = self.rows

        def group(key) -> dict:
            out = {}
            for name in sorted({key(r) for r in rows}):
                sel = [r for r in rows if key(r) == name]
                d = statistics.median(r["diagram_ms_per_step"] for r in sel)
                p = statistics.median(r["plant_ms_per_step"] for r in sel)
                out[name] = {"chunks": len(sel), "diagram_ms_per_step": round(d, 2),
                             "plant_ms_per_step": round(p, 2), "rest_ms_per_step": round(d - p, 2)}
            return out

        total = sum(r["diagram_ms_per_step"] for r in rows)
        return {"chunks_measured": len(rows),
                "plant_share_of_cpu": round(sum(r["plant_ms_per_step"] for r in rows) / total, 3)
                if total > 0 else None,
                **rtf_figures(rows),
                "by_awake": group(lambda r: str(min(r["awake"], 2)) + ("+" if r["awake"] >= 2
                                                                       else "")),
                "by_phase": group(lambda r: r["phase"])}


def rtf_figures(rows: list[dict]) -> dict:
    """``rtf_cpu`` and ``rtf_plant_only`` of chunk rows (module docstring), None if empty."""
    sim = STEP * sum(r["steps"] for r in rows)
    figures = {}
    for name, key in (("rtf_cpu", "diagram_ms_per_step"),
                      ("rtf_plant_only", "plant_ms_per_step")):
        cpu = 1e-3 * sum(r[key] * r["steps"] for r in rows)
        figures[name] = round(sim / cpu, 3) if cpu > 0 else None
    return figures


def run_mode(mode: str, args, overrides: dict) -> tuple[dict, list[dict]]:
    """One mode's run with the probe: its JSON object and its chunk rows."""
    options = mode_options(mode, args.parts, args.cycles, args.seed, overrides)
    meter = StepCostProbe(args.repeat)
    result = run_cell(options, None, max_time=args.max_time, progress=meter.progress,
                      record=False, probe=meter.probe)
    out = {"mode": mode, "sim_time_s": round(result.sim_time, 3),
           "end": result.state.end.value, **meter.summary()}
    if args.chunks:
        out["chunks"] = [{k: round(v, 3) if isinstance(v, float) else v for k, v in r.items()}
                         for r in meter.rows]
    return out, meter.rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.step_cost",
                                 description=__doc__.splitlines()[0])
    ap.add_argument("--mode", choices=(*MODES, "both"), default="known",
                    help="a benchmarks.cell mode, or both one after the other")
    ap.add_argument("--parts", type=int, default=4, help="parts in the pile")
    ap.add_argument("--cycles", type=int, default=2, help="successful picks")
    ap.add_argument("--max-time", type=float, default=60.0, help="simulated-time budget [s]")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--repeat", type=int, default=3, help="plant-alone updates per chunk")
    ap.add_argument("--chunks", action="store_true", help="also print every chunk's row")
    ap.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE",
                    help="a CellOptions field, as in benchmarks.cell --set")
    ap.add_argument("--plot", metavar="FILE.png", help="draw the CPU per step over each run")
    args = ap.parse_args(argv)
    if args.plot and not args.plot.lower().endswith(".png"):
        ap.error(f"--plot must name a .png file, got {args.plot!r}")
    for name in ("parts", "cycles", "repeat"):
        if getattr(args, name) < 1:
            ap.error(f"--{name} must be >= 1, got {getattr(args, name)}")
    if not args.max_time > 0:
        ap.error(f"--max-time must be > 0 [s], got {args.max_time}")
    try:
        overrides = parse_overrides(args.set)
    except ValueError as error:
        ap.error(str(error))
    load = os.getloadavg()
    if args.mode == "both":
        runs = [run_mode(mode, args, overrides) for mode in MODES]
        rows = [r for _, mode_rows in runs for r in mode_rows]
        out = {"mode": "both", "sim_time_s": round(sum(o["sim_time_s"] for o, _ in runs), 3),
               **rtf_figures(rows), "modes": {o["mode"]: o for o, _ in runs}}
    else:
        runs = [run_mode(args.mode, args, overrides)]
        out = runs[0][0]
    if args.plot:
        from diagrams.report import plot_step_cost

        Path(args.plot).parent.mkdir(parents=True, exist_ok=True)
        out["plot"] = str(plot_step_cost({o["mode"]: rows for o, rows in runs}, Path(args.plot),
                                         STEP))
    out["machine"] = {"nproc": os.cpu_count(),
                      "load_average_before": [round(v, 2) for v in load]}
    json.dump(out, sys.stdout)
    print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
