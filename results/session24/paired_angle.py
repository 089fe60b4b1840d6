"""Session 24: grasp-angle errors of two bin-picking campaigns over the same seeds, paired.

    python results/session24/paired_angle.py A/trials.jsonl B/trials.jsonl

Seeds whose attempts ran alike (the same failures in the same order, as many estimates)
are paired estimate by estimate (B - A, with a bootstrap 95 % interval of the mean); the
others are summarised apart; then the means over seeds 0-49, 0-99 and all.
"""

import json
import random
import statistics as st
import sys


def load(path: str) -> dict:
    rows = (json.loads(line) for line in open(path))
    return {r["seed"]: r for r in rows}


def estimates(trial: dict) -> list[float]:
    return [x for x in trial["angle_error_deg"] if x is not None]


def main(path_a: str, path_b: str) -> None:
    a, b = load(path_a), load(path_b)
    seeds = sorted(set(a) & set(b))
    diffs, other_a, other_b, alike = [], [], [], 0
    for s in seeds:
        ea, eb = estimates(a[s]), estimates(b[s])
        if a[s]["failure"] == b[s]["failure"] and len(ea) == len(eb):
            alike += 1
            diffs += [y - x for x, y in zip(ea, eb)]
        else:
            other_a += ea
            other_b += eb
    rng = random.Random(0)
    boot = sorted(st.fmean(rng.choices(diffs, k=len(diffs))) for _ in range(2000))
    out = {"seeds": len(seeds), "alike_seeds": alike, "paired_estimates": len(diffs),
           "paired_mean_diff_deg": round(st.fmean(diffs), 3),
           "paired_mean_diff_ci95": [round(boot[50], 3), round(boot[1949], 3)],
           "paired_median_diff_deg": round(st.median(diffs), 3),
           "other_seeds": len(seeds) - alike,
           "other_mean_a": round(st.fmean(other_a), 3) if other_a else None,
           "other_mean_b": round(st.fmean(other_b), 3) if other_b else None}
    for n in (50, 100, len(seeds)):
        ea = [x for s in seeds[:n] for x in estimates(a[s])]
        eb = [x for s in seeds[:n] for x in estimates(b[s])]
        out[f"mean_first_{n}_seeds"] = {"a": round(st.fmean(ea), 3), "n_a": len(ea),
                                        "b": round(st.fmean(eb), 3), "n_b": len(eb)}
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
