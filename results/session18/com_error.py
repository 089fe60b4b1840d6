"""Where the grasp-angle error comes from: at each switch of a bin-picking trial, the
estimated load against the truth, in the gripper frame G (ground truth, diagnosis only):

    python results/session18/com_error.py SEED [SEED ...]

Per switch: the angle error (as logged), the COM error in G [mm] (phi-hat's COM against
the rod's true COM at the switch), its component across the rod's axis (what turns the
angle about z_G), the mass error [g], and the F/T calibration's offset error (the
calibrated offset against the sensor's true per-seed offset) [N, N mm]."""

import sys

import numpy as np
from capture import captured_cell  # (this directory)

import diagrams.cell_run as cell_run
from diagrams.campaign_trial import TrialSettings, cell_options_for
from models.parts import PART_LIBRARY
from models.specs import GRIPPER
from systems.sensors.ft_sensor import ft_offset

P_OC = np.asarray(PART_LIBRARY["piston_rod"].p_OBcm, dtype=float)
TRACE = False


def run(seed: int) -> list[dict]:
    rows, seen = [], set()

    def progress(t, s):
        cell, ctx = captured["cell"], captured["ctx"]
        key = s.cycle.index
        if TRACE and s.grasped_part and s.phase.value in ("transfer", "depart"):
            sup = cell.supervisor
            truth = sup._truth
            truth.bind(lambda: sup.poses_port.Eval(sup.GetMyContextFromRoot(ctx)))
            X = truth.X_GO(s.grasped_part)
            p = 1e3 * (X[:3, 3] + X[:3, :3] @ P_OC)
            print(f"  trace t {t:.2f} {s.phase.value} since transfer {t - s.transfer_t0:.2f}"
                  f" switched {s.switched} p_GC_true {p.round(3)}", flush=True)
        if not s.switched or key in seen or s.X_GO_true_est is None:
            return
        seen.add(key)
        est = cell.estimation.estimator
        ec = est.GetMyContextFromRoot(ctx)
        phi = est.phi_output.Eval(ec)
        m = phi[0]
        p_SC = phi[1:4] / m
        p_GC = p_SC - np.asarray(GRIPPER.p_SG)  # X_GS = Trans(-p_SG)
        X = s.X_GO_true_est
        p_GC_true = X[:3, 3] + X[:3, :3] @ P_OC
        axis = X[:3, 0] / np.linalg.norm(X[:3, 0])  # the rod's long axis (x_O) in G
        d = p_GC - p_GC_true
        across = np.cross([0.0, 0.0, 1.0], axis[:2].tolist() + [0.0])
        across /= max(np.linalg.norm(across), 1e-9)
        ft = cell.estimation.ft
        fc = ft.GetMyContextFromRoot(ctx)
        fseed = int(fc.get_numeric_parameter(0).value()[0])
        off_err = est.offsets(ec)[:6] - ft_offset(fseed)
        rows.append(dict(seed=seed, cycle=key, angle_err=s.cycle.angle_error_deg,
                         dcom_mm=1e3 * d, across_mm=1e3 * float(d @ across),
                         lever_mm=1e3 * float(np.linalg.norm(p_GC_true[:2])),
                         mass_g=1e3 * m, dF_N=off_err[:3], dtau_Nmm=1e3 * off_err[3:]))

    settings = TrialSettings()
    options = cell_options_for("bin-picking", seed, settings)
    with captured_cell() as captured:
        cell_run.run_cell(options, None, max_time=settings.max_time, progress=progress,
                          record=False)
    return rows


if __name__ == "__main__":
    np.set_printoptions(precision=3, suppress=True)
    if "--trace" in sys.argv:
        sys.argv.remove("--trace")
        TRACE = True
    for seed in map(int, sys.argv[1:]):
        for r in run(seed):
            print(r["seed"], r["cycle"], f"ang {r['angle_err']:.3f}", "dcom", r["dcom_mm"],
                  f"across {r['across_mm']:+.3f} lever {r['lever_mm']:.1f}",
                  f"m {r['mass_g']:.1f}", "dF", r["dF_N"], "dtau", r["dtau_Nmm"], flush=True)
