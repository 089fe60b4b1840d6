"""Diagnosis of the cell's grasp-angle error (issue 7 section 2): phi-hat against the truth.

``python -m benchmarks.binpick_phi --seeds 11 30 --out DIR`` runs the campaign's own
bin-picking trials (``diagrams.campaign_trial.cell_options_for``, ``run_cell`` as the
campaign calls it: the simulation is only read) and at every switch records, from the
plant, the held rod's true phi in S and its true pose in G next to the estimator's phi-hat
and Sigma-phi.  Per estimate it reports the angle error of the pose chain on phi-hat, on
the true phi (the pose fit's own error) and the Mahalanobis size of phi-hat - phi per
block (mass, first moments, inertia about S), and how far the true pose is from the fit's
model (hole centre off the jaw axis, tilt about x_G and y_G).  One JSON line per estimate.
"""

from __future__ import annotations

import argparse
import functools
import json
import math
from pathlib import Path

import numpy as np
from pydrake.math import RigidTransform
from pydrake.systems.analysis import Simulator

import diagrams.cell_run as cell_run
from diagrams.campaign_trial import TrialSettings, cell_options_for
from diagrams.inertial_chain import CELL_POSE_PARAMS, rod_object_model
from diagrams.pile import part_body
from models.parts import PART_LIBRARY
from models.specs import GRIPPER
from systems.inertial.data_matrix import phi_from_parts
from systems.inertial.pose import GraspGeometry, GraspType, estimate_grasp_pose
from systems.supervisor.state import Phase


def signed_yaw_error_deg(X_est: np.ndarray, X_true: np.ndarray) -> float:
    """The grasp angle's error about z_G, estimate minus truth, in (-180, 180] [deg]."""
    from systems.supervisor.logic import canonical_X_GO, yaw_of

    e = yaw_of(canonical_X_GO(X_est)) - yaw_of(canonical_X_GO(X_true))
    return math.degrees((e + math.pi) % (2 * math.pi) - math.pi)


def yaw_error_deg(X_est: np.ndarray, X_true: np.ndarray) -> float:
    return abs(signed_yaw_error_deg(X_est, X_true))


def bore_axis_error_deg(X_est: np.ndarray, X_true: np.ndarray) -> float:
    """The angle between two grasps' bore axes z_O (either sign: the rod is symmetric) [deg]."""
    ze, zt = np.asarray(X_est)[:3, 2], np.asarray(X_true)[:3, 2]
    c = abs(float(ze @ zt)) / float(np.linalg.norm(ze) * np.linalg.norm(zt))
    return math.degrees(math.acos(min(1.0, c)))


@functools.cache
def _rod_model():
    return rod_object_model()


def placed_X_GO(row: dict, params=CELL_POSE_PARAMS, phi=None) -> np.ndarray:
    """The grasp (4x4) the supervisor places with, from one ``phi_at_switch`` record: the
    pose chain (``estimate_grasp_pose``, ``with_estimated_pitch``, ``canonical_X_GO`` with
    the roll kept) on the record's phi-hat (or ``phi``) and Sigma-phi with ``params``."""
    from systems.supervisor.cell_supervisor import with_estimated_pitch
    from systems.supervisor.logic import canonical_X_GO

    p_OC = np.asarray(PART_LIBRARY["piston_rod"].p_OBcm, dtype=float)
    res = estimate_grasp_pose(np.asarray(row["phi_hat"] if phi is None else phi, dtype=float),
                              _rod_model(),
                              GraspGeometry(opening=row["opening"], grasp_type=GraspType.INNER),
                              X_SG=RigidTransform(GRIPPER.p_SG), params=params,
                              Sigma_phi=np.array(row["Sigma_phi"]).reshape(10, 10),
                              jaw_insertion=row["jaw_insertion"])
    return canonical_X_GO(with_estimated_pitch(res, p_OC), p_OC, keep_roll=True)


