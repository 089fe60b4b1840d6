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
from pathlib import Path

import numpy as np
import pytest

from benchmarks.binpick_phi import bore_axis_error_deg, placed_X_GO, yaw_error_deg
from diagrams.inertial_chain import CELL_POSE_PARAMS

DATA = Path(__file__).parent / "data" / "cell_switches_holdout.jsonl"
SESSION8 = dataclasses.replace(CELL_POSE_PARAMS, tilt_sigma=0.35, tilt_y_sigma=0.2)


def _errors(rows, params):
    """Per switch: (grasp-angle error, bore-axis error) [deg] of the placed pose."""
    out = []
    for r in rows:
        X, Xt = placed_X_GO(r, params), np.array(r["X_GO_true"]).reshape(4, 4)
        out.append((yaw_error_deg(X, Xt), bore_axis_error_deg(X, Xt)))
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
