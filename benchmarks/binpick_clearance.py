"""Inner grasps of the campaign's bin-picking trial: the planned poses' closed-jaw clearance
and the tips' depth below the rim beside the jaws (B7 diagnosis, read-only).

Runs ``diagrams.campaign_trial.run_trial`` in this process (bit-identical to the campaign's
record) and records, for every pose the planner accepts (in order), its ``clearance``,
``d_a``, ``approach_depth`` and the depth of the tips below the lower side's rim top
(``evaluate._rim_depth``, computed whether or not ``PlannerParams.inner_rim_depth`` uses it).

    python -m benchmarks.binpick_clearance --seeds 5 6 11 14 40 --out results/b7/clearance
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from diagrams.campaign_trial import TrialSettings, run_trial
from systems.planner import core as core_mod
from systems.planner import evaluate as ev_mod


def run(seeds, out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    orig_eval, orig_rim = core_mod.evaluate, ev_mod._rim_depth
    log: list[dict] = []
    last_rim: list = [None]

    def rim(D, valid, xg, strip, z_tips, hi, reach):
        r = orig_rim(D, valid, xg, strip, z_tips, hi, reach)
        last_rim[0] = None if r is None else (z_tips, r)
        return r

    def evaluate(scene, u, v, want_patch):
        last_rim[0] = None
        e = orig_eval(scene, u, v, want_patch)
        if e.verdict.value == "accepted" and e.p_CG is not None:
            row = {"u": float(u), "v": float(v), "clearance_mm": 1e3 * float(e.clearance),
                   "d_a_mm": 1e3 * float(e.d_a), "d_mm": 1e3 * float(e.approach_depth),
                   "z_ref": float(e.p_CG[2])}
            if scene.params.mode.value == "inner":  # valid pixels under the closed jaws
                g = scene.gripper
                intr = scene.intrinsics
                D = scene.depth
                cphi, sphi = np.cos(e.phi), np.sin(e.phi)
                dX = scene.u_offset * D / intr.fx - e.p_CG[0]
                dY = scene.v_offset * D / intr.fy - e.p_CG[1]
                xg, yg = np.abs(cphi * dX + sphi * dY), np.abs(-sphi * dX + cphi * dY)
                hi, hy = g.opening_min / 2.0 + g.jaw_size[0], g.jaw_size[1] / 2.0
                for name, m in (("fp", 0.0), ("fp2", 0.002), ("fp4", 0.004)):
                    box = (xg <= hi + m) & (yg <= hy + m)
                    row[f"valid_{name}"] = float(scene.valid[box].mean())
                    row[f"n_{name}"] = int(box.sum())
            if last_rim[0] is None and scene.params.mode.value == "inner":
                # the check is off: measure it here the same way
                cphi, sphi = np.cos(e.phi), np.sin(e.phi)
                g, p = scene.gripper, scene.params
                intr = scene.intrinsics
                D, valid = scene.depth, scene.valid
                X = scene.u_offset * D / intr.fx
                Y = scene.v_offset * D / intr.fy
                dX, dY = X - e.p_CG[0], Y - e.p_CG[1]
                xg, yg = cphi * dX + sphi * dY, -sphi * dX + cphi * dY
                strip = np.abs(yg) <= g.jaw_size[1] / 2.0
                z_tips = e.p_CG[2] + e.approach_depth - p.depth_tolerance
                r = orig_rim(D, valid, xg, strip, z_tips, g.opening_min / 2.0 + g.jaw_size[0],
                             g.opening_max / 2.0 + g.jaw_size[0])
                last_rim[0] = None if r is None else (z_tips, r)
            if last_rim[0] is not None:
                z_tips, r = last_rim[0]
                row["tips_below_rim_mm"] = 1e3 * float(z_tips + scene.params.depth_tolerance - r)
            log.append(row)
        return e

    core_mod.evaluate, ev_mod._rim_depth = evaluate, rim
    try:
        with open(out / "clearance.jsonl", "w") as f:
            for seed in seeds:
                log.clear()
                rec = run_trial("bin-picking", seed, TrialSettings())
                row = {"seed": seed, "failure": rec["failure"], "success": rec["success"],
                       "end": rec["end"], "poses": list(log)}
                f.write(json.dumps(row) + "\n")
                f.flush()
                print(seed, rec["failure"], [(round(p["clearance_mm"], 2),
                                              round(p.get("tips_below_rim_mm", np.nan), 1),
                                              round(p.get("valid_fp", np.nan), 2),
                                              round(p.get("valid_fp2", np.nan), 2),
                                              round(p.get("valid_fp4", np.nan), 2))
                                             for p in log], flush=True)
    finally:
        core_mod.evaluate, ev_mod._rim_depth = orig_eval, orig_rim


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", required=True)
    ap.add_argument("--out", type=Path, default=Path("results/b7/clearance"))
    a = ap.parse_args(argv)
    run(a.seeds, a.out)


if __name__ == "__main__":
    main()
