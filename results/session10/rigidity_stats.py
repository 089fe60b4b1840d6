"""Summary of benchmarks.grasp_rigidity windows (session 10).

    python results/session10/rigidity_stats.py DIR [DIR ...] [--seeds FIRST END]

Pools DIR/windows.jsonl: the creep (rotation about the axes of S, translation), the signed
grasp-angle errors of phi-hat, of the noise-free least-squares fit and of the pose fit on
the true phi, and how the creep about z_S goes with the angle error."""

import json
import sys

import numpy as np

args = sys.argv[1:]
first, end = 0, 10**9
if "--seeds" in args:
    i = args.index("--seeds")
    first, end = int(args[i + 1]), int(args[i + 2])
    args = args[:i] + args[i + 3:]
rows = [json.loads(line) for d in args for line in open(f"{d}/windows.jsonl")]
rows = [r for r in rows if "angle_error_deg" in r and first <= r["seed"] < end]
rv = np.array([r["creep_rotvec_S_deg"] for r in rows])
print(f"{len(rows)} windows with a recorded switch")
rot = [r["creep_rotation_deg"] for r in rows]
print(f"creep rotation |.| median {np.median(rot):.2f} deg, p90 {np.percentile(rot, 90):.2f}; "
      f"translation median {np.median([r['creep_translation_mm'] for r in rows]):.2f} mm")
for k, ax in enumerate("xyz"):
    print(f"  creep about {ax}_S: mean {rv[:, k].mean():+.2f} deg, positive "
          f"{100 * (rv[:, k] > 0).mean():.0f} %")
for name in ("phi_hat", "noise_free", "noise_free_imu_at_k", "rigid_rod", "true_phi"):
    e = np.array([r["angle_error_deg"][name] for r in rows])
    print(f"angle error {name:15s} signed mean {e.mean():+.2f} deg, mean {np.abs(e).mean():.2f}, "
          f"negative {100 * (e < 0).mean():.0f} %")
e = np.array([r["angle_error_deg"]["phi_hat"] for r in rows])
print(f"corr(creep about z_S, phi-hat signed error) {np.corrcoef(rv[:, 2], e)[0, 1]:.2f}")
for key in ("residual_rms", "residual_imu_at_k_rms"):
    a = np.array([r[key] for r in rows])
    print(f"{key:22s} median |f| {np.median(np.linalg.norm(a[:, :3], axis=1)):.4f} N, "
          f"|tau| {np.median(np.linalg.norm(a[:, 3:], axis=1)):.5f} N m")
