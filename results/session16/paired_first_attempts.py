"""Bin-picking campaigns against a baseline on their common seeds, by trial:

    python results/session16/paired_first_attempts.py BASE/trials.jsonl VARIANT/trials.jsonl...

For each variant: the estimates' mean angle error on both sides, the paired difference of
the first attempt's error where both first attempts succeeded (a change that acts only on
the transfer leaves the first grasp as it was), and the cycle medians."""

import json
import sys

import numpy as np


def load(path):
    return {t["seed"]: t for t in map(json.loads, open(path))}


def first_ok(trial):
    errs = trial["angle_error_deg"]
    return errs and errs[0] is not None and trial["failure"][0] == ""


def cycles(T, seeds):
    return [c for s in seeds for c, ok in zip(T[s]["cycle_s"], T[s]["success"]) if ok and c]


def main(argv):
    A = load(argv[0])
    for path in argv[1:]:
        B = load(path)
        seeds = sorted(set(A) & set(B))
        ea = [e for s in seeds for e in A[s]["angle_error_deg"] if e is not None]
        eb = [e for s in seeds for e in B[s]["angle_error_deg"] if e is not None]
        d = np.array([B[s]["angle_error_deg"][0] - A[s]["angle_error_deg"][0] for s in seeds
                      if first_ok(A[s]) and first_ok(B[s])])

        print(f"{path}: {len(seeds)} seeds, mean {np.mean(ea):.3f} ({len(ea)}) -> "
              f"{np.mean(eb):.3f} ({len(eb)}) deg; first attempts paired {d.mean():+.3f} +- "
              f"{d.std(ddof=1) / np.sqrt(len(d)):.3f} ({len(d)} pairs); cycle median "
              f"{np.median(cycles(A, seeds)):.3f} -> {np.median(cycles(B, seeds)):.3f} s")


if __name__ == "__main__":
    main(sys.argv[1:])
