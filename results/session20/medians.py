"""Medians of benchmarks.cell / benchmarks.campaign JSON files, grouped by file-name
prefix: ``python results/session20/medians.py results/session20/bench_cell_*.json``."""

import json
import re
import statistics
import sys
from collections import defaultdict

CELL = ("rtf", "rtf_held", "rtf_free")
CAMPAIGN = ("speedup_2_workers", "speedup_2_workers_same_cpu", "speedup_ray_2_workers",
            "speedup_ray_2_workers_same_cpu")

groups = defaultdict(list)
for path in sys.argv[1:]:
    groups[re.sub(r"_run\d+\.json$", "", path)].append(json.load(open(path)))
for name, runs in sorted(groups.items()):
    keys = CELL if "rtf" in runs[0] else CAMPAIGN
    row = {k: [round(r[k], 3) for r in runs if k in r] for k in keys}
    if "rtf" in runs[0]:
        row["rtf_known"] = [r["by_mode"]["known"]["rtf"] for r in runs]
        row["rtf_unknown"] = [r["by_mode"]["unknown"]["rtf"] for r in runs]
        row["known_sim_s"] = [r["modes"]["known"]["sim_time_s"] for r in runs]
    print(f"{name} ({len(runs)} runs)")
    for k, v in row.items():
        if v:
            print(f"  {k}: median {statistics.median(v):.3f}  {v}")
