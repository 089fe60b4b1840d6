"""One campaign trial run alone, with the campaign's options, and its attempts' records:

    python results/session17/run_trial.py bin-picking 133
    python results/session17/run_trial.py unknown-objects 72 --parts 6

Run it with ``PYTHONPATH=WORKTREE`` from a git worktree to run a variant.  Prints the
error that stopped the run, or where every part ended and, per attempt (pick or
rearrangement), its outcome, part, start, grasp-angle error, minimum J_KL and static load."""

import argparse
import json

from diagrams.campaign_trial import TrialSettings, cell_options_for
from diagrams.cell_run import run_cell


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("experiment", choices=("bin-picking", "unknown-objects"))
    ap.add_argument("seed", type=int)
    ap.add_argument("--parts", type=int, default=6)
    args = ap.parse_args()
    settings = TrialSettings(n_parts=args.parts)
    options = cell_options_for(args.experiment, args.seed, settings)
    try:
        run = run_cell(options, None, max_time=settings.max_time, record=False)
    except RuntimeError as error:  # e.g. SAP did not converge: the campaign records it
        print("error", str(error)[:200])
        return
    print("ok, sim", round(run.sim_time, 3), "accounting", json.dumps(run.accounting))
    for c in run.state.records:
        jkl = [j for _, j in c.jkl_trace]
        print(c.index, c.kind, c.failure or "ok", c.part, f"t0 {c.t_start:.2f}",
              "angle error", round(c.angle_error_deg, 3),
              "J_KL min", round(min(jkl), 3) if jkl else None,
              "load tilt", round(c.load_tilt_deg, 2))


if __name__ == "__main__":
    main()
