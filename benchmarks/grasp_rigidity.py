"""Bin picking: is the held rod rigid in the jaws while its inertial parameters are estimated?

``python -m benchmarks.grasp_rigidity --seeds 0 16 --out DIR`` runs the campaign's own
bin-picking trials (``benchmarks.binpick_phi.run_monitored_trial``: the simulation is only
read) and, from the plant's ground truth at every 2 ms step, reports per estimation window
(transfer start to the switch):

* **creep**: how far the rod turned (about the axes of S) and moved in S during the window;
* **rigid-body residual**: the F/T weld's true reaction wrench minus what the estimator's
  model predicts from the sensor frame's true motion, ``V(a - g, omega, alpha)
  (phi_gripper + phi_rod)``, with the vectors in the frame of the plant step's start as the
  cell's IMU gives them (``systems.sensors.imu``, ``step_start_frame``), RMS per axis;
  ``residual_imu_at_k_rms``: the same with the vectors in the frame at the sample, as
  Drake's Gyroscope and Accelerometer give them;
* **the same residual with the empty gripper** in the approach, for scale;
* **noise-free estimates**: the cell estimator's own recursion (its prefilter, RIV update
  and prior) run on the window's true, noise-free signals (instrument = regressor): on the
  true wrench with the IMU's vectors in the step-start frame (``noise_free``) and in the
  frame at the sample (``noise_free_imu_at_k``), and on the wrench a rod fixed at each
  sample's true pose would give, ``V (phi_gripper + phi_rod(t))`` (``rigid_rod``: what is
  left is the pose fit's own error); and the grasp angle the cell's pose chain gives on
  each, next to the estimator's phi-hat and the true phi at the switch.

One JSON line per window in DIR/windows.jsonl, the summary (medians) on stdout and in
DIR/summary.json.  Diagnosis for issue 7 section 2 (session 10): the estimator assumes a
rod fixed in the jaws; these figures say how far the simulated grasp is from that.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
from pathlib import Path

import numpy as np
from pydrake.math import RotationMatrix
from pydrake.systems.framework import EventStatus

from benchmarks.binpick_phi import placed_X_GO, run_monitored_trial, signed_yaw_error_deg
from diagrams.campaign_trial import TrialSettings
from diagrams.inertial_chain import cell_estimator_config
from diagrams.pile import part_body
from models.parts import PART_LIBRARY
from models.specs import GRIPPER
from systems.inertial.data_matrix import data_matrix_unchecked, phi_from_parts
from systems.inertial.estimator_system import EstimatorMode, prefilter_noise_gain
from systems.inertial.estimators import init_state, update
from systems.inertial.prefilter import Prefilter
from systems.inertial.reference import gripper_phi_S
from systems.supervisor.state import Phase


def rotation_angle_deg(R: np.ndarray) -> float:
    """The angle of a rotation matrix [deg]."""
    return math.degrees(RotationMatrix(np.asarray(R, dtype=float)).ToAngleAxis().angle())


def _rotvec_deg(R: np.ndarray) -> np.ndarray:
    """The rotation vector (axis times angle) of a rotation matrix [deg]."""
    aa = RotationMatrix(np.asarray(R, dtype=float)).ToAngleAxis()
    return np.degrees(aa.angle() * aa.axis())


def rigid_body_residual(wrench: np.ndarray, a_minus_g: np.ndarray, omega: np.ndarray,
                        alpha: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """``wrench - V(a - g, omega, alpha) phi`` (6) [N, N m]: what a rigid load with
    inertial parameters ``phi`` (about So, in S) does not explain of a wrench at S."""
    return np.asarray(wrench, dtype=float) - data_matrix_unchecked(
        np.asarray(a_minus_g, dtype=float), np.asarray(omega, dtype=float),
        np.asarray(alpha, dtype=float)) @ np.asarray(phi, dtype=float)


def _rms(rows: list[np.ndarray]) -> list[float]:
    a = np.asarray(rows)
    return np.sqrt((a**2).mean(axis=0)).tolist() if len(a) else [math.nan] * 6


class RigidityMonitor:
    """A Simulator monitor: the plant's truth at every step of the approach (empty gripper)
    and of each estimation window."""

    def __init__(self):
        self.cell = None
        self.samples: list[dict] = []
        self._last_t = -1.0
        self._step = None  # (plant step index, R_WS) of the last sample on the 2 ms grid
        self._R_prev = None  # R_WS one plant step before the current sample

    def __call__(self, root):
        t = root.get_time()
        if t <= self._last_t + 1e-9:
            return EventStatus.Succeeded()
        self._last_t = t
        cell = self.cell
        plant = cell.plant
        pc = plant.GetMyContextFromRoot(root)
        X_WS = cell.robot.sensor_frame.CalcPoseInWorld(pc)
        k = round(t / plant.time_step())
        if abs(t - k * plant.time_step()) > 1e-9:  # between plant steps (the camera's
            return EventStatus.Succeeded()  # events): the sensors sample on the grid only
        self._R_prev = self._step[1] if self._step and k == self._step[0] + 1 else None
        self._step = (k, X_WS.rotation().matrix())
        sup = cell.supervisor.get_state(cell.supervisor.GetMyContextFromRoot(root))
        est = cell.estimation.estimator
        mode = int(est._st(est.GetMyContextFromRoot(root)).mode)
        held = mode == EstimatorMode.ESTIMATE and sup.grasped_part and not sup.switched
        if not (held or sup.phase is Phase.APPROACH):
            return EventStatus.Succeeded()
        if self._R_prev is None:
            return EventStatus.Succeeded()
        S = cell.robot.sensor_frame
        R_SW = X_WS.rotation().inverse()
        B = S.body()
        A_all = plant.get_body_spatial_accelerations_output_port().Eval(pc)
        V_WB = plant.EvalBodySpatialVelocityInWorld(pc, B)
        p_BS_W = plant.EvalBodyPoseInWorld(pc, B).rotation() @ \
            S.GetFixedPoseInBodyFrame().translation()
        A_WS = A_all[int(B.index())].Shift(p_BS_W, V_WB.rotational())
        w_S = R_SW @ V_WB.rotational()
        al_S = R_SW @ A_WS.rotational()
        g_W = plant.gravity_field().gravity_vector()
        amg_S = R_SW @ (A_WS.translational() - g_W)
        F = plant.get_reaction_forces_output_port().Eval(pc)[int(cell.robot.ft_weld.index())]
        wrench = np.concatenate([F.translational(), F.rotational()])
        R_0k = self._R_prev.T @ X_WS.rotation().matrix()  # S at k -> S at the step's start
        opening = float(np.clip(sum(plant.GetPositions(pc, cell.robot.gripper)),
                                GRIPPER.opening_min, GRIPPER.opening_max))
        row = {"t": t, "held": bool(held), "transfer_t0": sup.transfer_t0,
               "part": sup.grasped_part, "wrench": wrench,
               "amg": R_0k @ amg_S, "w": R_0k @ w_S, "al": R_0k @ al_S,
               "amg_k": amg_S, "w_k": w_S, "al_k": al_S, "phi_g": gripper_phi_S(opening)}
        if held:
            body = part_body(plant, plant.GetModelInstanceByName(sup.grasped_part))
            X_WO = plant.EvalBodyPoseInWorld(pc, body)
            rod = PART_LIBRARY["piston_rod"]
            X_SO = X_WS.inverse() @ X_WO
            R = X_SO.rotation().matrix()
            row.update(X_SO=X_SO.GetAsMatrix4(),
                       phi_true=phi_from_parts(rod.mass, X_SO @ np.asarray(rod.p_OBcm),
                                               R @ np.asarray(rod.I_BBcm_O) @ R.T))
        self.samples.append(row)
        return EventStatus.Succeeded()


def window_summary(rows: list[dict]) -> dict:
    """The creep, the residuals and the noise-free estimates of one window."""
    X0, X1 = rows[0]["X_SO"], rows[-1]["X_SO"]
    dR = X1[:3, :3] @ X0[:3, :3].T
    total, at_k = [], []
    runs = {name: NoiseFreeEstimate() for name in ("noise_free", "noise_free_imu_at_k",
                                                   "rigid_rod")}
    for r in rows:
        V = data_matrix_unchecked(r["amg"], r["w"], r["al"])
        V_k = data_matrix_unchecked(r["amg_k"], r["w_k"], r["al_k"])
        total.append(r["wrench"] - V @ (r["phi_g"] + r["phi_true"]))
        at_k.append(r["wrench"] - V_k @ (r["phi_g"] + r["phi_true"]))
        runs["noise_free"].step(V, r["wrench"] - V @ r["phi_g"])
        runs["noise_free_imu_at_k"].step(V_k, r["wrench"] - V_k @ r["phi_g"])
        runs["rigid_rod"].step(V, V @ r["phi_true"])
    return {"part": rows[0]["part"], "t0": rows[0]["t"], "t_switch": rows[-1]["t"],
            "samples": len(rows),
            "creep_rotation_deg": rotation_angle_deg(dR),
            "creep_rotvec_S_deg": _rotvec_deg(dR).tolist(),
            "creep_translation_mm": float(1e3 * np.linalg.norm(X1[:3, 3] - X0[:3, 3])),
            "residual_rms": _rms(total), "residual_imu_at_k_rms": _rms(at_k),
            "phi_noise_free": {k: v.phi.tolist() for k, v in runs.items()},
            "phi_true_switch": rows[-1]["phi_true"].tolist()}


class NoiseFreeEstimate:
    """The cell estimator's recursion (``cell_estimator_config()``: prefilter, RIV with the
    regressor as its own instrument, prior) on noise-free samples ``(V, y)``."""

    def __init__(self):
        cfg = cell_estimator_config()
        self._filter = Prefilter.butterworth(cfg.prefilter_cutoff_hz, cfg.rate_hz,
                                             cfg.prefilter_order)
        self._zf = self._filter.initial_state(126)
        self._est = init_state(cfg.method, np.zeros(10), np.asarray(cfg.P0_diag))
        self._sigma = np.asarray(cfg.ft_sigma) * prefilter_noise_gain(cfg)

    def step(self, V: np.ndarray, y: np.ndarray) -> None:
        self._zf, out = self._filter.step(self._zf, np.concatenate([y, V.ravel(), V.ravel()]))
        Vf = out[6:66].reshape(6, 10)
        self._est = update(self._est, Vf, out[66:].reshape(6, 10), out[:6], self._sigma)

    @property
    def phi(self) -> np.ndarray:
        return self._est.phi


class _Monitors:
    """Several Simulator monitors as one (``run_monitored_trial`` sets ``cell``)."""

    def __init__(self, *monitors):
        self.monitors = monitors
        self.cell = None

    def __call__(self, root):
        status = None
        for m in self.monitors:
            m.cell = self.cell
            status = m(root)
        return status


def analyse_trial(seed: int, settings: TrialSettings):
    """Windows of one trial (with the angle errors when the switch was recorded) and the
    empty-gripper residual RMS in its approaches (step-start frame, frame at k)."""
    from benchmarks.binpick_phi import Recorder

    mon = RigidityMonitor()
    switches = Recorder(period=1e9)  # the switch records (phi-hat, Sigma-phi, true X_GO)
    run_monitored_trial(seed, _Monitors(mon, switches), settings)
    moving = [r for r in mon.samples if not r["held"] and np.linalg.norm(r["w"]) > 0.1]
    empty = tuple(_rms([rigid_body_residual(r["wrench"], r["amg" + k], r["w" + k],
                                            r["al" + k], r["phi_g"]) for r in moving])
                  for k in ("", "_k"))
    windows = []
    groups: dict = {}
    for r in mon.samples:
        if r["held"]:
            groups.setdefault(r["transfer_t0"], []).append(r)
    for i, (t0, rows) in enumerate(sorted(groups.items())):
        w = window_summary(rows)
        w.update(seed=seed, window=i)
        sw = next((s for s in switches.rows if abs(s["t"] - t0 - s["t_transfer"]) < 1e-6), None)
        if sw is not None:
            Xt = np.array(sw["X_GO_true"]).reshape(4, 4)
            w["angle_error_deg"] = {
                name: signed_yaw_error_deg(placed_X_GO(sw, phi=phi), Xt)
                for name, phi in (("phi_hat", sw["phi_hat"]), *w["phi_noise_free"].items(),
                                  ("true_phi", sw["phi_true"]))}
        windows.append(w)
    return windows, empty


def _median(values):
    v = [x for x in values if x is not None and math.isfinite(x)]
    return statistics.median(v) if v else None


def _median_norms(rms_rows: list) -> dict | None:
    """Median over rows of the force and torque norms of 6-vectors of RMS (None if none)."""
    a = np.array(rms_rows, dtype=float).reshape(-1, 6)
    if not len(a):
        return None
    return {"force_N": float(np.median(np.linalg.norm(a[:, :3], axis=1))),
            "torque_Nm": float(np.median(np.linalg.norm(a[:, 3:], axis=1)))}


def summarise(windows: list[dict], empty: list) -> dict:
    """Medians over the windows (and the trials' empty-gripper residuals); None where a
    figure has no data (no window, no switch recorded)."""
    ang = [w["angle_error_deg"] for w in windows if "angle_error_deg" in w]
    out = {"windows": len(windows),
           "creep_rotation_deg_median": _median([w["creep_rotation_deg"] for w in windows]),
           "creep_rotation_deg_max": max((w["creep_rotation_deg"] for w in windows),
                                         default=None),
           "creep_translation_mm_median": _median([w["creep_translation_mm"]
                                                   for w in windows])}
    for key in ("residual_rms", "residual_imu_at_k_rms"):
        out[key + "_median"] = _median_norms([w[key] for w in windows])
    for i, key in enumerate(("empty_gripper_residual_rms_median",
                             "empty_gripper_residual_imu_at_k_rms_median")):
        out[key] = _median_norms([x[i] for x in empty])
    for name in ("phi_hat", "noise_free", "noise_free_imu_at_k", "rigid_rod", "true_phi"):
        v = np.array([a[name] for a in ang])
        out[f"angle_error_deg_{name}"] = {"signed_mean": float(v.mean()),
                                          "mean": float(np.abs(v).mean())} if len(v) else None
    return out


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, nargs=2, metavar=("FIRST", "END"), required=True,
                   help="bin-picking seeds FIRST..END-1")
    p.add_argument("--out", type=Path, required=True)
    p.add_argument("--gripper", type=Path,
                   help="YAML of your gripper's GripperSpec fields (models/specs.py)")
    a = p.parse_args(argv)
    if not a.seeds[1] > a.seeds[0]:
        p.error(f"--seeds: END must be > FIRST, got {a.seeds[0]} {a.seeds[1]}")
    from diagrams.user_gripper import rerun_with_gripper

    code = rerun_with_gripper(a.gripper, "benchmarks.grasp_rigidity", argv)
    if code is not None:
        return code
    a.out.mkdir(parents=True, exist_ok=True)
    settings = TrialSettings()
    windows, empty = [], []
    with open(a.out / "windows.jsonl", "w") as f:
        for seed in range(*a.seeds):
            ws, e = analyse_trial(seed, settings)
            windows += ws
            empty.append(e)
            for w in ws:
                f.write(json.dumps(w) + "\n")
                ang = w.get("angle_error_deg", {})
                print(f"seed {seed} window {w['window']}: creep {w['creep_rotation_deg']:.2f} "
                      f"deg {w['creep_translation_mm']:.2f} mm; angle error phi-hat "
                      f"{ang.get('phi_hat', math.nan):+.2f}, noise-free "
                      f"{ang.get('noise_free', math.nan):+.2f}, rigid rod "
                      f"{ang.get('rigid_rod', math.nan):+.2f}, true phi "
                      f"{ang.get('true_phi', math.nan):+.2f} deg", flush=True)
    empty = [e for e in empty if all(math.isfinite(x) for x in e[0] + e[1])]
    summary = summarise(windows, empty)
    (a.out / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    print(json.dumps(summary, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
