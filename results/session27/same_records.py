"""Session 27: are two campaigns' trial records the same, timing fields excluded?

    python results/session27/same_records.py CAMPAIGN_DIR_A CAMPAIGN_DIR_B
"""

import json
import sys

SKIP = {"wall_s", "cpu_s", "planner_ms", "pid", "maxrss_mb"}


def load(d):
    return {r["seed"]: r for r in map(json.loads, open(f"{d}/trials.jsonl"))}


def canon(x):
    return json.dumps(x, sort_keys=True)


def strip(r):
    r = {k: v for k, v in r.items() if k not in SKIP}
    for g in r.get("grasp_log", []):
        g.pop("planner_cpu_ms", None)
    return r


a, b = load(sys.argv[1]), load(sys.argv[2])
common = sorted(set(a) & set(b))
diff = []
for s in common:
    ra, rb = strip(a[s]), strip(b[s])
    if canon(ra) != canon(rb):
        diff.append((s, [k for k in ra if canon(ra.get(k)) != canon(rb.get(k))]))
print(f"{len(common)} seeds in both, {len(common) - len(diff)} identical (timing excluded)")
for s, keys in diff:
    print("  seed", s, "differs in", keys[:8])
