"""Diagnosis (session 7): the inertial chain during a known-mode transfer, every 0.1 s.

    python results/session7/est_trace.py [PARTS] [SEED] [T_END]

Prints the supervisor phase, the estimator's status, sample count and mass, the SKLD J_KL,
the jaw opening and the true pose of the held rod in the gripper (ground truth: does it
move in the jaws?)."""

import sys

import numpy as np

import diagrams.station as station
from diagrams.cell_run import start_cell
from diagrams.pile import PileConfig
from systems.inertial.consistency import EstimateStatus


def main() -> None:
    parts = int(sys.argv[1]) if len(sys.argv) > 1 else 4
    seed = int(sys.argv[2]) if len(sys.argv) > 2 else 0
    t_end = float(sys.argv[3]) if len(sys.argv) > 3 else 7.0
    options = station.CellOptions(pile=PileConfig(pile_type="piston_rods", n_parts=parts,
                                                  random_seed=seed), mode="known",
                                  random_seed=seed)
    cell, sim, ctx = start_cell(options)
    sup_ctx = cell.supervisor.GetMyContextFromRoot(ctx)
    est = cell.estimation.estimator
    est_ctx = est.GetMyContextFromRoot(ctx)
    skld = cell.estimation.switch
    skld_ctx = skld.GetMyContextFromRoot(ctx)
    t, period, next_print = 0.0, options.sleep.period, 0.1
    X0 = None  # (part, X_GO at the first print with it held)
    while t < t_end:
        t += period  # the cadence of diagrams.cell_run.run_cell
        sim.AdvanceTo(t)
        cell.sleeper.update(ctx)
        if t + 1e-9 < next_print:
            continue
        next_print += 0.1
        s = cell.supervisor.get_state(sup_ctx)
        phi = est.phi_output.Eval(est_ctx)
        status = EstimateStatus(int(est.status_output.Eval(est_ctx)[0]))
        n = est.n_samples_output.Eval(est_ctx)[0]
        J = skld.GetOutputPort("J_KL").Eval(skld_ctx)[0]
        mode = est.mode_input.Eval(est_ctx)[0]
        change = est.grasp_change_output.Eval(est_ctx)
        std = np.sqrt(np.clip(np.diag(est.Sigma_output.Eval(est_ctx).reshape(10, 10)), 0, None))
        row = (f"t={t:5.2f} {s.phase.value:9s} {status.name:13s} mode={mode:.0f} n={n:6.0f} "
               f"m={phi[0]:7.3f} J={J:9.3g} chg={change[0]:.2f}/{change[1]:.0f} "
               f"std m={std[0]:.3f} mc={1e3 * std[1:4].max():.2f}e-3 "
               f"I={1e4 * std[4:10].max():.2f}e-4")
        if s.grasped_part:
            truth = cell.supervisor._truth  # ground truth (diagnosis only)
            truth.bind(lambda: cell.supervisor.poses_port.Eval(sup_ctx))
            X = truth.X_GO(s.grasped_part)
            if X0 is None or X0[0] != s.grasped_part:
                X0 = (s.grasped_part, X)
            R = X0[1][:3, :3].T @ X[:3, :3]
            turn = np.degrees(np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1)))
            row += (f" dp_GO={1e3 * np.linalg.norm(X[:3, 3] - X0[1][:3, 3]):5.2f}mm "
                    f"turn={turn:5.2f}deg part={s.grasped_part[:7]}")
        print(row, flush=True)
        if s.end.value != "running":
            break


if __name__ == "__main__":
    main()
