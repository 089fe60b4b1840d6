"""Attempts by the planned pose's lever (grasp_log.lever_mm), and a campaign side by side
with another on the same seeds (session 14).

    python results/session14/by_lever.py A/trials.jsonl [B/trials.jsonl]

Per file: attempts, successes and failures by |lever| bin, the parts into the drop bin and
left in the bin, and the trials ending without an attempt."""

import json
import sys
from collections import Counter

BINS = [(0, 20), (20, 40), (40, 60), (60, 80), (80, 1000)]


def summary(path: str) -> None:
    rows, drop, left, none, n = [], 0, 0, 0, 0
    for r in map(json.loads, open(path)):
        n += 1
        drop += len(r["accounting"]["drop_bin"])
        left += len(r["accounting"]["bin"])
        none += r["attempts"] == 0
        for ok, f, g in zip(r["success"], r["failure"], r["grasp_log"]):
            rows.append((g.get("lever_mm"), ok, f))
    ok = sum(x[1] for x in rows)
    print(f"{path}: {n} trials, {len(rows)} attempts, {ok} succeeded "
          f"({100 * ok / max(len(rows), 1):.1f} %), failures "
          f"{dict(Counter(x[2] for x in rows if not x[1]))}; drop bin {drop}, left in the "
          f"bin {left}, trials without an attempt {none}")
    for lo, hi in BINS:
        s = [x for x in rows if x[0] is not None and lo <= abs(x[0]) < hi]
        print(f"   |lever| {lo}-{hi} mm: {len(s)} attempts, {sum(not x[1] for x in s)} failed")
    print(f"   lever not logged: {sum(x[0] is None for x in rows)}")


if __name__ == "__main__":
    for p in sys.argv[1:]:
        summary(p)
