"""Diagnosis (session 8): does an image taken with the arm at the standby pose plan like one
taken at home?  For the seeds FIRST..END-1 (the campaign trial options, the
standby move off), the arm is parked at home and then at ``logic.standby_pose`` (made the
run's home pose); prints the first plan's status, hypotheses, accepted count and pose.

    python results/session8/standby_plan.py FIRST END [EXPERIMENT]

EXPERIMENT: unknown-objects (default: outer grasps) or bin-picking (inner grasps).
"""

import dataclasses
import functools
import sys
from collections import Counter

import numpy as np

import diagrams.station as station
from diagrams.campaign_trial import TrialSettings, cell_options_for
from diagrams.cell_run import start_cell
from systems.supervisor.logic import standby_pose
from systems.supervisor.state import SupervisorConfig

EXPERIMENT = sys.argv[3] if len(sys.argv) > 3 else "unknown-objects"


def first_plan(seed: int):
    options = dataclasses.replace(cell_options_for(EXPERIMENT, seed, TrialSettings()),
                                  standby=False)
    cell, sim, ctx = start_cell(options)
    sup = cell.supervisor
    t = 0.0
    while t < 0.19:  # one image (0.134 s) and the planner budget (0.05 s)
        t += 0.002
        sim.AdvanceTo(t)
    best = sup.plan_port.Eval(sup.GetMyContextFromRoot(ctx))
    hyps = cell.planner.GetOutputPort("hypotheses").Eval(cell.planner.GetMyContextFromRoot(ctx))
    accepted = sum(h.verdict.value == "accepted" for h in hyps)
    p = None if best.pose is None else tuple(np.round(best.pose.X_WG.translation() * 1e3, 1))
    return best.status.value, len(hyps), accepted, p


def main() -> None:
    default = SupervisorConfig()
    q_standby = tuple(standby_pose(default.home_q, default.view_margin))
    original = station.SupervisorConfig
    totals = Counter()
    try:
        for seed in range(int(sys.argv[1]), int(sys.argv[2])):
            row = []
            for where in ("home", "standby"):
                station.SupervisorConfig = original if where == "home" else \
                    functools.partial(original, home_q=q_standby)
                row.append(first_plan(seed))
                totals[(where, row[-1][0])] += 1
            print(seed, row, flush=True)
    finally:
        station.SupervisorConfig = original
    print(dict(totals))


if __name__ == "__main__":
    main()
