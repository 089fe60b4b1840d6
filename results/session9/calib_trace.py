"""Diagnosis (session 9): the estimator's sensor offsets at each supervisor phase change.

    python results/session9/calib_trace.py SEED [EXPERIMENT]

The offsets are constant per seed (systems/sensors), so every calibration should give the
same F/T offset and IMU biases; prints, per phase change, the offsets' change from the
first calibration (F/T force N, torque N m, gyro rad/s, accel m/s^2), the calibration
window's sample counts, and the true offsets (the sensors' own draws)."""

import sys

import numpy as np

from diagrams.campaign_trial import TrialSettings, cell_options_for
from diagrams.cell_run import start_cell
from systems.sensors.ft_sensor import ft_offset
from systems.sensors.imu import imu_biases


def main() -> None:
    seed = int(sys.argv[1])
    experiment = sys.argv[2] if len(sys.argv) > 2 else "bin-picking"
    options = cell_options_for(experiment, seed, TrialSettings())
    cell, sim, ctx = start_cell(options)
    sup_ctx = cell.supervisor.GetMyContextFromRoot(ctx)
    est = cell.estimation.estimator
    est_ctx = est.GetMyContextFromRoot(ctx)
    true = np.concatenate([ft_offset(options.random_seed), *imu_biases(options.random_seed)])
    t, period, last = 0.0, options.sleep.period, None
    while t < 20.0:
        t += period
        sim.AdvanceTo(t)
        cell.sleeper.update(ctx)
        s = cell.supervisor.get_state(sup_ctx)
        key = (s.phase.value, len(s.records))
        if key != last:
            st = est._st(est_ctx)
            d = st.offsets - true
            print(f"{t:6.3f} {s.phase.value:10s} rec={len(s.records)} mode={st.mode} "
                  f"n={st.calib_n:4d} still={st.still_n:4d} "
                  f"dF={np.linalg.norm(d[:3]):.3f} dT={np.linalg.norm(d[3:6]):.4f} "
                  f"dg={np.linalg.norm(d[6:9]):.5f} da={np.linalg.norm(d[9:12]):.4f}",
                  flush=True)
            last = key
        if s.end.value != "running":
            break
    for r in s.records:
        print(r.failure or "ok", r.angle_error_deg)


if __name__ == "__main__":
    main()
