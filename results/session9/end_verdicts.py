"""Diagnosis (session 9): why an unknown-objects trial ends.  Runs the campaign's trial
for each SEED to its end and prints the end reason and the last plan's hypotheses by
verdict, with the approach depths d_a [mm] of those rejected as too shallow.

    python results/session9/end_verdicts.py SEED [SEED ...]
"""

import sys
from collections import Counter

from diagrams.campaign_trial import TrialSettings, cell_options_for
from diagrams.cell_run import start_cell


def main(seeds, experiment: str = "unknown-objects") -> None:
    """(session 11: ``experiment`` also "bin-picking", results/session11/binpick_end_verdicts.py)"""
    for seed in seeds:
        options = cell_options_for(experiment, seed, TrialSettings())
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
        print(seed, options.pile.pile_type, s.end.value, round(t, 2), len(s.records),
              dict(Counter(h.verdict.value for h in hyps)), shallow, flush=True)


if __name__ == "__main__":
    main([int(a) for a in sys.argv[1:]])
