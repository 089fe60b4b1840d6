"""Per seed, do two campaigns' trial records agree?

    python results/session19/compare_records.py NEW OLD...

Compares the fields that describe what happened (attempts, outcomes, angle and placement
errors, where every part ended); prints the seeds that differ and a count of the equal ones."""

import json
import sys

FIELDS = ("status", "attempts", "successes", "failure", "angle_error_deg",
          "placement_error_mm", "accounting", "rearrangements", "sim_time")


def load(path):
    out = {}
    for line in open(path):
        try:
            rec = json.loads(line)
        except json.JSONDecodeError:
            continue
        out[rec["seed"]] = rec
    return out


def main(new_path, *old_paths):
    new = load(new_path)
    old = {}
    for p in old_paths:
        old.update(load(p))
    same, differ = [], []
    for seed in sorted(new):
        if seed not in old:
            continue
        diffs = [f for f in FIELDS if new[seed].get(f) != old[seed].get(f)]
        (differ if diffs else same).append(seed)
        if diffs:
            print(f"seed {seed}: {', '.join(diffs)} differ; angle "
                  f"{new[seed].get('angle_error_deg')} vs {old[seed].get('angle_error_deg')}")
    print(f"{len(same)} of {len(same) + len(differ)} common seeds identical")


if __name__ == "__main__":
    main(*sys.argv[1:])
