"""Two campaigns over the same seeds, side by side and paired by seed:
``python -m diagrams.campaign_compare A B [--out FILE.json]``.

A and B are campaign output directories (``diagrams.campaign --out``) or their
``trials.jsonl`` files, of one experiment.  Over the seeds both ran (ok trials only):

* each campaign's report on those seeds (``diagrams.campaign_stats.aggregate``: success
  with its Wilson 95 % interval, attempts, failures by cause, the grasp-angle error with its
  bootstrap interval), its simulated and CPU time and their ratio (``cpu_rtf``);
* ``speedup_b_over_a``: the median over the seeds of A's CPU per simulated second over B's
  (> 1: B runs faster), with each seed's figure.  It compares the code only when both
  campaigns ran side by side on one machine: the host's speed varies from day to day;
* which seeds ran alike: the same outcome of every attempt (success and failure cause) and
  as many grasp-angle estimates.  On those, B's estimates minus A's, paired in order: mean
  with its bootstrap 95 % interval, and median.  The other seeds ran differently (a change
  of physics or timing reshuffles chaotic piles): their means are listed apart, because a
  difference there mixes the change with other grasps.

Prints one JSON object (and writes it to ``--out`` if given); ``--plot FILE.png`` draws
the speed-up and the paired angle differences per seed.  Bad input (a missing file, a
line that is not a trial record, two experiments, no common seed) is an error that names
it, exit status 2.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from pathlib import Path

from diagrams.campaign_stats import aggregate, mean_interval

TRIALS_FILE = "trials.jsonl"
REPORT_KEYS = ("successes", "attempts", "success_rate", "success_ci95", "grasp_attempts",
               "failures", "ends", "angle_error_deg", "cycle_time_s", "placement_error_mm")
REQUIRED = ("experiment", "seed", "status", "attempts", "success", "failure",
            "angle_error_deg", "sim_time", "cpu_s")


class CompareError(ValueError):
    """Campaign records that cannot be compared."""


def load(source: str | Path) -> dict[int, dict]:
    """Seed -> trial record of the campaign at ``source`` (a directory holding
    ``trials.jsonl``, or the file).  The last record of a seed wins, as in
    ``diagrams.campaign.load_trials``; a truncated last line (a killed run) is skipped."""
    path = Path(source)
    if path.is_dir():
        path = path / TRIALS_FILE
    if not path.is_file():
        raise CompareError(f"no campaign records at {source}: expected a campaign directory "
                           f"holding {TRIALS_FILE}, or that file")
    lines = path.read_text().splitlines()
    out: dict[int, dict] = {}
    for i, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        try:
            rec = json.loads(line)
        except json.JSONDecodeError:
            if i == len(lines):
                continue  # a truncated last line
            raise CompareError(f"{path}:{i} is not JSON") from None
        missing = [k for k in REQUIRED if not isinstance(rec, dict) or k not in rec]
        if missing:
            raise CompareError(f"{path}:{i} is not a trial record: it lacks {missing}")
        out[int(rec["seed"])] = rec
    if not out:
        raise CompareError(f"{path} holds no trial records")
    return out


def _estimates(trial: dict) -> list[float]:
    return [float(x) for x in trial["angle_error_deg"] if x is not None]


def ran_alike(a: dict, b: dict) -> bool:
    """The same outcome of every attempt (success and failure cause, in order) and as many
    grasp-angle estimates."""
    return (list(a["success"]) == list(b["success"])
            and [f.split(":", 1)[0] for f in a["failure"]]
            == [f.split(":", 1)[0] for f in b["failure"]]
            and len(_estimates(a)) == len(_estimates(b)))


def _side(trials: list[dict], experiment: str) -> dict:
    try:
        report = aggregate(trials, experiment)
    except KeyError as error:
        raise CompareError(f"a trial record lacks {error} (not a diagrams.campaign record "
                           "of this version?)") from None
    sim = sum(t["sim_time"] for t in trials)
    cpu = sum(t["cpu_s"] for t in trials)
    out = {k: report.get(k) for k in REPORT_KEYS}
    if "all_seated" in report:
        out["all_seated"] = report["all_seated"]
    out.update(trials=len(trials), sim_s=round(sim, 1), cpu_s=round(cpu, 1),
               cpu_rtf=round(sim / cpu, 3) if cpu > 0 else None)
    return out


def _mean_ci(values: list[float]) -> dict:
    if not values:
        return {"n": 0, "mean": None, "mean_ci95": None, "median": None}
    lo, hi = mean_interval(values)
    return {"n": len(values), "mean": round(statistics.fmean(values), 4),
            "mean_ci95": [round(lo, 4), round(hi, 4)],
            "median": round(statistics.median(values), 4)}


def compare(a: dict[int, dict], b: dict[int, dict]) -> dict:
    """The comparison of two campaigns' records (seed -> trial), over their common seeds."""
    experiments = {t["experiment"] for t in (*a.values(), *b.values())}
    if len(experiments) != 1:
        raise CompareError(f"the campaigns ran different experiments: {sorted(experiments)}")
    (experiment,) = experiments
    common = sorted(set(a) & set(b))
    if not common:
        raise CompareError(f"no seed in common: A ran {min(a)}-{max(a)}, "
                           f"B ran {min(b)}-{max(b)}")
    ok = [s for s in common if a[s]["status"] == "ok" and b[s]["status"] == "ok"]
    not_ok = [s for s in common if s not in ok]
    alike = [s for s in ok if ran_alike(a[s], b[s])]
    differ = [s for s in ok if s not in alike]
    diffs = [y - x for s in alike for x, y in zip(_estimates(a[s]), _estimates(b[s]))]
    per_seed = {s: round((a[s]["cpu_s"] / a[s]["sim_time"])
                         / (b[s]["cpu_s"] / b[s]["sim_time"]), 3)
                for s in ok if a[s]["sim_time"] > 0 and b[s]["sim_time"] > 0
                and a[s]["cpu_s"] > 0 and b[s]["cpu_s"] > 0}
    return {
        "experiment": experiment,
        "seeds": {"common": len(common), "first": common[0], "last": common[-1],
                  "ok_in_both": len(ok), "not_ok": not_ok,
                  "only_in_a": len(set(a) - set(b)), "only_in_b": len(set(b) - set(a))},
        "a": _side([a[s] for s in ok], experiment),
        "b": _side([b[s] for s in ok], experiment),
        "speedup_b_over_a": {"median": (round(statistics.median(per_seed.values()), 3)
                                        if per_seed else None),
                             "per_seed": per_seed},
        "alike_seeds": len(alike),
        "differ_seeds": differ,
        "paired_angle_error_deg_b_minus_a": _mean_ci(diffs),
        "differ_angle_error_deg": {
            "a": _mean_ci([x for s in differ for x in _estimates(a[s])]),
            "b": _mean_ci([x for s in differ for x in _estimates(b[s])])},
    }


