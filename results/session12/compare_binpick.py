"""Trial-by-trial comparison of two bin-picking campaigns on the same seeds (session 12):
the trials whose records differ (attempts, failures, destinations, angle errors, end) and
the number that match exactly.

    python results/session12/compare_binpick.py A/trials.jsonl B/trials.jsonl
"""

import json
import sys

KEYS = ("end", "attempts", "failure", "destination", "angle_error_deg", "placement_error_mm")


def load(path):
    return {t["seed"]: t for t in map(json.loads, open(path))}


def main(a_path, b_path):
    a, b = load(a_path), load(b_path)
    same = 0
    for seed in sorted(set(a) & set(b)):
        ta, tb = a[seed], b[seed]
        if all(ta.get(k) == tb.get(k) for k in KEYS):
            same += 1
            continue
        print(f"seed {seed}:")
        for t, name in ((ta, "A"), (tb, "B")):
            ang = [round(x, 2) if x is not None else None for x in t["angle_error_deg"]]
            print(f"  {name}: {t['end']}, {t['attempts']} attempts {t['failure']} -> "
                  f"{t['destination']}, angle {ang}, rearrangements "
                  f"{[r['failure'] or 'in_bin' for r in t.get('rearrangements', [])]}")
    print(f"{same} of {len(set(a) & set(b))} common trials identical in {KEYS}")


if __name__ == "__main__":
    main(*sys.argv[1:3])
