"""``python -m diagrams.cell``: run the bin-picking cell and write its recording and report.

With no arguments it runs the embedded default scenario (piston rods picked with inner
grasps, their pose in the gripper estimated from inertial parameters during the transfer,
placed into the feeder: paper Sec. IV-B) and writes into ``--out`` (default ``out/``):

* ``recording.html``: a self-contained Meshcat recording of the whole run;
* ``summary.json``: ``cycles`` (one entry per pick attempt) and ``totals``;
* ``timeline.png``, ``jkl.png``, ``convergence.png``, ``placement.png``: the cycle's Gantt
  chart, the J_KL trace, the estimated inertial features against the reference, and the
  placement errors.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from pathlib import Path

from tqdm import tqdm

from diagrams.provenance import environment
from diagrams.report import plot_convergence, plot_jkl, plot_placement, plot_timeline
from systems.supervisor.records import summarize
from systems.supervisor.state import EndReason

PILE_ALIASES = {"rods": "piston_rods", "metal": "mixed_metal", "mixed": "mix",
                "piston_rods": "piston_rods", "mixed_metal": "mixed_metal", "toys": "toys",
                "mix": "mix"}


# Progress into a log file (stderr not a terminal): one update per pick, phase change or
# this many seconds of wall time, instead of one every 0.1 s simulated [s]
LOG_PROGRESS_S = 30.0


def phase_progress(bar, min_interval: float, clock=time.perf_counter):
    """The cell's progress callback on a tqdm ``bar``: picks done, simulated time, phase and
    vision state.  It redraws at every call when ``min_interval`` is 0 (a terminal), else on
    a new pick or phase or after ``min_interval`` seconds of wall time."""
    last = {"t": -math.inf, "key": None}

    def progress(t, state):
        key = (state.successes, state.phase.value)
        now = clock()
        redraw = min_interval <= 0.0 or key != last["key"] or now - last["t"] >= min_interval
        bar.n = state.successes
        bar.set_postfix_str(f"t={t:5.1f}s {state.phase.value}/{state.vision.value}",
                            refresh=redraw)
        if redraw:
            last.update(t=now, key=key)

    return progress


def int_at_least(minimum: int):
    """An argparse type: a whole number >= ``minimum``, with a message naming the form."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"expected a whole number >= {minimum}, got {text!r}") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"expected a whole number >= {minimum}, got {value}")
        return value

    return parse