class Recorder:
    """A Simulator monitor: reads the supervisor, the estimator and the plant."""

    def __init__(self, period: float = 0.1):
        self.cell = None
        self.rows: list[dict] = []
        self.trace: list[dict] = []
        self.period = period
        self._switched_seen = set()
        self._last_t = -1.0

    def __call__(self, root_context):
        from pydrake.systems.framework import EventStatus

        cell = self.cell
        sup = cell.supervisor.get_state(cell.supervisor.GetMyContextFromRoot(root_context))
        t = root_context.get_time()
        if sup.phase is Phase.TRANSFER and sup.grasped_part and (
                t - self._last_t >= self.period - 1e-9 or
                (sup.switched and sup.transfer_t0 not in self._switched_seen)):
            self._last_t = t
            row = self.sample(root_context, sup, t)
            if row is not None:
                if sup.switched and sup.transfer_t0 not in self._switched_seen:
                    self._switched_seen.add(sup.transfer_t0)
                    row["at_switch"] = True
                    self.rows.append(row)
                else:
                    self.trace.append(row)
        return EventStatus.Succeeded()

    def sample(self, ctx, sup, t):
        cell = self.cell
        est = cell.estimation.estimator
        ec = est.GetMyContextFromRoot(ctx)
        phi_hat = np.array(est.phi_output.Eval(ec))
        Sigma = np.array(est.Sigma_output.Eval(ec)).reshape(10, 10)
        if not phi_hat[0] > 0:
            return None
        plant = cell.plant
        pc = plant.GetMyContextFromRoot(ctx)
        body = part_body(plant, plant.GetModelInstanceByName(sup.grasped_part))
        X_WS = cell.robot.sensor_frame.CalcPoseInWorld(pc)
        X_WO = plant.EvalBodyPoseInWorld(pc, body)
        X_SO = X_WS.inverse() @ X_WO
        rod = PART_LIBRARY["piston_rod"]
        R = X_SO.rotation().matrix()
        phi_true = phi_from_parts(rod.mass, X_SO @ np.asarray(rod.p_OBcm),
                                  R @ np.asarray(rod.I_BBcm_O) @ R.T)
        X_SG = RigidTransform(GRIPPER.p_SG)
        X_GO_true = (X_SG.inverse() @ X_SO).GetAsMatrix4()
        opening = float(cell.estimation.pose.jaw_opening_input.Eval(
            cell.estimation.pose.GetMyContextFromRoot(ctx))[0])
        ins = float(cell.estimation.pose.jaw_insertion_input.Eval(
            cell.estimation.pose.GetMyContextFromRoot(ctx))[0])
        model = rod_object_model()
        geo = GraspGeometry(opening=opening, grasp_type=GraspType.INNER)
        out = {"t": t, "t_transfer": t - sup.transfer_t0, "part": sup.grasped_part,
               "opening": opening, "jaw_insertion": ins}
        if hasattr(est, "grasp_change_output"):
            stat, changes = est.grasp_change_output.Eval(ec)
            out.update(change_stat=float(stat), changes=int(changes))
        for name, phi in (("hat", phi_hat), ("true", phi_true)):
            res = estimate_grasp_pose(phi, model, geo, X_SG=X_SG, params=CELL_POSE_PARAMS,
                                      Sigma_phi=Sigma, jaw_insertion=ins)
            out[f"angle_err_{name}"] = yaw_error_deg(res.X_GO.GetAsMatrix4(), X_GO_true)
            out[f"sigma_deg_{name}"] = math.degrees(res.angle_sigma)
            out[f"chi2_{name}"] = res.fit_chi2
            out[f"p_GO_{name}_mm"] = (1e3 * res.X_GO.translation()).tolist()
        e = phi_hat - phi_true
        Si = np.linalg.pinv(Sigma)
        out["maha_all"] = float(e @ Si @ e)
        for nm, sl in (("m", slice(0, 1)), ("mc", slice(1, 4)), ("I", slice(4, 10))):
            Ss = Sigma[sl, sl]
            out[f"maha_{nm}"] = float(e[sl] @ np.linalg.pinv(Ss) @ e[sl])
        out["err_phi"] = e.tolist()
        out["phi_hat"] = phi_hat.tolist()
        out["phi_true"] = phi_true.tolist()
        out["Sigma_phi"] = Sigma.ravel().tolist()
        out["X_GO_true"] = X_GO_true.ravel().tolist()
        out["std_phi"] = np.sqrt(np.diag(Sigma)).tolist()
        Rg = X_GO_true[:3, :3]
        out["p_GO_true_mm"] = (1e3 * X_GO_true[:3, 3]).tolist()
        # the bore axis (z_O) in G: tilt about x_G (-atan2(y, z)) and about y_G (atan2(x, z))
        z = Rg[:, 2] if Rg[2, 2] >= 0 else -Rg[:, 2]
        out["tilt_x_deg"] = math.degrees(math.atan2(-z[1], z[2]))
        out["tilt_y_deg"] = math.degrees(math.atan2(z[0], z[2]))
        return out


