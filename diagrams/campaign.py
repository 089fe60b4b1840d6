"""``python -m diagrams.campaign``: the paper's experiments as parallel, seeded campaigns.

Each trial is one seeded cell run (``diagrams.campaign_trial.run_trial``); trials run on
local spawned processes (``--workers``) or on a Ray cluster (``--ray-address ADDR``, or
``--ray-address local`` for a local Ray).  Results are appended to ``OUT/trials.jsonl`` as
they arrive, so ``--resume`` skips the seeds already done; ``trials.csv``, ``report.json``
(success rate with its Wilson 95 % interval, cycle-time, angle and placement statistics,
failures by cause, where every part ended) and the plots are rebuilt from it.

Experiments (paper Sec. IV):
  unknown-objects  the four pile types of Fig. 8 in turn (seed mod 4), outer grasps, parts
                   cleared into the drop bin; success per grasp attempt.
  bin-picking      piston rods, inner grasps, placed in the feeder; success per trial =
                   the rod seated in the feeder; the grasp-angle error of Sec. IV-B.
``--planner both`` runs the experiment with each planner (OUT/<planner>/) and writes
``OUT/comparison.json`` side by side.  ``--faults dropped_frames,slip=0.3,...`` injects the
named faults of ``systems.faults`` (rates optional).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path

from diagrams.campaign_stats import aggregate, write_csv, write_plots
from diagrams.campaign_trial import EXPERIMENTS, PLANNERS, CampaignError, TrialSettings
from diagrams.cell import int_at_least, non_negative_float
from diagrams.provenance import differences, environment
from diagrams.sleep import WAKE_RULES
from models.specs import GRIPPER, GripperSpec

CONFIG_FILE, TRIALS_FILE = "campaign.json", "trials.jsonl"




def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number > 0, got {text!r}") from None
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"expected a finite number > 0, got {value}")
    return value


def make_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m diagrams.campaign", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--experiment", required=True, choices=EXPERIMENTS)
    p.add_argument("--trials", type=int_at_least(1), required=True, help="seeded trials")
    p.add_argument("--workers", type=int_at_least(1), default=2, help="parallel trials")
    p.add_argument("--ray-address", default=None,
                   help="run on Ray: a cluster address (e.g. 'auto', 'ray://host:10001') "
                        "or 'local' for a local Ray with --workers CPUs")
    p.add_argument("--planner", choices=PLANNERS + ("both",), default="matched-filter")
    p.add_argument("--out", type=Path, default=Path("out/campaign"), help="output directory")
    p.add_argument("--seed", type=int_at_least(0), default=0, help="seed of the first trial")
    p.add_argument("--parts", type=int_at_least(1), default=6, help="parts per pile")
    p.add_argument("--picks", type=int_at_least(1), default=None,
                   help="successful picks per trial (default: all parts / 1 rod)")
    p.add_argument("--max-time", type=_positive_float, default=90.0,
                   help="simulated-time budget per trial [s]")
    p.add_argument("--timeout", type=_positive_float, default=900.0,
                   help="wall-time budget per trial [s]")
    p.add_argument("--faults", default="", help="name[=rate],... (see systems.faults)")
    p.add_argument("--rigid-bins", action="store_true",
                   help="rigid bins as before session 5 (CellOptions.compliant_bins = False: "
                   "a part resting on a bin touches it at one point per collision shape, so "
                   "a one-box part may spin; bin picking's rods rest, and its campaign runs "
                   "~1.5x faster: results/session24/README.md)")
    p.add_argument("--no-ring-meshes", action="store_true",
                   help="the piston rods touch the bins through their box segments, as "
                        "before session 26 (CellOptions.ring_meshes = False; rigid bins "
                        "have no ring meshes either)")
    p.add_argument("--no-standby", action="store_true",
                   help="the arm waits for each pose at home, as before session 8, also "
                        "in unknown mode (CellOptions.standby = False; known mode's default)")
    p.add_argument("--sleep-wake", choices=WAKE_RULES, default="radius",
                   help="the sleeper's wake rule (SleepConfig.wake, diagrams.sleep): "
                        "origin distances to G (default) or geometric proximity")
    p.add_argument("--rearrangements", type=int_at_least(0), default=None,
                   help="bin picking: outer-grasp rearrangements of the pile allowed per "
                        "trial when no inner grasp is valid (default: CellOptions')")
    p.add_argument("--max-lever", type=non_negative_float, default=None, metavar="MM",
                   help="unknown objects: reject outer grasps whose lever (G to the centroid "
                        "of the object's visible top along the jaws) exceeds MM [mm]; 0: no "
                        "check (default: CellOptions.max_lever)")
    p.add_argument("--gripper", type=Path,
                   help="YAML of your gripper's GripperSpec fields (models/specs.py); every "
                        "worker uses it (on a Ray cluster the file must exist on each node)")
    p.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE",
                   dest="cell_set",
                   help="set a CellOptions field for every trial, as benchmarks.cell --set "
                        "(e.g. jaw_pad_modulus=1e7 [Pa], sleep.rest_time=0.1, "
                        "compliant_bins=false); repeatable, applied after the other options")
    p.add_argument("--resume", action="store_true", help="continue the campaign in --out")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    return p


def load_trials(out: Path) -> list[dict]:
    """The trials recorded in ``out/trials.jsonl`` (the last record of a seed wins; a
    truncated last line, from a killed run, is ignored)."""
    path = out / TRIALS_FILE
    by_seed: dict[int, dict] = {}
    if path.exists():
        for line in path.read_text().splitlines():
            try:
                rec = json.loads(line)
            except json.JSONDecodeError:
                continue
            by_seed[rec["seed"]] = rec
    return [by_seed[s] for s in sorted(by_seed)]


def write_outputs(out: Path, experiment: str) -> dict:
    """Rebuild ``trials.csv``, ``report.json`` and the plots from ``trials.jsonl``."""
    trials = load_trials(out)
    report = aggregate(trials, experiment)
    write_csv(trials, out / "trials.csv")
    report["plots"] = [p.name for p in write_plots(trials, report, out)]
    (out / "report.json").write_text(json.dumps(report, indent=2))
    return report


def _config(args, planner: str, settings: TrialSettings) -> dict:
    return {"experiment": args.experiment, "planner": planner, "first_seed": args.seed,
            "settings": {k: getattr(settings, k) for k in settings.__dataclass_fields__},
            "gripper": dataclasses.asdict(GRIPPER)}


def run_campaign(experiment: str, seeds: list[int], settings: TrialSettings, out: Path,
                 workers: int = 2, ray_address: str | None = None, resume: bool = False,
                 progress: bool = True, config: dict | None = None) -> dict:
    """Run the trials of ``seeds`` not yet in ``out`` (with ``resume``) and return the
    report; ``ray_address`` None = local processes, "local" = a local Ray."""
    from diagrams.campaign_exec import run_local, run_ray

    settings.validate()
    out.mkdir(parents=True, exist_ok=True)
    config = config or {"experiment": experiment, "settings": settings.__dict__}
    cfg_path = out / CONFIG_FILE
    # compared as stored: JSON has lists where the dataclasses have tuples (the gripper's
    # boxes), so a resumed CLI campaign with the very same gripper was refused
    config = json.loads(json.dumps(config))
    if resume and cfg_path.exists():
        old = json.loads(cfg_path.read_text())
        # (campaigns started before a setting existed ran with its default)
        old_settings = {"sleep_wake": "radius", "cell_set": [], "ring_meshes": False,
                        **(old.get("settings") or {})}
        if old.get("experiment") != experiment or old_settings != config["settings"]:
            new_settings = config["settings"]
            changed = sorted(k for k in set(old_settings) | set(new_settings)
                             if old_settings.get(k) != new_settings.get(k))
            hint = (" (--no-ring-meshes for one started before session 26)"
                    if "ring_meshes" in changed else "")
            raise CampaignError(f"--resume: {out} holds a different campaign "
                                f"({old.get('experiment')}, {old.get('settings')}); "
                                f"it differs in {changed or ['experiment']}: pass the "
                                f"options it was started with{hint}")
        default = dataclasses.asdict(GripperSpec())  # campaigns before --gripper
        if old.get("gripper", default) != config.get("gripper", default):
            raise CampaignError(f"--resume: {out} was run with another gripper "
                                f"({old.get('gripper', default)}); pass the same --gripper")
        changed = differences(old.get("environment"), environment())
        if changed:  # the trials stay valid, but the same seed need not give the same run
            print(f"warning: --resume on another machine or packages than {out} was started "
                  f"on ({'; '.join(changed)}): seeds done here may differ from a run there",
                  file=sys.stderr)
            config = {**config, "environment_started": old.get("environment")}
    elif not resume and (out / TRIALS_FILE).exists():
        raise CampaignError(f"{out} already holds a campaign: pass --resume or a new --out")
    cfg_path.write_text(json.dumps({**config, "environment": environment()}, indent=2))
    done = {t["seed"] for t in load_trials(out)}
    tasks = [(experiment, s, settings) for s in seeds if s not in done]
    from tqdm import tqdm

    bar = tqdm(total=len(seeds), initial=len(seeds) - len(tasks), unit="trial",
               desc=experiment, file=sys.stderr, disable=not progress)
    ok = [0, 0]

    def on_result(rec: dict) -> None:
        with open(out / TRIALS_FILE, "a") as f:
            f.write(json.dumps(rec) + "\n")
        ok[0] += rec.get("successes", 0)
        ok[1] += rec.get("attempts", 0)
        bar.update(1)
        bar.set_postfix_str(f"seed {rec['seed']} {rec['status']}, picks {ok[0]}/{ok[1]}")

    try:
        if ray_address is None:
            run_local(tasks, workers, on_result)
        else:
            run_ray(tasks, workers, on_result, None if ray_address == "local" else ray_address)
    finally:
        bar.close()
    return write_outputs(out, experiment)


COMPARED = ("success_rate", "success_ci95", "attempts", "planner_ms", "cycle_time_s",
            "trials_by_status")


def compare(reports: dict[str, dict]) -> dict:
    """Side by side: success, planning time, cycle time of each planner's campaign."""
    return {planner: {k: r.get(k) for k in COMPARED} for planner, r in reports.items()}