def write_plot(result: dict, a: dict[int, dict], b: dict[int, dict], path: Path) -> Path:
    """``path`` (PNG): per seed B's CPU speed-up over A, and per seed that ran alike B's
    grasp-angle errors minus A's (the seeds that ran differently marked apart)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 5.2), sharex=True)
    speed = result["speedup_b_over_a"]["per_seed"]
    seeds = sorted(speed)
    top.bar(seeds, [speed[s] for s in seeds], color="tab:blue")
    top.axhline(1.0, color="0.3", lw=0.8)
    median = result["speedup_b_over_a"]["median"]
    if median is not None:
        top.axhline(median, color="tab:orange", lw=1.2, label=f"median {median:.3f}")
        top.legend(loc="upper right", fontsize=8)
    top.set_ylabel("speed-up B / A [-]")
    top.set_title(f"{result['experiment']}: B against A over {result['seeds']['common']} "
                  "common seeds")
    differ = set(result["differ_seeds"])
    xs, ys, xd, yd = [], [], [], []
    for s in sorted(set(a) & set(b)):
        if a[s]["status"] != "ok" or b[s]["status"] != "ok":
            continue
        ea, eb = _estimates(a[s]), _estimates(b[s])
        if s in differ:
            if ea and eb:
                xd.append(s)
                yd.append(statistics.fmean(eb) - statistics.fmean(ea))
        else:
            xs += [s] * len(ea)
            ys += [y - x for x, y in zip(ea, eb)]
    bottom.axhline(0.0, color="0.3", lw=0.8)
    paired = result["paired_angle_error_deg_b_minus_a"]
    bottom.scatter(xs, ys, s=14, color="tab:green",
                   label=f"ran alike: paired, mean {paired['mean']:+.3f} deg"
                   if paired["mean"] is not None else "ran alike")
    if xd:
        bottom.scatter(xd, yd, s=22, marker="x", color="tab:red",
                       label="ran differently: mean B - mean A (not paired)")
    bottom.legend(loc="upper right", fontsize=8)
    bottom.set_xlabel("seed")
    bottom.set_ylabel("angle error B - A [deg]")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m diagrams.campaign_compare",
        description="Two campaigns of one experiment over the same seeds, side by side and "
                    "paired by seed: each one's report, the CPU speed-up per seed, the seeds "
                    "that ran alike and their paired grasp-angle difference.")
    ap.add_argument("a", help="campaign A: its output directory or trials.jsonl")
    ap.add_argument("b", help="campaign B: its output directory or trials.jsonl")
    ap.add_argument("--out", type=Path, metavar="FILE.json",
                    help="also write the JSON object to this file")
    ap.add_argument("--plot", type=Path, metavar="FILE.png",
                    help="also plot the speed-up and the paired angle differences per seed")
    args = ap.parse_args(argv)
    try:
        a, b = load(args.a), load(args.b)
        out = compare(a, b)
    except CompareError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    if args.plot:
        write_plot(out, a, b, args.plot)
    out = {"a_source": str(args.a), "b_source": str(args.b), **out}
    text = json.dumps(out, indent=1)
    if args.out:
        args.out.write_text(text + "\n")
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
