"""The grasp angle's signed error at the cell's switches, and which block of phi-hat
carries it (session 9).

    python results/session9/angle_bias.py FILE.jsonl [FILE2.jsonl ...]

Input: switch records as ``strip_switches.py`` keeps them (phi-hat, Sigma-phi, the true
phi and X_GO, jaw opening and insertion).  Prints the signed mean (estimate - truth about
z_G), the mean error and the share of negative errors; the signed mean by the rod's
true yaw (45 deg bins) and by its flip; then the same pose chain on phi-hat with blocks
replaced by the truth (mass, first moments, inertia about S), and with one inertia
component at a time from phi-hat."""

import json
import math
import sys

import numpy as np

from benchmarks.binpick_phi import placed_X_GO, signed_yaw_error_deg
from systems.supervisor.logic import canonical_X_GO, yaw_of


def signed_error(phi, r) -> float:
    return signed_yaw_error_deg(placed_X_GO(r, phi=phi), np.array(r["X_GO_true"]).reshape(4, 4))


def main() -> None:
    rows = [json.loads(line) for f in sys.argv[1:] for line in open(f) if line.strip()]
    variants = {"phi-hat": lambda h, t: h, "the true phi": lambda h, t: t,
                "phi-hat, true inertia": lambda h, t: np.r_[h[:4], t[4:]],
                "true mass and moments, phi-hat inertia": lambda h, t: np.r_[t[:4], h[4:]],
                "only the first moments from phi-hat": lambda h, t: np.r_[t[0], h[1:4], t[4:]],
                "only the mass from phi-hat": lambda h, t: np.r_[h[0], t[1:]]}
    errs = {}
    for name, make in variants.items():
        errs[name] = np.array([signed_error(make(np.array(r["phi_hat"]),
                                                 np.array(r["phi_true"])), r)
                               for r in rows])
    e = errs["phi-hat"]
    print(f"{len(rows)} switches: signed mean {e.mean():.2f} deg, mean error "
          f"{np.abs(e).mean():.2f}, negative {100 * (e < 0).mean():.0f} %")
    yaw = np.array([math.degrees(yaw_of(canonical_X_GO(np.array(r["X_GO_true"]).reshape(4, 4))))
                    for r in rows])
    for lo in range(-180, 180, 45):
        m = (yaw >= lo) & (yaw < lo + 45)
        if m.any():
            print(f"  true yaw [{lo}, {lo + 45}) deg: {m.sum():3d}, signed {e[m].mean():6.2f}")
    flip = np.array([np.sign(np.array(r["X_GO_true"]).reshape(4, 4)[2, 2]) for r in rows])
    for f in (-1.0, 1.0):
        print(f"  z_O {'down' if f < 0 else 'up'}: {int((flip == f).sum())}, "
              f"signed {e[flip == f].mean():.2f}")
    for name, v in errs.items():
        print(f"{name:40s} signed {v.mean():6.2f}  mean error {np.abs(v).mean():5.2f}")
    for k, name in enumerate(("I_xx", "I_xy", "I_xz", "I_yy", "I_yz", "I_zz")):
        v = []
        for r in rows:
            phi = np.array(r["phi_true"], dtype=float)
            phi[4 + k] = r["phi_hat"][4 + k]
            v.append(signed_error(phi, r))
        v = np.array(v)
        print(f"{'only ' + name + ' from phi-hat':40s} signed {v.mean():6.2f}  "
              f"mean error {np.abs(v).mean():5.2f}")


if __name__ == "__main__":
    main()
