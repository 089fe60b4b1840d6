"""Capture the images the cell planned each approach on, and plan them again (session 14).

    python results/session14/plan_replay.py capture SEED DIR    # runs the campaign trial
    python results/session14/plan_replay.py replan DIR/plan_*.npz

``capture`` runs unknown-objects trial SEED as the campaign does, with a simulator monitor
(the run is unchanged), and saves per approach the planner's depth image, camera pose and
the pose it approaches (``DIR/plan_SEED_K.npz``).  ``replan`` runs Algorithm 1 on each
saved image with the cell's unknown-mode parameters and prints the best pose and the
first verdicts with ``THIN_WALL`` off and at aspects 1.9, 2.0, 2.5 and 3.0 (which brackets
the wall's span over its width), and the strip profile across the saved pose's jaws (the
highest and the median surface per pixel column of the 14 mm jaw strip, relative to the
pose's reference depth; the raw image, before the planner's 3 x 3 median filter)."""

import dataclasses
import sys
from pathlib import Path

import numpy as np


def capture(seed: int, out: Path) -> None:
    from pydrake.systems.framework import EventStatus
    from watch import run_watched  # (this directory)

    out.mkdir(parents=True, exist_ok=True)
    snap, saved = {}, []

    def make_monitor(cell):
        intr = cell.planner._intrinsics

        def monitor(ctx):
            state = cell.supervisor.get_state(cell.supervisor.GetMyContextFromRoot(ctx))
            if state.vision.value == "plan" and snap.get("seq") != state.plan_request:
                pctx = cell.planner.GetMyContextFromRoot(ctx)
                img = cell.planner.get_input_port(0).Eval(pctx)
                snap.update(seq=state.plan_request, D=np.array(img.data, float)[:, :, 0],
                            X=cell.planner.get_X_WC_input_port().Eval(pctx).GetAsMatrix4())
            pose = getattr(state.plan, "pose", None)
            if pose is not None and pose is not snap.get("pose"):
                snap.update(pose=pose, pose_D=snap.get("D"), pose_X=snap.get("X"))
            if state.phase.value == "approach" and snap.get("done") != state.grasp_plan.seq:
                snap["done"] = state.grasp_plan.seq
                p = snap["pose"]
                np.savez_compressed(
                    out / f"plan_{seed}_{len(saved)}.npz", D=snap["pose_D"].astype(np.float32),
                    X_WC=snap["pose_X"], phi=p.phi, width=p.width, p_CG=p.p_CG,
                    approach=p.approach_depth, fx=intr.fx, fy=intr.fy, cx=intr.cx, cy=intr.cy)
                saved.append(len(saved))
            return EventStatus.Succeeded()

        return monitor

    run = run_watched("unknown-objects", seed, make_monitor)
    print(seed, [(r.success, r.failure) for r in run.state.records], f"{len(saved)} saved")


def replan(paths: list[str]) -> None:
    from pydrake.math import RigidTransform

    from diagrams.outer_grasp import MAX_LEVER, planning_gripper
    from models.bins import bin_interior_bounds
    from models.specs import GRIPPER
    from systems.planner import PlannerParams, plan
    from systems.planner.roi import bin_roi
    from systems.planner.types import CameraIntrinsics, GraspMode

    for path in paths:
        d = np.load(path)
        D = d["D"]
        intr = CameraIntrinsics(float(d["fx"]), float(d["fy"]), float(d["cx"]),
                                float(d["cy"]), D.shape[1], D.shape[0])
        X_WC = RigidTransform(d["X_WC"])
        base = PlannerParams(mode=GraspMode.OUTER, roi=bin_roi(X_WC, intr),
                             container=tuple(tuple(c) for c in bin_interior_bounds()),
                             max_lever=MAX_LEVER)
        print(f"{path}: the cell approached a pose {1e3 * float(d['width']):.1f} mm wide, "
              f"{1e3 * float(d['approach']):.1f} mm deep")
        for label, change in (("THIN_WALL off", {"thin_wall_width": None}),
                              *((f"aspect {a}", {"thin_wall_aspect": a})
                                for a in (1.9, 2.0, 2.5, 3.0))):
            r = plan(D.astype(np.float32), intr, X_WC, planning_gripper(GRIPPER),
                     dataclasses.replace(base, **change))
            best = "" if r.best is None else \
                f" width {1e3 * r.best.width:.1f} mm at ({r.best.u:.0f}, {r.best.v:.0f})"
            print(f"   {label}: {r.status.value}{best}; "
                  f"{[h.verdict.value for h in r.hypotheses][:7]}")
        xc, yc, z = (float(x) for x in d["p_CG"])
        v, u = np.mgrid[0:D.shape[0], 0:D.shape[1]]
        X = (u - float(d["cx"])) * D / float(d["fx"]) - xc
        Y = (v - float(d["cy"])) * D / float(d["fy"]) - yc
        c, s = np.cos(float(d["phi"])), np.sin(float(d["phi"]))
        xg, yg = c * X + s * Y, -s * X + c * Y
        strip = (np.abs(yg) <= GRIPPER.jaw_size[1] / 2) & (np.abs(xg) <= 0.012) \
            & np.isfinite(D)
        px = z * 2.0 / (float(d["fx"]) + float(d["fy"]))
        cols = np.round(xg[strip] / px).astype(int)
        for k in range(cols.min(), cols.max() + 1):
            vals = D[strip][cols == k]
            if vals.size:
                print(f"     x_G {1e3 * k * px:6.1f} mm: highest {1e3 * (vals.min() - z):6.1f}"
                      f" mm, median {1e3 * (np.median(vals) - z):6.1f} mm below z_ref")


if __name__ == "__main__":
    if sys.argv[1] == "capture":
        capture(int(sys.argv[2]), Path(sys.argv[3]))
    else:
        replan(sys.argv[2:])
