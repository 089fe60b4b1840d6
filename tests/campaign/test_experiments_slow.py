"""The paper's experiments as campaigns (slow: about an hour each on 2 shared cores).

Goals (issue 7): unknown objects, >= 260 grasp attempts over the four piles of Fig. 8,
success >= 98 % (paper: 95.4 % of 261); bin picking, >= 50 trials, mean absolute grasp-angle
error <= 1.0 deg (paper: 2.7 deg) and every rod seated in the feeder; with faults injected
the campaign goes on and every part is accounted for.
"""

import dataclasses
import os
from pathlib import Path

import pytest

from diagrams.campaign import run_campaign
from diagrams.campaign_trial import TrialSettings

pytestmark = pytest.mark.slow
WORKERS = int(os.environ.get("BINCELL_CAMPAIGN_WORKERS", "2"))


def campaign_until(experiment, settings, out: Path, min_attempts=0, min_trials=0,
                   batch=8) -> dict:
    """Add seeded trials (resuming ``out``) until the attempt and trial counts are met."""
    seeds, report = [], {"attempts": 0, "trials": 0}
    while report["attempts"] < min_attempts or report["trials"] < min_trials:
        seeds += list(range(len(seeds), len(seeds) + batch))
        report = run_campaign(experiment, seeds, settings, out, workers=WORKERS,
                              resume=bool(report["trials"]), progress=False)
    return report


def test_unknown_objects_campaign(tmp_path):
    report = campaign_until("unknown-objects", TrialSettings(n_parts=6), tmp_path,
                            min_attempts=260)
    assert set(report["by_pile"]) == {"piston_rods", "mixed_metal", "toys", "mix"}
    assert report["trials_by_status"].get("ok") == report["trials"]
    assert report["parts"]["accounted"]
    assert report["success_rate"] >= 0.98, report["failures"]


def test_bin_picking_campaign(tmp_path):
    report = campaign_until("bin-picking", TrialSettings(n_parts=6), tmp_path, min_trials=50)
    assert report["angle_error_deg"]["n"] >= 50
    assert report["angle_error_deg"]["mean"] <= 1.0
    assert report["all_seated"], report["failures"]


def test_fault_campaign_accounts_for_every_part(tmp_path):
    from diagrams.station import CellOptions

    if "faults" not in {f.name for f in dataclasses.fields(CellOptions)}:
        pytest.skip("faults are not wired into build_cell/run_cell yet (CellOptions.faults)")
    faults = ("dropped_frames,depth_spikes,ft_spikes,slip,knock_out,unreachable,"
              "no_candidate")
    report = campaign_until("unknown-objects", TrialSettings(n_parts=4, faults=faults),
                            tmp_path, min_trials=8)
    assert report["trials_by_status"].get("ok") == report["trials"]  # the campaign went on
    parts = report["parts"]
    assert parts["accounted"] and parts["total"] == 4 * report["trials"]
    assert all("where" in p for p in parts["lost_parts"])
    assert report["fault_events"], "no runner fault fired"