def main(argv: list[str] | None = None) -> int:
    args = make_parser().parse_args(argv)
    from diagrams.user_gripper import rerun_with_gripper

    code = rerun_with_gripper(args.gripper, "diagrams.campaign", argv)
    if code is not None:
        return code
    planners = PLANNERS if args.planner == "both" else (args.planner,)
    seeds = list(range(args.seed, args.seed + args.trials))
    reports = {}
    t0 = time.perf_counter()
    try:
        for planner in planners:
            settings = TrialSettings(n_parts=args.parts, picks=args.picks,
                                     max_time=args.max_time, timeout_s=args.timeout,
                                     planner=planner, faults=args.faults,
                                     compliant_bins=not args.rigid_bins,
                                     ring_meshes=False if args.no_ring_meshes else None,
                                     standby=False if args.no_standby else None,
                                     rearrangements=args.rearrangements,
                                     max_lever_mm=args.max_lever,
                                     sleep_wake=args.sleep_wake,
                                     cell_set=tuple(args.cell_set))
            out = args.out / planner if len(planners) > 1 else args.out
            reports[planner] = run_campaign(
                args.experiment, seeds, settings, out, args.workers, args.ray_address,
                args.resume, not args.no_progress, _config(args, planner, settings))
    except ValueError as error:  # CampaignError, FaultConfigError
        print(f"error: {error}", file=sys.stderr)
        return 2
    if len(planners) > 1:
        (args.out / "comparison.json").write_text(json.dumps(compare(reports), indent=2))
    for planner, r in reports.items():
        rate = r["success_rate"]
        lo, hi = r["success_ci95"]
        rate_text = ("n/a" if rate is None
                     else f"{100 * rate:.1f} % [{100 * lo:.1f}, {100 * hi:.1f}]")
        # the success rate's n: grasp attempts (unknown objects), trials (bin picking)
        of = ("of trials seat a rod" if args.experiment == "bin-picking"
              else "of grasp attempts succeed")
        print(f"{args.experiment} ({planner}): {r['trials']} trials, {r['grasp_attempts']} "
              f"grasp attempts; {r['successes']} of {r['attempts']} ({rate_text}) {of}; "
              f"failed attempts {r['failures']}")
        angle = r.get("angle_error_deg") or {}
        if angle.get("n"):
            lo, hi = angle["mean_ci95"]
            print(f"  grasp-angle error: mean {angle['mean']:.3f} deg [{lo:.3f}, {hi:.3f}] "
                  f"(95 % bootstrap) over {angle['n']} estimates")
    print(f"wall {time.perf_counter() - t0:.0f} s; wrote {args.out}/")
    return 0


if __name__ == "__main__":
    sys.exit(main())
