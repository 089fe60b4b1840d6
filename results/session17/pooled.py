"""Bin-picking variants against their baselines, pooled over seed sets:

    python results/session17/pooled.py BASE1 VAR1 BASE2 VAR2 ...   (trials.jsonl files)

A file may end in ``@FIRST-LAST`` to keep only those seeds (e.g. a slow-test run of seeds
0-55 as the baseline of seeds 0-49). Prints per pair and pooled: the mean grasp-angle error
over all estimates of the common seeds on both sides, the rods seated, and the paired
difference of the first attempts' errors (both first attempts successful, as
``results/session16/paired_first_attempts.py`` pairs them), mean +- standard error."""

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "session16"))
from paired_first_attempts import first_ok, load  # noqa: E402


def load_range(arg: str) -> dict:
    path, _, seeds = arg.partition("@")
    trials = load(path)
    if seeds:
        first, last = map(int, seeds.split("-"))
        trials = {s: t for s, t in trials.items() if first <= s <= last}
    return trials


def estimates(T, seeds):
    return [e for s in seeds for e in T[s]["angle_error_deg"] if e is not None]


def seated(T, seeds):
    return sum(1 for s in seeds if T[s]["accounting"] and T[s]["accounting"]["feeder"])


def paired(d) -> str:
    return f"{np.mean(d):+.3f} +- {np.std(d, ddof=1) / len(d)**0.5:.3f} ({len(d)} pairs)"


def main(args):
    all_b, all_v, diffs, n_seeds, seat_b, seat_v = [], [], [], 0, 0, 0
    for ab, av in zip(args[::2], args[1::2]):
        B, V = load_range(ab), load_range(av)
        seeds = sorted(set(B) & set(V))
        eb, ev = estimates(B, seeds), estimates(V, seeds)
        d = [V[s]["angle_error_deg"][0] - B[s]["angle_error_deg"][0] for s in seeds
             if first_ok(B[s]) and first_ok(V[s])]
        sb, sv = seated(B, seeds), seated(V, seeds)
        print(f"{av}: seeds {seeds[0]}-{seeds[-1]} ({len(seeds)}), mean {np.mean(eb):.3f} "
              f"({len(eb)}) -> {np.mean(ev):.3f} ({len(ev)}) deg, seated {sb} -> {sv}, "
              f"first attempts paired {paired(d)}")
        all_b, all_v, diffs = all_b + eb, all_v + ev, diffs + d
        n_seeds, seat_b, seat_v = n_seeds + len(seeds), seat_b + sb, seat_v + sv
    print(f"pooled: {n_seeds} seeds, mean {np.mean(all_b):.3f} ({len(all_b)}) -> "
          f"{np.mean(all_v):.3f} ({len(all_v)}) deg, seated {seat_b} -> {seat_v}, first "
          f"attempts paired {paired(diffs)}")


if __name__ == "__main__":
    main(sys.argv[1:])
