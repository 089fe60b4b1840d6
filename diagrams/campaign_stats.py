"""Aggregate campaign trials: success with a Wilson 95 % interval, cycle-time, angle and
placement statistics, failure causes, part accounting; ``trials.csv``; plots."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

Z95 = 1.959963984540054  # two-sided 95 % normal quantile


def wilson_interval(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (n = 0: the whole [0, 1])."""
    if n < 0 or not 0 <= successes <= n:
        raise ValueError(f"need 0 <= successes <= n, got successes={successes}, n={n}")
    if n == 0:
        return 0.0, 1.0
    p = successes / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return max(0.0, centre - half), min(1.0, centre + half)


BOOTSTRAP_RESAMPLES = 4000
BOOTSTRAP_SEED = 0  # fixed: the same values in the same order give the same interval


def mean_interval(v: np.ndarray, resamples: int = BOOTSTRAP_RESAMPLES) -> tuple[float, float]:
    """95 % percentile-bootstrap interval of the mean of ``v`` (deterministic: a fixed seed).

    How far a campaign's mean (e.g. the grasp-angle error over 50 trials) may be from the
    mean of many more trials; 1 value: that value twice."""
    v = np.asarray(v, dtype=float)
    if v.size == 0:
        raise ValueError("mean_interval needs at least one value")
    if v.size == 1:
        return float(v[0]), float(v[0])
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    chunk = 500  # resamples at a time: memory stays ~500 n values for big campaigns
    means = np.concatenate([v[rng.integers(0, v.size, size=(min(chunk, resamples - i),
                                                            v.size))].mean(axis=1)
                            for i in range(0, resamples, chunk)])
    lo, hi = np.percentile(means, [2.5, 97.5])
    return float(lo), float(hi)


def describe(values) -> dict:
    """n, mean (with its 95 % bootstrap interval ``mean_ci95``), std, median, p10, p90,
    min, max of the finite values (None when empty)."""
    v = np.array([x for x in values if x is not None and math.isfinite(x)], dtype=float)
    if v.size == 0:
        return {"n": 0, "mean": None, "mean_ci95": None, "std": None, "median": None,
                "p10": None, "p90": None, "min": None, "max": None}
    return {"n": int(v.size), "mean": float(v.mean()), "mean_ci95": list(mean_interval(v)),
            "std": float(v.std(ddof=0)), "median": float(np.median(v)),
            "p10": float(np.percentile(v, 10)), "p90": float(np.percentile(v, 90)),
            "min": float(v.min()), "max": float(v.max())}


def _count(items) -> dict[str, int]:
    out: dict[str, int] = {}
    for it in items:
        out[it] = out.get(it, 0) + 1
    return dict(sorted(out.items()))


def part_type(instance: str) -> str:
    """"part_03_nut_steel" -> "nut_steel" (diagrams.pile.instance_name)."""
    head, _, rest = instance.partition("_")
    num, _, name = rest.partition("_")
    return name if head == "part" and num.isdigit() and name else instance


def _ok(trials):
    return [t for t in trials if t["status"] == "ok"]


def seated_in_feeder(trial: dict) -> bool:
    """Bin picking: the trial's successful picks all ended in the feeder (and >= 1)."""
    dest = [d for d, s in zip(trial["destination"], trial["success"]) if s]
    return bool(dest) and all(d == "feeder" for d in dest)


