"""Cell benchmark (issue 6 section 5): ``python -m benchmarks.cell`` prints one JSON object.

Runs ``diagrams.cell_run.run_cell`` on a small pile in known mode (piston rods, inner
grasps, inertial estimation on the excited transfer, into the feeder) and in unknown mode
(outer grasps into the drop bin), a few successful picks each, and reads the supervisor's
records (``systems.supervisor.records.summarize``).  Figures (wall clock; provisional on
a shared machine):

  * ``rtf``: real-time factor of the full cell, Kinect rendering included (every
    acquisition renders n_average depth frames): simulated time / wall time of the
    simulation loop (from the first progress report, i.e. after building the Diagram and
    the pile, to the end), pooled over both modes; ``rtf_with_build`` includes the build.
    No Meshcat recording unless ``--record``.
  * ``rtf_held`` / ``rtf_free`` / ``rtf_by_phase``: the same per supervisor phase (0.1 s
    chunks of simulated time, each counted to the phase at its end), pooled over the
    phases with a part between the jaws (``HELD_PHASES``) and over the others: where the
    wall time goes.
  * ``cycle_s_median``: pick-to-pick cycle time, median over the successful picks of both
    modes (``CycleRecord.cycle_s``: start of an attempt to the next attempt's start).
  * ``dead_time_s_median``: robot idle waiting for vision, median over all pick attempts
    (the known mode's rearrangements of the pile are not attempts: each mode's entry lists
    their count and waits, ``rearrangements`` and ``rearrangement_dead_time_s``);
    ``dead_time_s_median_after_first`` leaves out each run's first attempt (its image
    cannot be hidden behind any motion: the run starts with it, n/30 s + the planner
    budget), i.e. the pipeline's steady state, and ``first_attempt_dead_time_s`` lists
    those first waits.  With ``--quick`` (one pick per mode) there is usually no later
    attempt: use the default (two picks per mode) for the steady state.
  * ``transfer_lengthening_pct``: how much longer the excited transfer (estimation
    trajectory with the cell's excitation, ``diagrams.station.cell_excitation``, fitted
    into the plain transfer by the OTG) is than the plain one, on the typical
    bin-to-feeder transfer of ``benchmarks.motion`` (the OTG at 0.7 of the RX60's limits,
    ``PrimitiveConfig.transfer_limit_scale``), with
    the amplitudes that fitted.  The cell's measured transfer phases are reported per mode
    beside it (known and unknown mode go to different places, so they are not a
    like-for-like pair), and the median duration of every phase (``phase_s_median``).

``--runs N`` repeats the benchmark in fresh processes and reports medians, and
``--compare FIELD=VALUE`` runs a variant alternately with the base and reports the ratios
(``benchmarks.cell_repeat``).

A mode whose run raises is reported under ``errors`` with the exception (and the process
exits 1): the failure stays visible.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
import traceback
from dataclasses import asdict, is_dataclass

import numpy as np

from diagrams.cell_overrides import parse_overrides  # noqa: F401 (benchmarks.cell's --set)
from diagrams.cell_run import run_cell
from diagrams.pile import PileConfig
from diagrams.station import CellOptions
from systems.supervisor.records import summarize
from systems.supervisor.state import EndReason

MODES = {  # mode -> pile type (known mode picks piston rods, paper Sec. IV-B)
    "known": "piston_rods",
    "unknown": "mix",
}


def transfer_lengthening() -> dict:
    """Plain vs excited typical transfer, planned by the OTG (``benchmarks.motion``)."""
    from dataclasses import replace

    from benchmarks.motion import _run, typical_cycle
    from diagrams.station import cell_excitation
    from systems.motion.otg_core import MotionLimits, OtgPlanner

    limits = MotionLimits.from_spec()
    planner = OtgPlanner(limits)
    cycle = typical_cycle()
    q_start = cycle["depart"].q_end
    target = cycle["transfer"].targets(0)[0]
    plain = len(_run(planner, q_start, [target])) * planner.dt
    exc = cell_excitation(limits)
    excited_target = replace(target, excitation=exc)
    excited = len(_run(planner, q_start, [excited_target])) * planner.dt
    fitted = planner.excitation_of(np.r_[q_start, np.zeros(12)], excited_target)
    return {"transfer_s": round(plain, 3), "transfer_excited_s": round(excited, 3),
            "transfer_lengthening_pct": round(100.0 * (excited - plain) / plain, 1),
            "excitation_amplitude_rad": [round(a, 4) for a in fitted.amplitude],
            "excitation_frequency_hz": list(exc.frequency)}


def mode_options(mode: str, n_parts: int, cycles: int, seed: int,
                 overrides: dict | None = None) -> CellOptions:
    """The CellOptions of one benchmark mode: its pile of ``n_parts``, ``cycles`` picks,
    ``seed`` for everything, and ``overrides`` (``--set``) on top."""
    return CellOptions(pile=PileConfig(pile_type=MODES[mode], n_parts=n_parts,
                                       random_seed=seed),
                       mode=mode, cycles=cycles, random_seed=seed, **(overrides or {}))


def run_mode(mode: str, n_parts: int, cycles: int, max_time: float, seed: int,
             record: bool, out=None, last: dict | None = None,
             overrides: dict | None = None) -> dict:
    """One ``run_cell``; the records, the summary and the wall times.  ``last`` (if
    given) is kept up to date with the latest progress report (t, phase, picks);
    ``overrides`` replace CellOptions fields (``--set``)."""
    options = mode_options(mode, n_parts, cycles, seed, overrides)
    first: list[tuple[float, float, float]] = []
    chunks: list[tuple[str, float, float]] = []  # (phase at the chunk's end, sim, wall)
    mark = [0.0, 0.0]

    def progress(t, state):
        now = time.perf_counter()
        if not first:
            first.append((t, now, time.process_time()))
        else:
            chunks.append((state.phase.value, t - mark[0], now - mark[1]))
        mark[:] = [t, now]
        if last is not None:
            last.update(t=round(t, 3), phase=state.phase.value, vision=state.vision.value,
                        picks=state.successes, attempts=len(state.records))

    t0 = time.perf_counter()
    result = run_cell(options, out, max_time=max_time, progress=progress, record=record)
    wall = time.perf_counter() - t0
    cpu_end = time.process_time()
    t_first, w_first, c_first = first[0] if first else (0.0, t0, cpu_end)
    loop_wall = max(t0 + wall - w_first, 1e-9)
    loop_cpu = max(cpu_end - c_first, 1e-9)
    summary = summarize(list(result.state.records), result.sim_time)
    # the pick attempts (a rearrangement of the pile is not one: counted, its wait listed)
    cycles_done = [c for c in result.state.records if c.kind == "pick"]
    rearranged = [c for c in result.state.records if c.kind != "pick"]
    transfers = [p.duration for c in cycles_done for p in c.phases if p.name == "transfer"]
    phase_s: dict[str, list[float]] = {}
    for c in cycles_done:
        if c.success:
            for p in c.phases:
                if p.resource == "robot":
                    phase_s.setdefault(p.name, []).append(p.duration)
    return {
        "mode": mode, "pile": MODES[mode], "n_parts": n_parts,
        "end": (result.state.end.value if result.state.end is not EndReason.RUNNING
                else "time_budget"),
        "sim_time_s": round(result.sim_time, 3), "wall_s": round(wall, 1),
        "loop_sim_s": result.sim_time - t_first, "loop_wall_s": loop_wall,
        "rtf": round((result.sim_time - t_first) / loop_wall, 3),
        "loop_cpu_s": loop_cpu,
        "cpu_rtf": round((result.sim_time - t_first) / loop_cpu, 3),
        "summary": summary,
        "cycle_s": [round(c.cycle_s, 3) for c in cycles_done if c.success],
        "dead_time_s": [round(c.dead_time_s, 3) for c in cycles_done],
        "rearrangements": len(rearranged),
        "rearrangement_dead_time_s": [round(c.dead_time_s, 3) for c in rearranged],
        "transfer_phase_s": [round(x, 3) for x in transfers],
        "phase_s_median": {k: _median(v) for k, v in phase_s.items()},
        "chunks": chunks,
        "accounting": {k: (len(v) if isinstance(v, list) else v)
                       for k, v in result.accounting.items()},
    }


# the robot phases with a part between the jaws (inner grasps: the rod in the open jaws)
HELD_PHASES = ("grasp", "depart", "transfer", "place", "release")


def rtf_by_phase(chunks) -> dict:
    """Real-time factor per supervisor phase, from the progress reports' chunks (0.1 s of
    simulated time each, counted to the phase at the chunk's end), and pooled over the
    phases with a part between the jaws (``held``) and the others (``free``)."""
    def entry(rows):
        sim, wall = sum(r[1] for r in rows), sum(r[2] for r in rows)
        return {"sim_s": round(sim, 2), "wall_s": round(wall, 2),
                "rtf": round(sim / wall, 3) if wall > 0 else None}

    phases = sorted({c[0] for c in chunks})
    return {"by_phase": {p: entry([c for c in chunks if c[0] == p]) for p in phases},
            "held": entry([c for c in chunks if c[0] in HELD_PHASES]),
            "free": entry([c for c in chunks if c[0] not in HELD_PHASES])}


def _median(values):
    values = [v for v in values if v is not None and np.isfinite(v)]
    return round(float(np.median(values)), 3) if values else None


def run(n_parts: int = 4, cycles: int = 2, max_time: float = 60.0, seed: int = 0,
        record: bool = False, modes=tuple(MODES), overrides: dict | None = None) -> dict:
    load_before = [round(x, 2) for x in os.getloadavg()]
    rows, errors = {}, {}
    for mode in modes:
        last: dict = {}
        try:
            rows[mode] = run_mode(mode, n_parts, cycles, max_time, seed, record, last=last,
                                  overrides=overrides)
        except Exception as error:  # noqa: BLE001 -- reported, never hidden
            errors[mode] = {"error": f"{type(error).__name__}: {error}",
                            "last_progress": last,
                            "where": traceback.format_exc(limit=-3).strip().splitlines()[-5:]}
            print(f"benchmarks.cell: {mode} mode failed: {type(error).__name__}: {error}",
                  file=sys.stderr)
    loop_sim = sum(r["loop_sim_s"] for r in rows.values())
    loop_wall = sum(r["loop_wall_s"] for r in rows.values())
    loop_cpu = sum(r["loop_cpu_s"] for r in rows.values())
    total_sim = sum(r["sim_time_s"] for r in rows.values())
    total_wall = sum(r["wall_s"] for r in rows.values())
    for r in rows.values():
        r["loop_sim_s"], r["loop_wall_s"] = round(r["loop_sim_s"], 3), round(r["loop_wall_s"], 1)
        r["loop_cpu_s"] = round(r["loop_cpu_s"], 1)
    lengthening = transfer_lengthening()
    phases = rtf_by_phase([c for r in rows.values() for c in r["chunks"]])
    for r in rows.values():
        r["rtf_by_phase"] = rtf_by_phase(r.pop("chunks"))
    return {
        "rtf": round(loop_sim / loop_wall, 3) if loop_wall > 0 else None,
        "rtf_with_build": round(total_sim / total_wall, 3) if total_wall > 0 else None,
        "cpu_rtf": round(loop_sim / loop_cpu, 3) if loop_cpu > 0 else None,
        # where the wall time goes: the phases with a part between the jaws against the rest
        "rtf_held": phases["held"]["rtf"], "rtf_free": phases["free"]["rtf"],
        "rtf_by_phase": phases["by_phase"],
        "cycle_s_median": _median([x for r in rows.values() for x in r["cycle_s"]]),
        "dead_time_s_median": _median([x for r in rows.values() for x in r["dead_time_s"]]),
        "dead_time_s_median_after_first": _median(
            [x for r in rows.values() for x in r["dead_time_s"][1:]]),
        "first_attempt_dead_time_s": [r["dead_time_s"][0] for r in rows.values()
                                      if r["dead_time_s"]],
        "transfer_lengthening_pct": lengthening["transfer_lengthening_pct"],
        "transfer_planned_s": lengthening,
        "by_mode": {m: {"picks": r["summary"]["picks"], "attempts": r["summary"]["attempts"],
                        "cycle_s_median": _median(r["cycle_s"]),
                        "dead_time_s_median": _median(r["dead_time_s"]),
                        "transfer_phase_s_median": _median(r["transfer_phase_s"]),
                        "phase_s_median": r["phase_s_median"],
                        "rtf": r["rtf"], "rtf_held": r["rtf_by_phase"]["held"]["rtf"],
                        "rtf_free": r["rtf_by_phase"]["free"]["rtf"],
                        "end": r["end"]} for m, r in rows.items()},
        "modes": rows,
        "errors": errors,
        "settings": {"n_parts": n_parts, "cycles": cycles, "max_time_s": max_time,
                     "random_seed": seed, "meshcat_recording": record,
                     "cell_options": {k: (asdict(v) if is_dataclass(v) else v)
                                      for k, v in (overrides or {}).items()},
                     "piles": {m: MODES[m] for m in modes}},
        "machine": {"nproc": os.cpu_count(), "load_average_before": load_before,
                    "load_average_after": [round(x, 2) for x in os.getloadavg()],
                    "note": "shared machine, timings provisional"},
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.cell",
                                 description=__doc__.splitlines()[0])
    ap.add_argument("--parts", type=int, default=4, help="parts in each pile")
    ap.add_argument("--cycles", type=int, default=2, help="successful picks per mode")
    ap.add_argument("--max-time", type=float, default=60.0,
                    help="simulated-time budget per mode [s]")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--mode", choices=tuple(MODES), action="append",
                    help="run only this mode (repeatable); default: both")
    ap.add_argument("--record", action="store_true", help="also record Meshcat")
    ap.add_argument("--quick", action="store_true",
                    help="1 pick per mode, 4 parts, 30 s budget")
    ap.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE",
                    help="set a CellOptions field (e.g. lazy_render=false, "
                         "sleep.rest_time=0.1, jaw_pad_modulus=1e7 [Pa]), for "
                         "side-by-side runs; repeatable")
    ap.add_argument("--runs", type=int, default=1, metavar="N",
                    help="run N times, each in a fresh process, and report the medians and "
                         "every run (benchmarks.cell_repeat); default 1: one run, as it is")
    ap.add_argument("--compare", action="append", default=[], metavar="FIELD=VALUE",
                    help="a variant (--set's forms, repeatable: all of them together) run "
                         "alternately with the base, --runs times each; reports both and "
                         "the ratios variant / base")
    args = ap.parse_args(argv)
    try:
        overrides = parse_overrides(args.set)
        parse_overrides(args.set + args.compare)
    except ValueError as error:
        ap.error(str(error).replace("--set", "--set/--compare") if args.compare
                 else str(error))
    if args.parts < 1 or args.cycles < 1 or not args.max_time > 0:
        ap.error("--parts and --cycles must be >= 1 and --max-time > 0")
    if args.runs < 1:
        ap.error(f"--runs must be >= 1, got {args.runs}")
    if args.runs > 1 or args.compare:
        from benchmarks.cell_repeat import repeat  # noqa: PLC0415

        child = ["--parts", str(args.parts), "--cycles", str(args.cycles),
                 "--max-time", repr(args.max_time), "--seed", str(args.seed)]
        child += [a for m in (args.mode or []) for a in ("--mode", m)]
        child += (["--record"] if args.record else []) + (["--quick"] if args.quick else [])
        child += [a for item in args.set for a in ("--set", item)]
        out = repeat(child, args.runs, args.compare)
        print(json.dumps(out))
        return 1 if out["errors"] else 0
    # (4 parts: the unknown mode's 3-part mix pile of seed 0 has no valid pose)
    n_parts, cycles, max_time = ((4, 1, 30.0) if args.quick
                                 else (args.parts, args.cycles, args.max_time))
    out = run(n_parts, cycles, max_time, args.seed, args.record,
              tuple(args.mode) if args.mode else tuple(MODES), overrides)
    print(json.dumps(out))
    return 1 if out["errors"] else 0


if __name__ == "__main__":
    sys.exit(main())
