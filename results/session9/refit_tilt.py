"""Offline: the inner grasp's pose fit re-run on the cell's own estimates, per prior variant.

    python results/session9/refit_tilt.py PHI_AT_SWITCH.jsonl [...]

Input: ``benchmarks.binpick_phi``'s ``phi_at_switch.jsonl`` (per switch of the campaign's
bin-picking trials: phi-hat, Sigma-phi, jaw opening and insertion, the true X_GO).  For
each variant of the tilt priors (session 8's, others, ``CELL_POSE_PARAMS``), the cell's
pose chain (``estimate_grasp_pose`` then ``with_estimated_pitch`` and ``canonical_X_GO(keep_roll)``,
as the supervisor places) is re-run on the same phi-hat; printed per variant: the yaw
error (the campaign's grasp-angle error) and the bore-axis error against the truth [deg],
mean / p90 / max.  No simulation: the same data for every variant."""

import dataclasses
import json
import sys

import numpy as np

from benchmarks.binpick_phi import bore_axis_error_deg, placed_X_GO, yaw_error_deg
from diagrams.inertial_chain import CELL_POSE_PARAMS

S8 = dataclasses.replace(CELL_POSE_PARAMS, tilt_sigma=0.35, tilt_y_sigma=0.2)  # session 8
VARIANTS = {  # (the first: the code the records were made with)
    "session 8 (tilt_x 0.35, tilt_y 0.2 rad)": S8,
    "tilt_y 0.15": dataclasses.replace(S8, tilt_y_sigma=0.15),
    "tilt_y 0.1": dataclasses.replace(S8, tilt_y_sigma=0.1),
    "tilt_y 0.07": dataclasses.replace(S8, tilt_y_sigma=0.07),
    "tilt_y 0.05": dataclasses.replace(S8, tilt_y_sigma=0.05),
    "tilt_y 0.02": dataclasses.replace(S8, tilt_y_sigma=0.02),
    "no tilt_y": dataclasses.replace(S8, tilt_y_sigma=None),
    "tilt_x 0.25, tilt_y 0.1": dataclasses.replace(S8, tilt_sigma=0.25, tilt_y_sigma=0.1),
    "tilt_x 0.5, tilt_y 0.1": dataclasses.replace(S8, tilt_sigma=0.5, tilt_y_sigma=0.1),
    "tilt_x 0.2, tilt_y 0.07": dataclasses.replace(S8, tilt_sigma=0.2, tilt_y_sigma=0.07),
    "no depth prior (pitch only)": dataclasses.replace(S8, hole_face_offset=None),
    "the cell now (CELL_POSE_PARAMS)": CELL_POSE_PARAMS,
}


def main() -> None:
    rows = [json.loads(line) for f in sys.argv[1:] for line in open(f) if line.strip()]
    tx = [r["tilt_x_deg"] for r in rows]
    ty = [r["tilt_y_deg"] for r in rows]
    print(f"{len(rows)} switches; true tilt about x_G |mean| {np.mean(np.abs(tx)):.1f} "
          f"p90 {np.percentile(np.abs(tx), 90):.1f} deg, about y_G |mean| "
          f"{np.mean(np.abs(ty)):.1f} p90 {np.percentile(np.abs(ty), 90):.1f} deg")
    results = {}
    for name, params in VARIANTS.items():
        yaw, axis = [], []
        for r in rows:
            X, Xt = placed_X_GO(r, params), np.array(r["X_GO_true"]).reshape(4, 4)
            yaw.append(yaw_error_deg(X, Xt))
            axis.append(bore_axis_error_deg(X, Xt))
        results[name] = (yaw, axis)
        print(f"{name:32s} yaw mean {np.mean(yaw):.3f} p90 {np.percentile(yaw, 90):.2f} "
              f"max {max(yaw):.2f} | bore axis mean {np.mean(axis):.2f} "
              f"p90 {np.percentile(axis, 90):.1f} max {max(axis):.1f}", flush=True)
    base = results[next(iter(VARIANTS))][0]
    logged = [r.get("logged_angle_err") for r in rows]
    d = [abs(a - b) for a, b in zip(base, logged) if b is not None]
    # (the monitor reads phi-hat in the switch's step, the cell's pose system a sample
    # apart, and the cell may break a tie with the image clue)
    print(f"the cell variant against the campaign's logged angle error: |difference| "
          f"median {np.median(d):.3f}, max {max(d):.3f} deg over {len(d)}")


if __name__ == "__main__":
    main()
