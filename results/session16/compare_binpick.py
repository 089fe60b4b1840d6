"""Two bin-picking campaigns side by side on their common seeds:

    python results/session16/compare_binpick.py A/trials.jsonl B/trials.jsonl

Per campaign: the estimates' mean and median angle error, the median true p_GO z and the
share of grasps less than 4 mm past the ring's mid-plane, rods seated, attempts,
misplaced; then the trials whose grasps differ, with their errors on both sides."""

import json
import sys

import numpy as np


def load(path):
    return {t["seed"]: t for t in map(json.loads, open(path))}


def depths(trial):
    return [round(g["p_GO_true_mm"][2], 1) if g.get("p_GO_true_mm") else None
            for g in trial["grasp_log"]]


def errors(trial):
    return [e for e in trial["angle_error_deg"] if e is not None]


def stats(trials, seeds):
    e = [x for s in seeds for x in errors(trials[s])]
    z = np.array([d for s in seeds for d in depths(trials[s]) if d is not None])
    return {"estimates": len(e), "mean": round(float(np.mean(e)), 3),
            "median": round(float(np.median(e)), 3), "z_median_mm": float(np.median(z)),
            "share_z_above_-4mm": round(float(np.mean(z > -4)), 3),
            "seated": sum(1 for s in seeds if "feeder" in trials[s]["destination"]),
            "attempts": sum(trials[s]["attempts"] for s in seeds),
            "misplaced": sum(f == "misplaced" for s in seeds for f in trials[s]["failure"])}


A, B = load(sys.argv[1]), load(sys.argv[2])
seeds = sorted(set(A) & set(B))
print(len(seeds), "common seeds")
print("A", stats(A, seeds))
print("B", stats(B, seeds))
changed = [s for s in seeds if depths(A[s]) != depths(B[s])]
ea = [x for s in changed for x in errors(A[s])]
eb = [x for s in changed for x in errors(B[s])]
print(f"{len(changed)} trials with other grasps: A {np.mean(ea):.3f} deg ({len(ea)}), "
      f"B {np.mean(eb):.3f} deg ({len(eb)})")
same = [s for s in seeds if s not in changed]
print("the others' errors identical:", all(A[s]["angle_error_deg"] == B[s]["angle_error_deg"]
                                           for s in same))
for s in changed:
    print(s, "A", depths(A[s]), [round(x, 2) for x in errors(A[s])], "| B", depths(B[s]),
          [round(x, 2) for x in errors(B[s])])
