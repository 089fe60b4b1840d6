"""Campaigns and CellOptions.ring_meshes (on with compliant bins since session 26): the
setting is resolved and recorded in campaign.json, it follows the bins the trials really
get, and a campaign started before it existed (which ran without ring meshes) resumes only
with ``--no-ring-meshes``."""

import json

import pytest

from diagrams.campaign import main
from diagrams.campaign_trial import CampaignError, TrialSettings, cell_options_for


def test_ring_meshes_follow_the_bins_the_trials_get():
    assert TrialSettings().ring_meshes is True
    assert TrialSettings(compliant_bins=False).ring_meshes is False
    assert TrialSettings(cell_set=("compliant_bins=false",)).ring_meshes is False
    assert TrialSettings(ring_meshes=False).ring_meshes is False
    got = cell_options_for("bin-picking", 0, TrialSettings())
    assert got.ring_meshes is True and got.uses_ring_meshes
    got = cell_options_for("bin-picking", 0, TrialSettings(cell_set=("compliant_bins=false",)))
    assert got.compliant_bins is False and not got.uses_ring_meshes
    got = cell_options_for("bin-picking", 0, TrialSettings(cell_set=("ring_meshes=false",)))
    assert not got.uses_ring_meshes  # --set goes last


@pytest.mark.parametrize("settings, message", [
    (TrialSettings(compliant_bins=False, ring_meshes=True), "ring_meshes needs compliant bins"),
    (TrialSettings(cell_set=("compliant_bins=false",), ring_meshes=True),
     "ring_meshes needs compliant bins"),
    (TrialSettings(ring_meshes=1), "ring_meshes must be None, True or False"),
    (TrialSettings(compliant_bins=False, cell_set=("ring_meshes=true",)),
     "ring_meshes=true needs compliant bins"),
])
def test_ring_meshes_with_rigid_bins_are_refused(settings, message):
    with pytest.raises(CampaignError, match=message):
        settings.validate()


TINY = ["--experiment", "unknown-objects", "--workers", "1", "--parts", "1", "--picks", "1",
        "--max-time", "6", "--no-progress"]


def test_a_campaign_from_before_ring_meshes_resumes_only_without_them(tmp_path, capsys):
    out = tmp_path / "old"
    assert main([*TINY, "--trials", "1", "--no-ring-meshes", "--out", str(out)]) == 0
    cfg = json.loads((out / "campaign.json").read_text())
    assert cfg["settings"]["ring_meshes"] is False
    del cfg["settings"]["ring_meshes"]  # as written before session 26
    (out / "campaign.json").write_text(json.dumps(cfg))
    capsys.readouterr()
    assert main([*TINY, "--trials", "2", "--out", str(out), "--resume"]) == 2
    err = capsys.readouterr().err
    assert "differs in ['ring_meshes']" in err and "--no-ring-meshes" in err
    assert main([*TINY, "--trials", "2", "--no-ring-meshes", "--max-time", "7",
                 "--out", str(out), "--resume"]) == 2  # another difference: no ring hint
    err = capsys.readouterr().err
    assert "differs in ['max_time']" in err and "--no-ring-meshes" not in err
    assert len((out / "trials.jsonl").read_text().splitlines()) == 1  # nothing ran
    assert main([*TINY, "--trials", "2", "--no-ring-meshes", "--out", str(out),
                 "--resume"]) == 0
    assert len((out / "trials.jsonl").read_text().splitlines()) == 2


def test_the_default_campaign_records_ring_meshes_on(tmp_path):
    out = tmp_path / "new"
    assert main([*TINY, "--trials", "1", "--out", str(out)]) == 0
    assert json.loads((out / "campaign.json").read_text())["settings"]["ring_meshes"] is True
    rigid = tmp_path / "rigid"
    assert main([*TINY, "--trials", "1", "--rigid-bins", "--out", str(rigid)]) == 0
    assert json.loads((rigid / "campaign.json").read_text())["settings"]["ring_meshes"] is False
