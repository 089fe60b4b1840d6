"""Two campaigns' trial records side by side, on the seeds both ran (session 13).

    python results/session13/compare_trials.py A/trials.jsonl B/trials.jsonl

Prints each one's attempts, successes and failure causes over the common seeds, how many
trials have identical failures and cycle times, and the seeds whose failures differ."""

import collections
import json
import sys


def load(path: str) -> dict:
    with open(path) as f:
        return {r["seed"]: r for r in map(json.loads, f)}


def main(a_path: str, b_path: str) -> None:
    A, B = load(a_path), load(b_path)
    seeds = sorted(set(A) & set(B))
    for name, D in (("A", A), ("B", B)):
        attempts = sum(D[s]["attempts"] for s in seeds)
        ok = sum(sum(D[s]["success"]) for s in seeds)
        causes = collections.Counter(x.split(":")[0] for s in seeds
                                     for good, x in zip(D[s]["success"], D[s]["failure"])
                                     if not good)
        print(name, len(seeds), "trials", attempts, "attempts", ok, "ok",
              f"{ok / max(attempts, 1):.3f}", dict(causes))
    same = sum(A[s]["failure"] == B[s]["failure"] and A[s]["cycle_s"] == B[s]["cycle_s"]
               for s in seeds)
    print("identical (failures and cycle times):", same, "of", len(seeds))
    for s in seeds:
        a, b = A[s]["failure"], B[s]["failure"]
        if a != b:
            print(s, A[s]["pile_type"], "A", [x[:30] for x in a], "B", [x[:30] for x in b])


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
