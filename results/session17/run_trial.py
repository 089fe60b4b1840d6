"""One campaign trial run alone, as the campaign runs it, with its attempts' records:

    python results/session17/run_trial.py bin-picking 133
    python results/session17/run_trial.py unknown-objects 72 --parts 6

Run it with ``PYTHONPATH=WORKTREE`` from a git worktree to run a variant.  Prints the
status, the error (if any), the failures, the angle errors, and per attempt its kind, part,
minimum J_KL and static load (bin picking only: the records come from a second run)."""

import argparse
import json

from diagrams.campaign_trial import TrialSettings, cell_options_for, run_trial


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("experiment", choices=("bin-picking", "unknown-objects"))
    ap.add_argument("seed", type=int)
    ap.add_argument("--parts", type=int, default=6)
    args = ap.parse_args()
    settings = TrialSettings(n_parts=args.parts)
    t = run_trial(args.experiment, args.seed, settings)
    print(t["status"], (t["error"] or "")[:200], "sim", round(t["sim_time"], 3))
    print("failures", t["failure"], "angle errors", t["angle_error_deg"])
    print("accounting", json.dumps(t["accounting"]))
    if args.experiment != "bin-picking" or t["status"] != "ok":
        return
    from diagrams.cell_run import run_cell

    run = run_cell(cell_options_for(args.experiment, args.seed, settings), None,
                   max_time=settings.max_time, record=False)
    for c in run.state.records:
        jkl = [j for _, j in c.jkl_trace]
        print(c.index, c.kind, c.failure or "ok", c.part, f"t0 {c.t_start:.2f}",
              "J_KL min", round(min(jkl), 3) if jkl else None,
              "load tilt", round(c.load_tilt_deg, 2))


if __name__ == "__main__":
    main()
