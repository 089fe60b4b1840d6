"""Diagnosis (session 11): why a bin-picking trial ends ``no_valid_pose`` before any
attempt.  Runs the campaign's bin-picking trial for each SEED to its end (at most 30 s) and
prints the end reason and the last plan's hypotheses by verdict, with the approach depths
d_a [mm] of those rejected as too shallow (session 9's end_verdicts.py for bin picking).

    python results/session11/binpick_end_verdicts.py SEED [SEED ...]
"""

import sys
from collections import Counter

from diagrams.campaign_trial import TrialSettings, cell_options_for
from diagrams.cell_run import start_cell


def main() -> None:
    for seed in [int(a) for a in sys.argv[1:]]:
        options = cell_options_for("bin-picking", seed, TrialSettings())
        cell, sim, ctx = start_cell(options)
        sup = cell.supervisor
        sup_ctx = sup.GetMyContextFromRoot(ctx)
        t = 0.0
        while t < 30.0:
            t += 0.02
            sim.AdvanceTo(t)
            cell.sleeper.update(ctx)
            s = sup.get_state(sup_ctx)
            if s.end.value != "running":
                break
        hyps = cell.planner.GetOutputPort("hypotheses").Eval(
            cell.planner.GetMyContextFromRoot(ctx))
        shallow = sorted(round(1e3 * h.d_a, 1) for h in hyps
                         if h.verdict.value == "approach_too_shallow")
        print(seed, s.end.value, round(t, 2), len(s.records),
              dict(Counter(h.verdict.value for h in hyps)), shallow, flush=True)


if __name__ == "__main__":
    main()
