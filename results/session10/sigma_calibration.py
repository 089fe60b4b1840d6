"""Is the estimator's Sigma-phi the size of its errors?  Per block, on recorded switches.

    python results/session10/sigma_calibration.py FILE.jsonl [FILE2.jsonl ...]

Input: switch records (``benchmarks.binpick_phi``: phi-hat, Sigma-phi, the true phi and
X_GO).  Prints per block (mass, first moments, inertia about S) the mean and median of
(phi-hat - phi)^T Sigma^-1 (phi-hat - phi) / dof: about 1 where Sigma-phi is calibrated;
then the grasp angle's signed and mean error when the pose fit gets Sigma-phi with the
first-moment and inertia blocks scaled by k (offline: the same estimates)."""

import json
import sys

import numpy as np

from benchmarks.binpick_phi import placed_X_GO, signed_yaw_error_deg

BLOCKS = {"mass": slice(0, 1), "first moments": slice(1, 4), "inertia": slice(4, 10)}

rows = [json.loads(line) for f in sys.argv[1:] for line in open(f) if line.strip()]
print(f"{len(rows)} switches")
for name, sl in BLOCKS.items():
    q = []
    for r in rows:
        e = (np.array(r["phi_hat"]) - np.array(r["phi_true"]))[sl]
        S = np.array(r["Sigma_phi"]).reshape(10, 10)[sl, sl]
        q.append(float(e @ np.linalg.solve(S, e)) / (sl.stop - sl.start))
    print(f"  {name:14s} Mahalanobis / dof: mean {np.mean(q):.2f}, median {np.median(q):.2f}")
for k_mc, k_I in ((1, 1), (3, 3), (5, 5), (10, 10), (6.4, 2.9)):
    e = []
    for r in rows:
        s = np.ones(10)
        s[1:4], s[4:] = np.sqrt(k_mc), np.sqrt(k_I)
        S = np.array(r["Sigma_phi"]).reshape(10, 10) * np.outer(s, s)
        e.append(signed_yaw_error_deg(placed_X_GO(dict(r, Sigma_phi=S.ravel().tolist())),
                                      np.array(r["X_GO_true"]).reshape(4, 4)))
    e = np.array(e)
    print(f"  Sigma first moments x{k_mc}, inertia x{k_I}: signed {e.mean():+.2f} deg, "
          f"mean {np.abs(e).mean():.3f}")
