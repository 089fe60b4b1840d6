"""Session 26: paired picks per rod-pile trial, ring meshes against the segments.

    python results/session26/probes/rod_piles_summary.py PLAIN.jsonl RING.jsonl [SEED_MOD]

Trials are paired by seed (only seeds % 4 == 0, the piston-rod piles, with SEED_MOD 4);
prints attempts and successes on each side, the seeds whose success counts differ, and
a two-sided sign test over them."""

import json
import math
import sys


def load(path: str, mod: int) -> dict:
    recs = (json.loads(line) for line in open(path))
    return {r["seed"]: r for r in recs if r["seed"] % mod == 0}


def main(plain: str, ring: str, mod: int = 4) -> None:
    a, b = load(plain, mod), load(ring, mod)
    seeds = sorted(set(a) & set(b))
    for name, d in (("segments", a), ("ring meshes", b)):
        print(f"{name}: {len(seeds)} trials, {sum(d[s]['attempts'] for s in seeds)} attempts, "
              f"{sum(d[s]['successes'] for s in seeds)} successes, "
              f"{sum(len(d[s]['accounting']['drop_bin']) for s in seeds)} parts in the drop bin")
    diff = [(s, a[s]["successes"], b[s]["successes"]) for s in seeds
            if a[s]["successes"] != b[s]["successes"]]
    more = sum(1 for _, x, y in diff if y > x)
    n = len(diff)
    k = min(more, n - more)
    p = min(1.0, 2 * sum(math.comb(n, i) for i in range(k + 1)) / 2 ** n) if n else 1.0
    print(f"seeds with other success counts: {n}; ring meshes more {more}, fewer {n - more}; "
          f"sign test p = {p:.3f}")
    print("  " + ", ".join(f"{s}: {x}->{y}" for s, x, y in diff))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], int(sys.argv[3]) if len(sys.argv) > 3 else 4)
