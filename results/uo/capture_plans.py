"""Saves the planner's input (depth image, X_WC) and its plan at the approach of the given
attempts of unknown-objects trials (the campaign's options), for offline analysis:
``PYTHONPATH=. python results/uo/capture_plans.py OUTDIR SEED:ATTEMPT...``.
The part poses are saved too (ground truth, for the diagnosis only)."""
import pickle
import sys
from pathlib import Path

import numpy as np

from diagrams.campaign_trial import TrialSettings, cell_options_for
from diagrams.cell_run import start_cell
from diagrams.pile import part_body
from systems.supervisor.state import Phase


def capture(seed: int, attempt: int, out: Path, max_time: float = 90.0) -> None:
    opts = cell_options_for("unknown-objects", seed, TrialSettings())
    cell, sim, ctx = start_cell(opts)
    pc = cell.plant.GetMyMutableContextFromRoot(ctx)
    sc = cell.supervisor.GetMyContextFromRoot(ctx)
    plc = cell.planner.GetMyContextFromRoot(ctx)
    names = [cell.plant.GetModelInstanceName(m) for m in cell.part_instances]
    bodies = [part_body(cell.plant, m) for m in cell.part_instances]
    t, period, last, k = 0.0, opts.sleep.period, None, -1
    while t < max_time - 1e-9:
        t = min(t + period, max_time)
        sim.AdvanceTo(t)
        cell.sleeper.update(ctx)
        ph = cell.supervisor.get_state(sc).phase
        if ph is Phase.APPROACH and last is not Phase.APPROACH:
            k += 1
            if k == attempt:
                result = cell.planner.latest_result(plc)
                depth = np.array(cell.planner.get_depth_image_input_port().Eval(plc).data)
                X_WC = cell.planner.get_X_WC_input_port().Eval(plc)
                rec = {"seed": seed, "attempt": attempt, "t": t, "depth": depth,
                       "X_WC": X_WC.GetAsMatrix4(), "params": cell.planner._params,
                       "intrinsics": cell.planner._intrinsics, "pose": result.best,
                       "hypotheses": result.hypotheses,
                       "parts": {n: cell.plant.EvalBodyPoseInWorld(pc, b).GetAsMatrix4()
                                 for n, b in zip(names, bodies)}}
                with open(out / f"plan_{seed}_{attempt}.pkl", "wb") as f:
                    pickle.dump(rec, f)
                print(seed, attempt, "t", t, "pose", result.best and result.best.as_dict())
                return
        last = ph
    print(seed, attempt, "not reached")


if __name__ == "__main__":
    out = Path(sys.argv[1])
    out.mkdir(parents=True, exist_ok=True)
    for arg in sys.argv[2:]:
        s, a = arg.split(":")
        capture(int(s), int(a), out)
