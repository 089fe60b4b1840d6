"""Print the rows of results/u4/diag.py: ``python results/u4/show.py FILE [SEED]``."""
import json
import sys

for line in open(sys.argv[1]):
    r = json.loads(line)
    if len(sys.argv) > 2 and r["seed"] != int(sys.argv[2]):
        continue
    print(r["seed"], r["i"], r["success"], r["failure"] or "ok", r["part"])
    for e in r["ph"]:
        print("   ", {k: v for k, v in e.items() if k not in ("X_WG", "nearest_info", "Ox_W")})
    print("    after 1 s:", r.get("after_1s"))
