"""Per-seed comparison of unknown-objects trials:
``python results/uo/compare.py BEFORE.jsonl AFTER`` (AFTER: a trials.jsonl, or a directory of
sS/trials.jsonl per seed as results/uo/run_seeds.sh writes them); the seeds in both."""
import json
import sys
from collections import Counter
from pathlib import Path

before = {}
for line in open(sys.argv[1]):
    d = json.loads(line)
    before[d["seed"]] = d
after = {}
src = Path(sys.argv[2])
for p in ([src] if src.is_file() else sorted(src.glob("s*/trials.jsonl"))):
    for line in open(p):
        d = json.loads(line)
        after[d["seed"]] = d
tot = {"before": Counter(), "after": Counter()}
print(f"{'seed':>4} {'pile':12} | {'before: att succ bin end failures':50} | after")
for s in sorted(set(after) & set(before)):
    row = []
    for name, d in (("before", before[s]), ("after", after[s])):
        f = [x for x in d["failure"] if x]
        tot[name]["attempts"] += d["attempts"]
        tot[name]["successes"] += d["successes"]
        tot[name]["bin"] += len(d["accounting"]["bin"])
        tot[name]["no_valid_pose"] += d["end"] == "no_valid_pose"
        for x in f:
            tot[name][x] += 1
        row.append(f"{d['attempts']} {d['successes']} {len(d['accounting']['bin'])} "
                   f"{d['end']} {','.join(f)}")
    print(f"{s:>4} {before[s]['pile_type']:12} | {row[0]:50} | {row[1]}")
for name in ("before", "after"):
    t = tot[name]
    rate = t["successes"] / max(t["attempts"], 1)
    print(name, len(set(after) & set(before)), "trials:", dict(t), f"rate {100 * rate:.1f} %")
