"""Diagnosis (session 8): an unknown-objects trial, every 0.05 s while a part is held.

    python results/session8/slip_trace.py SEED [T_END]

The campaign's trial options (``diagrams.campaign_trial.cell_options_for``), then per row:
supervisor phase, the wrist F/T reading (|force|, |torque|, the torque about the jaws'
closing axis), and ground truth of the held part in the gripper frame (how far it moved and
turned since the first row it was held).  STANDBY=0 in the environment: CellOptions.standby
False (session 7's motion, under which the README's seed-24 slip was traced)."""

import dataclasses
import os
import sys

import numpy as np

from diagrams.campaign_trial import TrialSettings, cell_options_for
from diagrams.cell_run import start_cell


def main() -> None:
    seed = int(sys.argv[1]) if len(sys.argv) > 1 else 24
    t_end = float(sys.argv[2]) if len(sys.argv) > 2 else 12.0
    options = cell_options_for("unknown-objects", seed, TrialSettings())
    if os.environ.get("STANDBY") == "0":
        options = dataclasses.replace(options, standby=False)
    cell, sim, ctx = start_cell(options)
    sup = cell.supervisor
    sup_ctx = sup.GetMyContextFromRoot(ctx)
    t, period, next_print = 0.0, options.sleep.period, 0.0
    X0 = None
    last_phase = None
    while t < t_end:
        t += period
        sim.AdvanceTo(t)
        cell.sleeper.update(ctx)
        s = sup.get_state(sup_ctx)
        if s.phase.value != last_phase:
            print(f"t={t:6.3f} phase -> {s.phase.value}", flush=True)
            last_phase = s.phase.value
        if t + 1e-9 < next_print:
            continue
        next_print += 0.05
        if not s.grasped_part:
            X0 = None
            continue
        F = sup.forces_port.Eval(sup_ctx)[sup._ft_index]
        truth = sup._truth
        truth.bind(lambda: sup.poses_port.Eval(sup_ctx))
        X = truth.X_GO(s.grasped_part)
        if X0 is None or X0[0] != s.grasped_part:
            X0 = (s.grasped_part, X)
        R = X0[1][:3, :3].T @ X[:3, :3]
        turn = np.degrees(np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1)))
        tau = F.rotational()
        print(f"t={t:6.3f} {s.phase.value:9s} |f|={np.linalg.norm(F.translational()):6.2f}N "
              f"tau={np.round(tau, 3)} dp={1e3 * np.linalg.norm(X[:3, 3] - X0[1][:3, 3]):6.2f}mm "
              f"turn={turn:6.2f}deg part={s.grasped_part}", flush=True)
        if s.end.value != "running":
            break


if __name__ == "__main__":
    main()