def aggregate(trials: list[dict], experiment: str) -> dict:
    """The campaign report (``report.json``) from its trial records."""
    ok = _ok(trials)
    if experiment == "bin-picking":  # a trial succeeds when its rod is seated in the feeder
        n = sum(1 for t in trials if t["status"] != "not_available")
        k = sum(1 for t in ok if seated_in_feeder(t))
    else:  # per grasp attempt (paper: 95.4 % of 261 attempts)
        n = sum(t["attempts"] for t in ok) + sum(1 for t in trials if t["status"] not in
                                                 ("ok", "not_available"))
        k = sum(t["successes"] for t in ok)
    lo, hi = wilson_interval(k, n)
    refused = [int(t.get("calibrations_refused", 0) or 0) for t in trials]
    # by cause: the failure's name before its detail ("unreachable pose: pre-grasp ..." ->
    # "unreachable pose"); trials.csv keeps the whole text
    failures = _count([f.split(":", 1)[0] for t in ok
                       for f, s in zip(t["failure"], t["success"]) if not s and f]
                      + [f"trial_{t['status']}" for t in trials if t["status"] != "ok"])
    succ = [(t, i) for t in ok for i, s in enumerate(t["success"]) if s]
    by_pile: dict[str, dict] = {}
    for t in ok:
        b = by_pile.setdefault(t["pile_type"], {"attempts": 0, "successes": 0, "trials": 0})
        b["attempts"] += t["attempts"]
        b["successes"] += t["successes"]
        b["trials"] += 1
    for b in by_pile.values():
        b["success_rate"] = b["successes"] / b["attempts"] if b["attempts"] else None
    places = ("bin", "feeder", "rejected", "drop_bin", "gripper", "lost")
    accounting = dict.fromkeys(places, 0) | {"total": 0}
    lost = []
    # ok trials, and trials stopped by an error or their time budget whose last completed
    # step was read (diagrams.campaign_trial._fill_partial)
    def accounted(t):
        return t["status"] == "ok" or bool(t.get("accounting"))

    for t in filter(accounted, trials):
        a = t["accounting"] or {}
        for key in places:
            accounting[key] += len(a.get(key, []))
        accounting["total"] += int(a.get("total", 0))
        lost += [dict(item, seed=t["seed"]) for item in a.get("lost", [])]
    events = [dict(e, seed=t["seed"]) for t in ok for e in t.get("fault_events", [])]
    report = {
        "experiment": experiment,
        "trials": len(trials),
        "trials_by_status": _count(t["status"] for t in trials),
        "attempts": n,  # n of success_rate: grasp attempts (unknown), trials (bin picking)
        "grasp_attempts": sum(t["attempts"] for t in ok),
        "successes": k,
        "success_rate": k / n if n else None,
        "success_ci95": [lo, hi],
        "failures": failures,
        "ends": _count(t["end"] for t in ok),  # why each trial stopped (cycles_done, ...)
        "by_pile": dict(sorted(by_pile.items())),
        "cycle_time_s": describe(ok_i_values(succ, "cycle_s")),
        "planner_ms": describe(v for t in ok for v in t["planner_ms"]),
        # every attempt with an estimate (paper Sec. IV-B: over all 50 trials), and successes
        "angle_error_deg": describe(v for t in ok for v in t["angle_error_deg"]),
        "angle_error_deg_successes": describe(ok_i_values(succ, "angle_error_deg")),
        "placement_error_mm": describe(ok_i_values(succ, "placement_error_mm")),
        "placement_angle_error_deg": describe(ok_i_values(succ, "placement_angle_error_deg")),
        "wall_s_per_trial": describe(t["wall_s"] for t in trials),
        "cpu_s_per_trial": describe(t.get("cpu_s", math.nan) for t in trials),
        "parts": dict(accounting, lost_parts=lost,
                      accounted=accounting["total"] == sum(accounting[k] for k in places),
                      # trials whose parts nobody could read (stopped before the first step)
                      trials_unaccounted=sorted(
                          t["seed"] for t in trials
                          if not accounted(t) and t["status"] != "not_available")),
        # parts that went into the drop bin with another part's successful attempt
        # (lifted together, or hooked on the held one): in drop_bin, not in the attempts
        "parts_delivered_along": sum(delivered_along(t) for t in ok),
        "fault_events": _count(e["fault"] for e in events),
        # the part types left in the bin when the trials ended (no_valid_pose: what the
        # planner found no grasp on), and the piles dropped again because they did not settle
        "left_in_bin_by_part": _count(part_type(name) for t in ok
                                      for name in (t["accounting"] or {}).get("bin", [])),
        "pile_redrops": sum(int(t.get("pile_redrops", 0) or 0) for t in trials),
        # known mode: outer-grasp rearrangements of piles with no valid inner grasp (not
        # attempts), by how they ended ("in_bin": released in the bin as planned)
        "rearrangements": {
            "total": sum(len(t.get("rearrangements") or []) for t in ok),
            "trials": sum(1 for t in ok if t.get("rearrangements")),
            "by_result": _count(r["failure"] or "in_bin" for t in ok
                                for r in t.get("rearrangements") or [])},
        # parts that fell onto the cell's floor and were locked there (lost)
        "floor_parts": sum(len(t.get("floor_parts") or []) for t in trials),
        # known mode: F/T calibrations refused because the sensor read a load with the
        # gripper meant to be empty (EstimatorConfig.max_offset_jump), and in how many trials
        "calibrations_refused": sum(refused),
        "trials_with_refused_calibration": sum(1 for r in refused if r),
        # None: no faults asked for; False: asked for, but the cell does not take them yet
        "faults_wired": sorted({str(t.get("faults_wired")) for t in trials}),
        "errors": [{"seed": t["seed"], "status": t["status"], "error": t["error"]}
                   for t in trials if t["status"] != "ok"],
    }
    if experiment == "bin-picking":
        report["all_seated"] = bool(ok) and all(seated_in_feeder(t) for t in ok) \
            and len(ok) == len(trials)
    return report