def run_monitored_trial(seed: int, monitor, settings: TrialSettings):
    """The campaign's bin-picking trial of ``seed`` (``run_cell`` as ``run_trial`` calls it,
    bit-identical) with ``monitor`` as the Simulator's monitor; ``monitor.cell`` is set to the
    built Cell before the run.  Returns the run."""
    orig_build = cell_run.build_cell

    def build(options, meshcat):
        cell = orig_build(options, meshcat)
        monitor.cell = cell
        return cell

    class MonSim(Simulator):
        def __init__(self, diagram):
            super().__init__(diagram)
            self.set_monitor(monitor)

    cell_run.build_cell, cell_run.Simulator = build, MonSim
    try:
        return cell_run.run_cell(cell_options_for("bin-picking", seed, settings), None,
                                 max_time=settings.max_time, record=False)
    finally:
        cell_run.build_cell, cell_run.Simulator = orig_build, Simulator


def run(seeds, out: Path, period: float, estimator_overrides: dict | None = None):
    out.mkdir(parents=True, exist_ok=True)
    if estimator_overrides:  # the cell's estimator with these EstimatorConfig fields changed
        import dataclasses

        import diagrams.inertial_chain as chain

        base = chain.cell_estimator_config
        chain.cell_estimator_config = lambda: dataclasses.replace(base(),
                                                                  **estimator_overrides)
    settings = TrialSettings()
    f = open(out / "phi_at_switch.jsonl", "a")
    for seed in seeds:
        rec = Recorder(period)
        run_ = run_monitored_trial(seed, rec, settings)
        recs = [r for r in run_.state.records if r.switch_time_s is not None
                and math.isfinite(r.switch_time_s)]
        for i, row in enumerate(rec.rows):
            r = recs[i] if i < len(recs) else None
            row.update(seed=seed, index=i,
                       logged_angle_err=None if r is None else r.angle_error_deg,
                       success=None if r is None else bool(r.success),
                       failure=None if r is None else r.failure,
                       placement_mm=None if r is None else r.placement_error_mm)
            f.write(json.dumps(row) + "\n")
            f.flush()
            print(seed, i, {k: (round(v, 3) if isinstance(v, float) else v) for k, v in row.items()
                            if k not in ("err_phi", "std_phi", "phi_hat", "phi_true", "Sigma_phi",
                                         "X_GO_true")}, flush=True)
        with open(out / "trace.jsonl", "a") as g:
            for row in rec.trace:
                row.update(seed=seed)
                g.write(json.dumps(row) + "\n")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, nargs="+", required=True)
    p.add_argument("--out", type=Path, required=True)
    p.add_argument("--period", type=float, default=0.1, help="trace period in the transfer [s]")
    p.add_argument("--change-threshold", type=float, default=None,
                   help="EstimatorConfig.change_threshold of the cell's estimator")
    p.add_argument("--change-action", default="restart", choices=("restart", "hold"))
    p.add_argument("--estimator", default="", metavar="FIELD=VALUE[,...]",
                   help="other EstimatorConfig fields of the cell's estimator "
                        "(e.g. alpha_difference=first)")
    a = p.parse_args(argv)
    over = {} if a.change_threshold is None else {"change_threshold": a.change_threshold,
                                                  "change_action": a.change_action}
    for item in filter(None, a.estimator.split(",")):
        field, sep, value = item.partition("=")
        if not sep:
            p.error(f"--estimator: expected FIELD=VALUE, got {item!r}")
        over[field] = _number_or_text(value)
    run(a.seeds, a.out, a.period, over)


def _number_or_text(value: str):
    for cast in (int, float):
        try:
            return cast(value)
        except ValueError:
            pass
    return value


if __name__ == "__main__":
    main()
