"""The grasp-angle bias in phi-hat's first moments and in the wrench at the true phi.

    python results/session15/com_bias.py DIR [DIR ...]

DIR: ``capture_windows.py`` output.  Prints (1) the estimated COM's direction about z_S
against the plant's (phi-hat's first moments / mass against the true phi's at the switch):
mean, median, sd and the share of negative errors; (2) per window the whitened residual of
the wrench at the true phi over the last 120 samples (0.24 s, where the rod's pose is
close to the switch's), and the time shift of the regressor that best explains it
(y(t) ~ V(t - tau) phi): a timing mismatch between the F/T and the IMU would show as a
consistent tau."""

import math
import sys

import numpy as np

from results.session15.replay_windows import load

rows = load(sys.argv[1:])
ang, taus, rms = [], [], []
for r in rows:
    ph, pt = np.array(r["phi_hat"]), np.array(r["phi_true"])
    ch, ct = ph[1:4] / ph[0], pt[1:4] / pt[0]
    a = math.degrees(math.atan2(ch[1], ch[0]) - math.atan2(ct[1], ct[0]))
    ang.append((a + 180.0) % 360.0 - 180.0)
    V, y, w = r["_V"], r["_y"], 1.0 / r["_sigma"]
    K = 120
    res = (y[-K:] - V[-K:] @ pt) * w
    dV = (np.gradient(V, 0.002, axis=0)[-K:] @ pt) * w
    taus.append(-1e3 * float(res.ravel() @ dV.ravel()) / float(dV.ravel() @ dV.ravel()))
    rms.append(float(np.sqrt(np.mean(res**2))))
ang, taus = np.array(ang), np.array(taus)
print(f"{len(rows)} windows")
print(f"COM direction about z_S, estimate - truth [deg]: mean {ang.mean():+.3f}, median "
      f"{np.median(ang):+.3f}, sd {ang.std():.3f}, negative {np.mean(ang < 0):.0%}")
print(f"wrench residual at the true phi (whitened rms, 1 = the F/T noise): median "
      f"{np.median(rms):.2f}")
print(f"best-fitting regressor time shift tau [ms]: mean {taus.mean():+.3f}, median "
      f"{np.median(taus):+.3f}, sd {taus.std():.3f} (one plant step: 2 ms)")
