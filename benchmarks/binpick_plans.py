"""Every planner call of the campaign's bin-picking trial, saved for offline re-planning
(BP diagnosis, read-only).

Runs the campaign's trial (``benchmarks.binpick_phi.run_monitored_trial``, bit-identical;
the simulation is only read) and pickles, per call of ``systems.planner.core.plan`` from
the cell's planner system, its inputs (depth image, intrinsics, X_WC, gripper, params), the
verdict of every hypothesis and, for the log only, the ground truth of every part at that
moment (its bore centre's pixel, depth and the bore axis' tilt from W_z), so that ``plan``
can be re-run on the same image with other code or params.

    python -m benchmarks.binpick_plans --seeds 7 23 --out results/bp/plans
    python -m benchmarks.binpick_plans --seeds $(seq 0 49) --max-time 0.2 --out results/bp/first
"""
from __future__ import annotations

import argparse
import collections
import json
import pickle
from pathlib import Path

import numpy as np
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import EventStatus

from benchmarks.binpick_phi import run_monitored_trial
from diagrams.campaign_trial import TrialSettings
from diagrams.pile import part_body
from systems.planner import planner_system as ps_mod


class _Context:
    """Simulator monitor keeping the root context (read by the plan wrapper)."""

    def __init__(self):
        self.cell, self.ctx = None, None

    def __call__(self, root_context):
        self.ctx = root_context
        return EventStatus.Succeeded()


def _truth(mon: _Context, X_WC: np.ndarray, intr) -> list[dict]:
    if mon.cell is None or mon.ctx is None:
        return []
    plant = mon.cell.plant
    pc = plant.GetMyContextFromRoot(mon.ctx)
    X_CW = np.linalg.inv(X_WC)
    rows = []
    for m in range(plant.num_model_instances()):
        mi = ModelInstanceIndex(m)
        name = plant.GetModelInstanceName(mi)
        if not name.startswith("part_"):
            continue
        X = plant.EvalBodyPoseInWorld(pc, part_body(plant, mi)).GetAsMatrix4()
        p_C = X_CW[:3, :3] @ X[:3, 3] + X_CW[:3, 3]
        tilt = float(np.degrees(np.arccos(min(abs(X[2, 2]), 1.0))))  # bore axis z_O vs W_z
        rows.append({"part": name, "u": float(p_C[0] / p_C[2] * intr.fx + intr.cx),
                     "v": float(p_C[1] / p_C[2] * intr.fy + intr.cy), "z_C": float(p_C[2]),
                     "tilt_deg": round(tilt, 1), "z_W": float(X[2, 3])})
    return rows


def run(seeds, out: Path, max_time: float | None = None) -> None:
    out.mkdir(parents=True, exist_ok=True)
    orig = ps_mod.plan
    calls: list = []
    mon = _Context()

    def plan(depth, intrinsics, X_WC=None, gripper=None, params=None):
        r = orig(depth, intrinsics, X_WC, gripper, params)
        calls.append({"depth": getattr(depth, "data", depth).copy(), "intrinsics": intrinsics,
                      "X_WC": X_WC.GetAsMatrix4(), "gripper": gripper, "params": params,
                      "status": r.status.value, "t": mon.ctx.get_time() if mon.ctx else None,
                      "truth": _truth(mon, X_WC.GetAsMatrix4(), intrinsics),
                      "verdicts": [(h.u, h.v, h.score, h.verdict.value, h.phi, h.d_a)
                                   for h in r.hypotheses]})
        return r

    ps_mod.plan = plan
    try:
        for seed in seeds:
            calls.clear()
            settings = TrialSettings() if max_time is None else TrialSettings(max_time=max_time)
            run_ = run_monitored_trial(seed, mon, settings)
            rec = {"failure": [r.failure for r in run_.state.records],
                   "end": run_.state.end.value}
            with open(out / f"seed{seed}.pkl", "wb") as f:
                pickle.dump(calls, f)
            summary = [{"status": c["status"], "verdicts": dict(collections.Counter(
                v[3] for v in c["verdicts"]))} for c in calls]
            print(seed, rec["failure"], rec["end"], json.dumps(summary), flush=True)
    finally:
        ps_mod.plan = orig


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", required=True)
    ap.add_argument("--out", type=Path, default=Path("results/bp/plans"))
    ap.add_argument("--max-time", type=float, default=None,
                    help="simulated time [s] (e.g. 0.2: the first image's plan only)")
    a = ap.parse_args(argv)
    run(a.seeds, a.out, a.max_time)


if __name__ == "__main__":
    main()
