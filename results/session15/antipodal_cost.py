"""The antipodal planner's CPU time against its work: the constants of its latency model.

    python results/session15/antipodal_cost.py [FRAMES.npz ...]

Plans every cached rod frame (``out/benchmarks/planner``, from ``benchmarks.planner``) with
``benchmarks.planner.time_antipodal`` three times and fits, on the medians, the point-cloud
preprocessing's CPU time per cloud point and the sampling's per candidate (least squares
through the origin).  Prints one JSON object."""

import json
import sys
from pathlib import Path

import numpy as np
from pydrake.math import RigidTransform

from benchmarks.planner import time_antipodal
from systems.planner.types import CameraIntrinsics

files = sys.argv[1:] or sorted(Path("out/benchmarks/planner").glob("frames_*.npz"))
rows = []
for f in files:
    d = np.load(f)
    k = d["intrinsics"]
    intrinsics = CameraIntrinsics(*map(float, k[:4]), int(k[4]), int(k[5]))
    X_WC = RigidTransform(d["X_WC"])
    reps = [time_antipodal(list(d["depth"]), intrinsics, X_WC, 0, 500, 30.0) for _ in range(3)]
    for per_frame in zip(*reps):
        assert len({r["samples"] for r in per_frame}) == 1  # the same draws each time
        rows.append({"points": per_frame[0]["points"], "samples": per_frame[0]["samples"],
                     "cloud_ms": float(np.median([r["cloud_ms"] for r in per_frame])),
                     "sampling_ms": float(np.median([r["sampling_ms"] for r in per_frame]))})
pts = np.array([r["points"] for r in rows], dtype=float)
smp = np.array([r["samples"] for r in rows], dtype=float)
cl = np.array([r["cloud_ms"] for r in rows])
sa = np.array([r["sampling_ms"] for r in rows])
per_point = float(pts @ cl / (pts @ pts))
per_sample = float(smp @ sa / (smp @ smp))
model = per_point * pts + per_sample * smp
print(json.dumps({
    "frames": len(rows), "cloud_ms_per_point": per_point, "sampling_ms_per_sample": per_sample,
    "points_median": float(np.median(pts)), "samples_median": float(np.median(smp)),
    "total_ms_median": float(np.median(cl + sa)),
    "model_rel_error_median": float(np.median(np.abs(model - (cl + sa)) / (cl + sa))),
    "model_rel_error_p90": float(np.percentile(np.abs(model - (cl + sa)) / (cl + sa), 90)),
}, indent=1))