def non_negative_float(text: str) -> float:
    """An argparse type: a finite number >= 0, with a message naming the form."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number >= 0, got {text!r}") from None
    if not 0.0 <= value < math.inf:
        raise argparse.ArgumentTypeError(f"expected a finite number >= 0, got {value}")
    return value


def positive_float(text: str) -> float:
    """An argparse type: a finite number > 0, with a message naming the form."""
    value = non_negative_float(text)
    if value == 0.0:
        raise argparse.ArgumentTypeError(f"expected a finite number > 0, got {value}")
    return value


_positive_int = int_at_least(1)
_seed = int_at_least(0)


def make_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m diagrams.cell", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scenario", default="default",
                   help="scenario name (models/scenarios/NAME.yaml) or a YAML path")
    p.add_argument("--pile", choices=sorted(PILE_ALIASES), help="pile type (paper Fig. 8)")
    p.add_argument("--parts", type=_positive_int, help="number of parts in the bin")
    p.add_argument("--user-parts", type=Path, help="directory of your own SDF/URDF/OBJ parts")
    p.add_argument("--cycles", type=_positive_int, help="successful picks before stopping")
    p.add_argument("--seed", type=_seed, help="random seed of everything")
    p.add_argument("--mode", choices=("known", "unknown"),
                   help="known: rods into the feeder; unknown: clear into the drop bin")
    p.add_argument("--planner", choices=("matched-filter", "antipodal"),
                   help="gripper-pose planner (default: the scenario's, matched-filter); "
                        "antipodal needs the 'bench' extra and --mode unknown")
    p.add_argument("--out", type=Path, default=Path("out"), help="output directory")
    p.add_argument("--meshcat", action="store_true", help="serve a live Meshcat viewer")
    p.add_argument("--max-time", type=float, default=120.0,
                   help="simulated-time budget of the run [s]")
    p.add_argument("--no-recording", action="store_true", help="skip recording.html")
    p.add_argument("--no-standby", action="store_true",
                   help="unknown mode: wait for each pose at home (known mode's default) "
                        "instead of moving to the standby pose "
                        "near the bin while vision works (as before session 8)")
    p.add_argument("--rigid-bins", action="store_true",
                   help="rigid bins (CellOptions.compliant_bins = False): rods rest on one "
                        "point per ring segment and the cell runs faster with rods awake "
                        "in the bin; a one-box part may spin (results/session24/README.md)")
    rings = p.add_mutually_exclusive_group()
    rings.add_argument("--ring-meshes", action="store_true",
                       help="the piston rods touch the bins through one mesh per ring, the "
                            "outline of its segments (CellOptions.ring_meshes; the default "
                            "with compliant bins since session 26): fewer contact polygons, "
                            "faster with rods awake in the bin (results/session25/, 26/)")
    rings.add_argument("--no-ring-meshes", action="store_true",
                       help="the piston rods touch the bins through their box segments, as "
                            "in sessions 1-25 (CellOptions.ring_meshes = False)")
    p.add_argument("--rearrangements", type=int_at_least(0),
                   help="known mode: outer-grasp rearrangements of the pile allowed when no "
                        "inner grasp is valid, before the run ends no_valid_pose "
                        "(CellOptions.rearrangements)")
    p.add_argument("--max-lever", type=non_negative_float, metavar="MM",
                   help="unknown mode: an outer grasp whose lever (G to the centroid of the "
                        "object's visible top along the jaws) exceeds MM is tried again at "
                        "the centroid, else rejected; 0: no check, as Algorithm 1 "
                        "(CellOptions.max_lever, default 40)")
    p.add_argument("--pad-modulus", type=positive_float, metavar="MPA",
                   help="the jaw pads' hydroelastic modulus [MPa] (CellOptions."
                        "jaw_pad_modulus); default: 3 in known mode, the gripper model's "
                        "10 in unknown mode")
    p.add_argument("--gripper", type=Path,
                   help="YAML of your gripper's GripperSpec fields (models/specs.py; e.g. "
                        "models/gripper/examples/long_jaws.yaml); default: the cell's")
    return p


def main(argv: list[str] | None = None) -> int:
    args = make_parser().parse_args(argv)
    from diagrams.user_gripper import rerun_with_gripper

    code = rerun_with_gripper(args.gripper, "diagrams.cell", argv)
    if code is not None:
        return code
    from diagrams.cell_run import options_from_args, run_cell
    from models.specs import GRIPPER

    try:
        options = options_from_args(args)
        if args.planner is not None:
            options = dataclasses.replace(options, planner=args.planner)
            options.validate()
        if options.planner == "antipodal":
            from systems.planner.antipodal_system import require_manipulation

            require_manipulation()
    except (ValueError, TypeError, FileNotFoundError, ImportError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    with tqdm(total=options.cycles, unit="pick", desc="cell", file=sys.stderr) as bar:
        progress = phase_progress(bar, 0.0 if sys.stderr.isatty() else LOG_PROGRESS_S)
        result = run_cell(options, args.out, max_time=args.max_time, progress=progress,
                          meshcat_live=args.meshcat, record=not args.no_recording)
    wall = time.perf_counter() - t0
    state = result.state
    cycles = list(state.records)
    totals = summarize(cycles, result.sim_time)
    totals.update(end=state.end.value if state.end is not EndReason.RUNNING else "time_budget",
                  wall_s=wall, real_time_factor=result.sim_time / wall if wall > 0 else None,
                  parts_accounted=result.accounting, floor_parts=result.floor_parts,
                  calibrations_refused=result.calibrations_refused)
    summary = {"scenario": args.scenario, "options": result.options_dict,
               "gripper": dataclasses.asdict(GRIPPER), "environment": environment(),
               "cycles": [c.to_json() for c in cycles], "totals": totals}
    (args.out / "summary.json").write_text(json.dumps(summary, indent=2, allow_nan=False))
    plot_timeline(cycles, args.out / "timeline.png")
    plot_jkl(cycles, result.jkl_threshold, args.out / "jkl.png")
    plot_convergence(cycles, result.f_Q, args.out / "convergence.png")
    plot_placement(cycles, args.out / "placement.png")
    rate = totals.get("success_rate")
    rate_text = "n/a" if rate is None or (isinstance(rate, float) and math.isnan(rate)) \
        else f"{100 * rate:.0f} %"
    rearranged = totals.get("rearrangements") or 0
    rearranged_text = f"{rearranged} rearranged, " if rearranged else ""
    print(f"{totals['attempts']} attempts, {totals['picks']} picks ({rate_text}), "
          f"{rearranged_text}end: {totals['end']}, sim {result.sim_time:.1f} s in "
          f"{wall:.1f} s wall; wrote {args.out}/summary.json"
          + ("" if args.no_recording else f" and {args.out}/recording.html"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
