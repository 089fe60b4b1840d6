"""One bin-picking trial with the estimator traced (the F/T calibration bug, seed 133):

    PYTHONPATH=WORKTREE python results/session18/calibration_trace.py SEED

Every 0.1 s of each transfer, place and calibration from the fourth attempt on: the
estimator's status (an EstimateStatus), sample count, mass and COM estimate, their standard
deviations and the calibrated F/T offsets [N x3, N m x3]."""

import sys

import numpy as np
from capture import captured_cell  # (this directory)

import diagrams.cell_run as cell_run
from diagrams.campaign_trial import TrialSettings, cell_options_for

PHASES = ("transfer", "place", "calibrate")


def main(seed: int) -> None:
    def progress(t, s):
        if s.cycle.index < 3 or s.phase.value not in PHASES:
            return
        est = cap["cell"].estimation.estimator
        ec = est.GetMyContextFromRoot(cap["ctx"])
        phi = est.phi_output.Eval(ec)
        sd = np.sqrt(np.clip(np.diag(est.Sigma_output.Eval(ec).reshape(10, 10)), 0, None))
        print(f"t {t:.2f} cyc {s.cycle.index} {s.phase.value} active {s.estimation_active}"
              f" status {est.status_output.Eval(ec)[0]:.0f}"
              f" n {est.n_samples_output.Eval(ec)[0]:.0f} m {phi[0]:.4f}"
              f" c {phi[1:4] / phi[0]} sd_m {sd[0]:.4f} sd_mc {sd[1:4]}"
              f" sd_I {sd[4:].max():.2e} offsets {est.offsets(ec)[:6]}", flush=True)

    np.set_printoptions(precision=5, linewidth=220)
    settings = TrialSettings()
    options = cell_options_for("bin-picking", seed, settings)
    with captured_cell() as cap:
        cell_run.run_cell(options, None, max_time=settings.max_time, record=False,
                          progress=progress)


if __name__ == "__main__":
    main(int(sys.argv[1]))
