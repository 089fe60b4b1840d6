"""The matched filter and the antipodal sampler on the same unknown-objects seeds.

    python results/session14/planner_side_by_side.py MATCHED/trials.jsonl ANTIPODAL/trials.jsonl

Only the seeds both files hold: grasp attempts, success with its 95 % Wilson interval,
failures by cause, the planner's CPU time per plan (median) and the cycle time of the
successful picks (median), and the parts each put into the drop bin."""

import json
import statistics
import sys
from collections import Counter

from diagrams.campaign_stats import wilson_interval


def load(path):
    return {r["seed"]: r for r in map(json.loads, open(path))}


def main(a_path: str, b_path: str) -> None:
    a, b = load(a_path), load(b_path)
    seeds = sorted(set(a) & set(b))
    print(f"{len(seeds)} common seeds ({seeds[0]}-{seeds[-1]})")
    for name, recs in (("matched filter", a), ("antipodal", b)):
        rs = [recs[s] for s in seeds]
        n = sum(r["attempts"] for r in rs)
        k = sum(r["successes"] for r in rs)
        lo, hi = wilson_interval(k, n)
        fails = Counter(f for r in rs for ok, f in zip(r["success"], r["failure"]) if not ok)
        plan = [x for r in rs for x in r["planner_ms"] if x is not None]
        cyc = [c for r in rs for ok, c in zip(r["success"], r["cycle_s"]) if ok and c]
        drop = sum(len((r["accounting"] or {}).get("drop_bin", [])) for r in rs)
        print(f"{name}: {n} attempts, {k} succeeded ({100 * k / max(n, 1):.1f} % "
              f"[{100 * lo:.1f}, {100 * hi:.1f}]), failures {dict(fails)}; planning "
              f"{statistics.median(plan):.1f} ms median; cycle {statistics.median(cyc):.3f} s "
              f"median; {drop} parts into the drop bin; trial status "
              f"{dict(Counter(r['status'] for r in rs))}")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
