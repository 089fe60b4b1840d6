"""Side by side: two unknown-objects record sets on their common seeds (session 9).

    python results/session9/compare_unknown.py A.jsonl[,A2.jsonl...] B.jsonl[,...]

Per record set: trials, attempts, successes, success rate (Wilson 95 %), failures by
cause, parts in the drop bin / left in the bin, trial ends; by pile type."""

import json
import sys
from collections import Counter, defaultdict

from diagrams.campaign_stats import wilson_interval


def load(spec: str) -> dict:
    rows = {}
    for path in spec.split(","):
        for line in open(path):
            if line.strip():
                r = json.loads(line)
                rows[r["seed"]] = r
    return rows


def summary(rows: dict, seeds) -> dict:
    att = suc = 0
    fails, ends, acc = Counter(), Counter(), Counter()
    by_pile = defaultdict(lambda: [0, 0])
    for s in seeds:
        r = rows[s]
        att += r["attempts"]
        suc += r["successes"]
        fails.update(f for f in r["failure"] if f)
        ends[r["end"] or r["status"]] += 1
        a = r.get("accounting") or {}
        for k in ("drop_bin", "bin", "lost"):
            acc[k] += a.get(k, 0) if isinstance(a.get(k, 0), int) else len(a[k])
        by_pile[r["pile_type"]][0] += r["successes"]
        by_pile[r["pile_type"]][1] += r["attempts"]
    lo, hi = wilson_interval(suc, att)
    return {"trials": len(seeds), "attempts": att, "successes": suc,
            "success_pct": round(100 * suc / att, 1) if att else None,
            "ci95": (round(100 * lo, 1), round(100 * hi, 1)), "failures": dict(fails.most_common()),
            "parts": dict(acc), "ends": dict(ends),
            "by_pile": {k: f"{v[0]}/{v[1]}" for k, v in sorted(by_pile.items())}}


def main() -> None:
    a, b = load(sys.argv[1]), load(sys.argv[2])
    seeds = sorted(set(a) & set(b))
    print(f"common seeds: {len(seeds)}")
    for name, rows in (("A", a), ("B", b)):
        print(name, json.dumps(summary(rows, seeds)))


if __name__ == "__main__":
    main()
