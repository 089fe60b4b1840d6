"""The cell's tilt priors (diagrams.inertial_chain.CELL_POSE_PARAMS) on held-out estimates.

``data/cell_switches_holdout.jsonl``: the 2026-12-23 record of the estimator's phi-hat,
Sigma-phi, jaw opening and insertion and the true grasp X_GO (ground truth) at every switch
of the campaign's bin-picking trials 50-99 (``benchmarks.binpick_phi``, session 9).  The
priors were chosen on seeds 0-49 (``results/session9/refit_tilt.py``); these seeds were not
used for that.  The same estimates go through the cell's pose chain (as the supervisor
places: ``estimate_grasp_pose``, ``with_estimated_pitch``, ``canonical_X_GO``) with the
cell's priors and with session 8's (0.35 / 0.2 rad), side by side.
"""

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest
from pydrake.math import RigidTransform

from diagrams.inertial_chain import CELL_POSE_PARAMS, rod_object_model
from models.parts import PART_LIBRARY
from models.specs import GRIPPER
from systems.inertial.pose import GraspGeometry, GraspType, estimate_grasp_pose
from systems.supervisor.cell_supervisor import with_estimated_pitch
from systems.supervisor.logic import canonical_X_GO, yaw_of

DATA = Path(__file__).parent / "data" / "cell_switches_holdout.jsonl"
P_OC = np.asarray(PART_LIBRARY["piston_rod"].p_OBcm, dtype=float)
SESSION8 = dataclasses.replace(CELL_POSE_PARAMS, tilt_sigma=0.35, tilt_y_sigma=0.2)


def _bore(X):
    z = X[:3, 2]
    return z if z[2] >= 0 else -z


def _errors(rows, params):
    """Per switch: (grasp-angle error, bore-axis error) [deg] of the placed pose."""
    model, X_SG = rod_object_model(), RigidTransform(GRIPPER.p_SG)
    out = []
    for r in rows:
        res = estimate_grasp_pose(np.array(r["phi_hat"]), model,
                                  GraspGeometry(opening=r["opening"],
                                                grasp_type=GraspType.INNER),
                                  X_SG=X_SG, params=params,
                                  Sigma_phi=np.array(r["Sigma_phi"]).reshape(10, 10),
                                  jaw_insertion=r["jaw_insertion"])
        X = canonical_X_GO(with_estimated_pitch(res, P_OC), P_OC, keep_roll=True)
        Xt = np.array(r["X_GO_true"]).reshape(4, 4)
        e = yaw_of(canonical_X_GO(X)) - yaw_of(canonical_X_GO(Xt))
        yaw = abs(math.degrees((e + math.pi) % (2 * math.pi) - math.pi))
        axis = math.degrees(math.acos(float(np.clip(_bore(X) @ _bore(Xt), -1.0, 1.0))))
        out.append((yaw, axis))
    return np.array(out)


@pytest.fixture(scope="module")
def side_by_side():
    rows = [json.loads(line) for line in DATA.read_text().splitlines() if line]
    return rows, _errors(rows, CELL_POSE_PARAMS), _errors(rows, SESSION8)


def test_the_holdout_record_is_the_cells_own(side_by_side):
    rows, _, old = side_by_side
    assert len(rows) >= 20
    # session 8's priors are the code the record was made with: its pose chain gives the
    # angle error the trial logged (the monitor reads phi-hat within a sample of the
    # pose system's read, so to about 0.1 deg)
    d = [abs(a - r["logged_angle_err"]) for a, r in zip(old[:, 0], rows)
         if r["logged_angle_err"] is not None]
    assert len(d) >= 0.8 * len(rows) and float(np.median(d)) < 0.05 and max(d) < 0.3


def test_the_cells_tilt_priors_put_the_bore_axis_closer_on_held_out_grasps(side_by_side):
    _, new, old = side_by_side
    # the rod's bore axis as the place pose assumes it, against the truth
    assert new[:, 1].mean() <= 0.75 * old[:, 1].mean(), (new[:, 1].mean(), old[:, 1].mean())
    assert np.percentile(new[:, 1], 90) < np.percentile(old[:, 1], 90)


def test_the_cells_tilt_priors_leave_the_grasp_angle_as_it_was(side_by_side):
    _, new, old = side_by_side
    assert new[:, 0].mean() <= old[:, 0].mean() + 0.05, (new[:, 0].mean(), old[:, 0].mean())
