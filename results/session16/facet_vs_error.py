"""Grasp-angle error against the jaws' angle to the rod's 10-gon bore (the collision model's
RING_SEGMENTS_BIG = 10 box segments): 0 = the jaws push at a facet's middle, 18 deg = at a
vertex.  The jaw axis G_x in the rod's frame O is minus the true grasp angle:

    python results/session16/facet_vs_error.py \\
        results/session15/binpick_seeds100-149/trials.jsonl \\
        results/session15/binpick_seeds50-99/trials.jsonl \\
        results/session14/binpick/trials.jsonl
"""

import json
import sys

import numpy as np

SEGMENTS = 10
PITCH = 360.0 / SEGMENTS

rows = []
for path in sys.argv[1:]:
    for line in open(path):
        trial = json.loads(line)
        for err, log in zip(trial.get("angle_error_deg", []), trial.get("grasp_log", [])):
            if err is not None and log.get("angle_true_deg") is not None:
                rows.append((abs(err), log["angle_true_deg"]))
a = np.array(rows)
phi = np.mod(-a[:, 1], PITCH)
phi = np.minimum(phi, PITCH - phi)
for lo in range(0, int(PITCH / 2), 3):
    m = (phi >= lo) & (phi < lo + 3)
    print(f"{lo:2d}-{lo + 3:2d} deg from a facet's normal: {m.sum():3d} estimates, mean "
          f"{a[m, 0].mean():.3f}, median {np.median(a[m, 0]):.3f} deg")
print(f"correlation {np.corrcoef(phi, a[:, 0])[0, 1]:.3f}")
