"""Bin-picking variants against their baselines, pooled over seed sets:

    python results/session17/pooled.py BASE1 VAR1 BASE2 VAR2 ...   (trials.jsonl files)

Prints per pair and pooled: the mean grasp-angle error over all estimates of the common
seeds on both sides, the rods seated, and the paired difference of the first attempts'
errors (both first attempts successful), mean +- standard error."""

import json
import sys

import numpy as np


def load(path):
    return {t["seed"]: t for t in map(json.loads, open(path))}


def estimates(T, seeds):
    return [e for s in seeds for e in T[s]["angle_error_deg"] if e is not None]


def first(t):
    e = t["angle_error_deg"]
    return e[0] if e and e[0] is not None and t["failure"][0] == "" else None


def seated(T, seeds):
    return sum(1 for s in seeds if T[s]["accounting"] and T[s]["accounting"]["feeder"])


def main(paths):
    all_b, all_v, diffs, n_seeds, seat_b, seat_v = [], [], [], 0, 0, 0
    for pb, pv in zip(paths[::2], paths[1::2]):
        B, V = load(pb), load(pv)
        seeds = sorted(set(B) & set(V))
        eb, ev = estimates(B, seeds), estimates(V, seeds)
        d = [first(V[s]) - first(B[s]) for s in seeds
             if first(B[s]) is not None and first(V[s]) is not None]
        sb, sv = seated(B, seeds), seated(V, seeds)
        print(f"{pv}: seeds {seeds[0]}-{seeds[-1]} ({len(seeds)}), mean {np.mean(eb):.3f} "
              f"({len(eb)}) -> {np.mean(ev):.3f} ({len(ev)}) deg, seated {sb} -> {sv}, "
              f"first attempts paired {np.mean(d):+.3f} +- {np.std(d, ddof=1) / len(d)**0.5:.3f}"
              f" ({len(d)} pairs)")
        all_b += eb
        all_v += ev
        diffs += d
        n_seeds += len(seeds)
        seat_b += sb
        seat_v += sv
    print(f"pooled: {n_seeds} seeds, mean {np.mean(all_b):.3f} ({len(all_b)}) -> "
          f"{np.mean(all_v):.3f} ({len(all_v)}) deg, seated {seat_b} -> {seat_v}, first "
          f"attempts paired {np.mean(diffs):+.3f} +- "
          f"{np.std(diffs, ddof=1) / len(diffs)**0.5:.3f} ({len(diffs)} pairs)")


if __name__ == "__main__":
    main(sys.argv[1:])
