"""diagrams.campaign --set FIELD=VALUE: CellOptions overrides for every trial, checked up
front, recorded in campaign.json and compared on --resume; the same setting by --set or by
its own flag gives the same trials."""

import json
from pathlib import Path

import pytest

from diagrams.campaign import main
from diagrams.campaign_compare import compare, load
from diagrams.campaign_trial import CampaignError, TrialSettings, cell_options_for
from diagrams.sleep import SleepConfig


def test_the_overrides_reach_every_trials_cell():
    got = cell_options_for("bin-picking", 3, TrialSettings(
        cell_set=("jaw_pad_modulus=1e7", "compliant_bins=false", "sleep.rest_time=0.1")))
    assert got.jaw_pad_modulus == 1e7 and got.compliant_bins is False
    assert got.sleep == SleepConfig(rest_time=0.1)
    assert got.random_seed == 3 and got.pile.random_seed == 3  # the trial's own seed
    assert cell_options_for("bin-picking", 3, TrialSettings()).jaw_pad_modulus is None


def test_sleep_overrides_keep_the_campaigns_wake_rule():
    got = cell_options_for("unknown-objects", 0, TrialSettings(
        sleep_wake="proximity", cell_set=("sleep.rest_time=0.2",)))
    assert got.sleep == SleepConfig(wake="proximity", rest_time=0.2)


@pytest.mark.parametrize("cell_set, message", [
    (("bogus=1",), "'bogus=1'"),
    (("jaw_pad_modulus=-1",), "jaw_pad_modulus"),
    (("sleep.rest_time=soon",), "sleep.rest_time=soon"),
    ("compliant_bins=false", "cell_set must be a tuple of FIELD=VALUE strings"),
])
def test_bad_overrides_are_refused_before_any_trial(cell_set, message):
    with pytest.raises(CampaignError, match=message):
        TrialSettings(cell_set=cell_set).validate()


def test_the_cli_refuses_a_bad_set_and_runs_nothing(tmp_path, capsys):
    out = tmp_path / "c"
    assert main(["--experiment", "bin-picking", "--trials", "1", "--set", "bogus=1",
                 "--out", str(out), "--no-progress"]) == 2
    assert "'bogus=1'" in capsys.readouterr().err
    assert not (out / "trials.jsonl").exists()


TINY = ["--experiment", "unknown-objects", "--workers", "1", "--parts", "1", "--picks", "1",
        "--max-time", "6", "--no-progress"]


def _records(out: Path) -> list[dict]:
    drop = ("wall_s", "cpu_s", "pid", "maxrss_mb", "planner_ms")  # timings and the process
    return [{k: v for k, v in json.loads(line).items() if k not in drop}
            for line in (out / "trials.jsonl").read_text().splitlines()]


def test_set_is_recorded_resumed_and_runs_as_the_flag_does(tmp_path, capsys):
    """``--set compliant_bins=false`` and ``--rigid-bins`` run the same trials; the setting
    is in campaign.json, --resume with it goes on and without it is refused."""
    a, b = tmp_path / "set", tmp_path / "flag"
    assert main([*TINY, "--trials", "1", "--set", "compliant_bins=false", "--out", str(a)]) == 0
    assert main([*TINY, "--trials", "1", "--rigid-bins", "--out", str(b)]) == 0
    assert _records(a) == _records(b)
    # (and the setting matters: with the default compliant bins the grasp goes otherwise)
    c = tmp_path / "default"
    assert main([*TINY, "--trials", "1", "--out", str(c)]) == 0
    assert _records(c)[0]["grasp_log"] != _records(a)[0]["grasp_log"]
    cmp = compare(load(a), load(b))
    assert cmp["alike_seeds"] == 1 and cmp["differ_seeds"] == []
    settings = json.loads((a / "campaign.json").read_text())["settings"]
    assert settings["cell_set"] == ["compliant_bins=false"]
    assert main([*TINY, "--trials", "2", "--set", "compliant_bins=false", "--out", str(a),
                 "--resume"]) == 0
    assert [r["seed"] for r in _records(a)] == [0, 1]
    capsys.readouterr()
    assert main([*TINY, "--trials", "3", "--out", str(a), "--resume"]) == 2
    assert "different campaign" in capsys.readouterr().err


def test_campaigns_recorded_before_set_existed_resume(tmp_path):
    out = tmp_path / "old"
    assert main([*TINY, "--trials", "1", "--out", str(out)]) == 0
    cfg = json.loads((out / "campaign.json").read_text())
    del cfg["settings"]["cell_set"]  # as written before this setting existed
    (out / "campaign.json").write_text(json.dumps(cfg))
    assert main([*TINY, "--trials", "2", "--out", str(out), "--resume"]) == 0
    assert len(_records(out)) == 2