def ok_i_values(pairs, key: str) -> list:
    return [t[key][i] for t, i in pairs]


CSV_FIELDS = ("experiment", "seed", "pile_type", "planner", "faults", "status", "attempts",
              "successes", "end", "mean_cycle_s", "angle_error_deg_mean",
              "placement_error_mm_mean", "failures", "bin", "feeder", "rejected", "drop_bin",
              "gripper", "lost", "delivered_along", "pile_redrops", "rearrangements",
              "sim_time", "wall_s", "cpu_s", "error")


def delivered_along(t: dict) -> int:
    """Parts a trial's successful attempts delivered into the drop bin with the one each
    held (``also_delivered``; records written before it existed: none)."""
    return sum(len(d) for d, ok in zip(t.get("also_delivered") or [], t["success"]) if ok)


def _mean(values) -> float | str:
    v = [x for x in values if x is not None and math.isfinite(x)]
    return sum(v) / len(v) if v else ""


def csv_row(t: dict) -> dict:
    succ = [i for i, s in enumerate(t["success"]) if s]
    a = t.get("accounting") or {}
    row = {k: t.get(k, "") for k in CSV_FIELDS}
    row.update(mean_cycle_s=_mean(t["cycle_s"][i] for i in succ),
               angle_error_deg_mean=_mean(t["angle_error_deg"][i] for i in succ),
               placement_error_mm_mean=_mean(t["placement_error_mm"][i] for i in succ),
               failures=";".join(f for f in t["failure"] if f),
               rearrangements=len(t.get("rearrangements") or []),
               delivered_along=delivered_along(t),
               **{k: len(a.get(k, [])) if a else "" for k in ("bin", "feeder", "rejected",
                                                                "drop_bin", "gripper", "lost")})
    return row


def write_csv(trials: list[dict], path: Path) -> None:
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=CSV_FIELDS)
        w.writeheader()
        for t in sorted(trials, key=lambda t: t["seed"]):
            w.writerow(csv_row(t))


def write_plots(trials: list[dict], report: dict, out: Path) -> list[Path]:
    """success_by_pile.png, cycle_time.png, angle_error.png."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = _ok(trials)
    paths = []
    fig, ax = plt.subplots(figsize=(5, 3.2))
    piles = list(report["by_pile"])
    rates = [100 * (report["by_pile"][p]["success_rate"] or 0.0) for p in piles]
    ax.bar(piles, rates, color="tab:blue")
    ax.set_ylim(0, 105)
    ax.set_ylabel("grasp success [%]")
    ax.set_title(f"{report['experiment']}: success by pile type")
    paths.append(out / "success_by_pile.png")
    fig.tight_layout()
    fig.savefig(paths[-1], dpi=100)
    plt.close(fig)
    for key, name, label in (("cycle_s", "cycle_time.png", "pick-to-pick cycle [s]"),
                             ("angle_error_deg", "angle_error.png", "grasp angle error [deg]")):
        vals = [v for t in ok for v, s in zip(t[key], t["success"]) if s and v is not None]
        fig, ax = plt.subplots(figsize=(5, 3.2))
        ax.hist(vals, bins=max(5, min(30, len(vals))), color="tab:green")
        ax.set_xlabel(label)
        ax.set_ylabel("picks")
        ax.set_title(f"{report['experiment']}: n = {len(vals)}")
        paths.append(out / name)
        fig.tight_layout()
        fig.savefig(paths[-1], dpi=100)
        plt.close(fig)
    return paths
