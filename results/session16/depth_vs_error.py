"""Grasp-angle error against how far the jaw tips reached past the rod ring's mid-plane
(the true p_GO z: negative = past it) in bin-picking trials.jsonl files:

    python results/session16/depth_vs_error.py \\
        results/session15/binpick_seeds100-149/trials.jsonl \\
        results/session15/binpick_seeds50-99/trials.jsonl \\
        results/session14/binpick/trials.jsonl
"""

import json
import sys

import numpy as np

BINS = [(-40, -15), (-15, -10), (-10, -7), (-7, -4), (-4, 0), (0, 30)]  # z [mm]

rows = []
for path in sys.argv[1:]:
    for line in open(path):
        trial = json.loads(line)
        for err, log in zip(trial.get("angle_error_deg", []), trial.get("grasp_log", [])):
            if err is not None and log.get("p_GO_true_mm"):
                rows.append([abs(err), log["p_GO_true_mm"][2]])
a = np.array(rows)
print(f"{len(a)} estimates, mean error {a[:, 0].mean():.3f} deg")
print("z percentiles 0/10/25/50/75/90/100 [mm]:",
      np.percentile(a[:, 1], [0, 10, 25, 50, 75, 90, 100]).round(1))
for lo, hi in BINS:
    m = (a[:, 1] > lo) & (a[:, 1] <= hi)
    if m.any():
        print(f"z in ({lo}, {hi}] mm: {m.sum():3d} estimates, mean {a[m, 0].mean():.3f}, "
              f"median {np.median(a[m, 0]):.3f} deg")
