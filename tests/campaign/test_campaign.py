"""A tiny campaign (2 workers): aggregation, the CSV, resume, recorded errors and timeouts,
the Ray path on a local Ray, and the command line's errors."""

import csv
import json
from pathlib import Path

import pytest
from scipy.stats import binomtest

from diagrams.campaign import main, run_campaign
from diagrams.campaign_stats import aggregate, describe, mean_interval, wilson_interval
from diagrams.campaign_trial import CampaignError, TrialSettings, run_trial
from diagrams.provenance import environment

TINY = TrialSettings(n_parts=1, picks=1, max_time=6.0, timeout_s=300.0)


def lines(path):
    return path.read_text().splitlines()


def test_wilson_interval_matches_scipy():
    for k, n in ((0, 5), (3, 7), (249, 261), (50, 50)):
        ci = binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
        assert wilson_interval(k, n) == pytest.approx((ci.low, ci.high), abs=1e-9)
    assert wilson_interval(0, 0) == (0.0, 1.0)
    with pytest.raises(ValueError, match="successes <= n"):
        wilson_interval(3, 2)
    d = describe([1.0, None, float("nan"), 3.0])
    assert d["n"] == 2 and d["mean"] == 2.0 and d["median"] == 2.0


def test_the_mean_comes_with_a_deterministic_bootstrap_interval():
    """A sample of 200 from a normal distribution: the percentile bootstrap of the mean is
    the normal interval mean +- 1.96 s / sqrt(n) to within sampling noise; the same
    values give the same interval; one value gives itself."""
    import numpy as np

    v = np.random.default_rng(3).normal(1.0, 0.9, 200)
    lo, hi = mean_interval(v)
    half = 1.959964 * v.std(ddof=1) / np.sqrt(v.size)
    assert lo < v.mean() < hi
    assert (hi - lo) / 2 == pytest.approx(half, rel=0.1)
    assert mean_interval(v) == (lo, hi)
    assert describe(v)["mean_ci95"] == [lo, hi]
    assert mean_interval([2.5]) == (2.5, 2.5)
    assert describe([])["mean_ci95"] is None
    with pytest.raises(ValueError, match="at least one"):
        mean_interval([])


def test_tiny_campaign_aggregates_and_resumes(tmp_path, capsys):
    out = tmp_path / "c"
    report = run_campaign("unknown-objects", [0, 1], TINY, out, workers=2, progress=False)
    trials = [json.loads(line) for line in lines(out / "trials.jsonl")]
    assert sorted(t["seed"] for t in trials) == [0, 1]
    assert {t["pile_type"] for t in trials} == {"piston_rods", "mixed_metal"}  # Fig. 8 order
    ok = [t for t in trials if t["status"] == "ok"]
    assert ok, [t["error"] for t in trials]
    n = sum(t["attempts"] for t in ok) + len(trials) - len(ok)
    k = sum(t["successes"] for t in ok)
    assert (report["attempts"], report["successes"]) == (n, k)
    assert report["success_ci95"] == pytest.approx(list(wilson_interval(k, n)))
    fails = sum(1 for t in ok for f, s in zip(t["failure"], t["success"]) if not s)
    assert sum(report["failures"].values()) == fails + len(trials) - len(ok)
    for t in ok:  # every part accounted for
        a = t["accounting"]
        assert sum(len(a.get(key, [])) for key in ("bin", "feeder", "rejected", "drop_bin",
                                                   "gripper", "lost")) == a["total"] == 1
    # each attempt logs its planned lever, within the cell's max_lever (outer grasps)
    levers = [g["lever_mm"] for t in ok for g in t["grasp_log"]]
    assert levers and all(abs(x) <= 40.0 for x in levers)
    rows = list(csv.DictReader(open(out / "trials.csv")))
    assert [int(r["seed"]) for r in rows] == [0, 1]
    # each trial's CPU time is its own process's (a spawned worker), not the pool's: positive
    # and, with one thread per worker, not above its wall time
    for t in trials:
        assert 0.0 < t["cpu_s"] <= t["wall_s"] * 1.05 + 0.05
    assert report["cpu_s_per_trial"]["n"] == 2 and all(float(r["cpu_s"]) > 0 for r in rows)
    assert [int(r["attempts"]) for r in rows] == [t["attempts"] for t in
                                                 sorted(trials, key=lambda t: t["seed"])]
    assert json.loads((out / "report.json").read_text())["attempts"] == n
    for name in ("success_by_pile.png", "cycle_time.png", "angle_error.png"):
        assert (out / name).stat().st_size > 1000
    # resume: only the new seed runs; the old records stay as they were
    before = lines(out / "trials.jsonl")
    with pytest.raises(CampaignError, match="--resume"):
        run_campaign("unknown-objects", [0, 1, 2], TINY, out, workers=2, progress=False)
    with pytest.raises(CampaignError, match="different campaign"):
        run_campaign("bin-picking", [0, 1, 2], TINY, out, workers=2, resume=True,
                     progress=False)
    # the machine is recorded; resuming on another CPU says so (the seeds stay valid)
    cfg = json.loads((out / "campaign.json").read_text())
    assert cfg["environment"] == environment() and cfg["environment"]["packages"]["drake"]
    cfg["environment"] = {**cfg["environment"], "cpu": "another CPU"}
    (out / "campaign.json").write_text(json.dumps(cfg))
    capsys.readouterr()
    report = run_campaign("unknown-objects", [0, 1, 2], TINY, out, workers=2, resume=True,
                          progress=False)
    assert "another CPU -> " in capsys.readouterr().err
    cfg = json.loads((out / "campaign.json").read_text())
    assert cfg["environment_started"]["cpu"] == "another CPU"
    assert cfg["environment"] == environment()
    after = lines(out / "trials.jsonl")
    assert after[:2] == before and len(after) == 3 and json.loads(after[2])["seed"] == 2
    assert report["trials"] == 3 and len(list(csv.DictReader(open(out / "trials.csv")))) == 3


def test_a_trial_that_raises_is_recorded(tmp_path):
    bad = TrialSettings(n_parts=0)  # the pile refuses it inside the trial
    report = run_campaign("bin-picking", [4, 5], bad, tmp_path, workers=2, progress=False)
    trials = [json.loads(line) for line in lines(tmp_path / "trials.jsonl")]
    assert sorted(t["seed"] for t in trials) == [4, 5]
    assert all(t["status"] == "error" and "PileError" in t["error"] for t in trials)
    assert report["failures"] == {"trial_error": 2} and report["trials_by_status"] == \
        {"error": 2}
    assert report["success_rate"] == 0.0 and report["all_seated"] is False
    assert [e["seed"] for e in report["errors"]] == [4, 5]
    # no pile, no parts: said so, not silently counted as none
    assert report["parts"]["trials_unaccounted"] == [4, 5]
    row = next(csv.DictReader(open(tmp_path / "trials.csv")))
    assert row["status"] == "error" and "PileError" in row["error"]


def test_workers_are_replaced_after_their_share_of_trials():
    """A finished trial's systems stay in its worker's memory (pydrake), so each worker is
    replaced after ``trials_per_worker`` trials; every trial is still recorded once."""
    from diagrams.campaign_exec import run_local

    bad = TrialSettings(n_parts=0)  # a trial that ends at once (recorded as an error)
    records = []
    run_local([("bin-picking", s, bad) for s in range(3)], 1, records.append,
              trials_per_worker=2)
    assert sorted(r["seed"] for r in records) == [0, 1, 2]
    pids = [r["pid"] for r in sorted(records, key=lambda r: r["seed"])]
    assert pids[0] == pids[1] != pids[2]  # one worker for 2 trials, then a fresh one
    assert all(r["maxrss_mb"] > 10 for r in records)  # a worker with Drake imported


def test_trial_timeout_and_bad_experiment_are_records():
    rec = run_trial("unknown-objects", 0, TrialSettings(n_parts=1, timeout_s=1e-3))
    assert rec["status"] == "timeout" and "wall-time budget" in rec["error"]
    # stopped at its first report: its part is where the last completed step left it
    assert rec["accounting"]["total"] == 1 and len(rec["accounting"]["bin"]) == 1
    assert rec["partial"]["attempts"] == 0 and 0.0 < rec["sim_time"] <= 0.5
    rec = run_trial("sorting", 3, TINY)
    assert rec["status"] == "error" and "experiment" in rec["error"] and rec["seed"] == 3
    # the antipodal planner plans outer grasps only (or its extra is missing): a record
    rec = run_trial("bin-picking", 3, TrialSettings(planner="antipodal"))
    assert rec["status"] in ("not_available", "error") and "antipodal" in rec["error"]


def test_ray_local(tmp_path):
    ray = pytest.importorskip("ray")
    try:
        report = run_campaign("unknown-objects", [0], TINY, tmp_path, workers=1,
                              ray_address="local", progress=False)
    finally:
        ray.shutdown()
    trials = [json.loads(line) for line in lines(tmp_path / "trials.jsonl")]
    assert [t["seed"] for t in trials] == [0]
    assert trials[0]["status"] == "ok" and trials[0]["accounting"]["total"] == 1
    assert report["trials"] == 1


def test_ray_workers_import_the_cell_and_see_the_user_gripper_before_a_trial(monkeypatch):
    """Like the local pool's workers, a Ray worker imports Drake and the cell when it starts
    (the first trial's cpu_s carried ~1 s of import before); a user's gripper reaches it."""
    ray = pytest.importorskip("ray")
    from diagrams.campaign_exec import init_ray
    from models.gripper.user import GRIPPER_ENV

    gripper = str(Path(__file__).resolve().parents[2] / "models/gripper/examples/long_jaws.yaml")
    monkeypatch.setenv(GRIPPER_ENV, gripper)

    def worker_state():
        import os
        import sys

        loaded = "diagrams.cell_run" in sys.modules  # before this task imports anything
        from models import specs

        return loaded, os.environ.get(GRIPPER_ENV), specs.GRIPPER.jaw_size

    try:
        init_ray(None, 1)
        loaded, env, jaw_size = ray.get(ray.remote(worker_state).remote())
    finally:
        ray.shutdown()
    assert loaded and env == gripper
    assert tuple(jaw_size) == (0.012, 0.014, 0.080)  # the file's jaws, not the cell's


def test_command_line_campaign_resumes_with_the_same_gripper(tmp_path, capsys):
    """The CLI records the gripper (tuples, stored as JSON lists); --resume with the same
    one goes on (it was refused: a tuple is not equal to a list)."""
    args = ["--experiment", "unknown-objects", "--trials", "1", "--workers", "1", "--parts",
            "1", "--picks", "1", "--max-time", "6", "--out", str(tmp_path), "--no-progress"]
    assert main(args) == 0
    before = lines(tmp_path / "trials.jsonl")
    assert main([*args[:3], "2", *args[4:], "--resume"]) == 0
    after = lines(tmp_path / "trials.jsonl")
    assert after[:1] == before and len(after) == 2 and json.loads(after[1])["seed"] == 1
    printed = capsys.readouterr()
    assert "another gripper" not in printed.err
    # the summary line names what the success rate counts (grasp attempts here)
    r = json.loads((tmp_path / "report.json").read_text())
    assert (f"2 trials, {r['grasp_attempts']} grasp attempts; {r['successes']} of "
            f"{r['attempts']} (") in printed.out
    assert "of grasp attempts succeed" in printed.out


def test_command_line_errors(tmp_path, capsys):
    with pytest.raises(SystemExit):
        main(["--experiment", "sorting", "--trials", "2"])
    with pytest.raises(SystemExit):
        main(["--experiment", "bin-picking", "--trials", "0"])
    assert "whole number >= 1" in capsys.readouterr().err
    assert main(["--experiment", "bin-picking", "--trials", "1", "--faults", "gremlins",
                 "--out", str(tmp_path)]) == 2
    assert "fault name" in capsys.readouterr().err
    (tmp_path / "trials.jsonl").write_text("")
    assert main(["--experiment", "bin-picking", "--trials", "1", "--out", str(tmp_path)]) == 2
    assert "--resume" in capsys.readouterr().err


def test_failures_are_counted_by_cause_without_their_detail():
    from diagrams.campaign_stats import aggregate

    def trial(seed, failures):
        n = len(failures)
        return {"experiment": "unknown-objects", "seed": seed, "pile_type": "mix",
                "planner": "matched-filter", "faults": "", "status": "ok", "error": "",
                "wall_s": 1.0, "sim_time": 3.0, "end": "no_valid_pose", "attempts": n,
                "successes": sum(1 for f in failures if not f),
                "success": [not f for f in failures], "failure": failures,
                "cycle_s": [3.5] * n, "planner_ms": [3.0] * n, "angle_error_deg": [None] * n,
                "placement_error_mm": [None] * n, "placement_angle_error_deg": [None] * n,
                "destination": ["drop_bin" if not f else "" for f in failures],
                "accounting": {"bin": [], "feeder": [], "rejected": [], "gripper": [],
                               "drop_bin": [f"p{seed}_{i}" for i, f in enumerate(failures)
                                            if not f], "lost": [], "total": n},
                "fault_events": [], "faults_wired": None, "pile_redrops": 0}

    report = aggregate([trial(0, ["unreachable pose: pre-grasp pose at p_WG = [0.3, 0, 0.1]",
                                  ""]),
                        trial(1, ["unreachable pose: pre-grasp pose at p_WG = [0.4, 0, 0.1]",
                                  "empty_grasp"])], "unknown-objects")
    assert report["failures"] == {"unreachable pose": 2, "empty_grasp": 1}
    assert report["attempts"] == 4 and report["successes"] == 1


def test_parts_delivered_with_another_are_counted_apart_from_the_attempts():
    """Two rods lifted together into the drop bin: one attempt, one success, two parts in
    the drop bin; the second is counted as delivered along (records written before the
    field existed count none)."""
    from diagrams.campaign_stats import aggregate, csv_row

    base = {"experiment": "unknown-objects", "pile_type": "piston_rods",
            "planner": "matched-filter", "faults": "", "status": "ok", "error": "",
            "wall_s": 1.0, "sim_time": 3.0, "end": "no_valid_pose",
            "cycle_s": [3.5, 3.6], "planner_ms": [3.0, 3.0], "angle_error_deg": [None] * 2,
            "placement_error_mm": [None] * 2, "placement_angle_error_deg": [None] * 2,
            "fault_events": [], "faults_wired": None, "pile_redrops": 0}
    two = dict(base, seed=0, attempts=2, successes=1, success=[True, False],
               failure=["", "slip_on_transfer"], destination=["drop_bin", ""],
               also_delivered=[["rod_b"], ["rod_c"]],
               accounting={"bin": ["rod_c"], "feeder": [], "rejected": [], "gripper": [],
                           "drop_bin": ["rod_a", "rod_b"], "lost": [], "total": 3})
    old = dict(base, seed=1, attempts=2, successes=2, success=[True, True], failure=["", ""],
               destination=["drop_bin"] * 2,
               accounting={"bin": [], "feeder": [], "rejected": [], "gripper": [],
                           "drop_bin": ["rod_d", "rod_e"], "lost": [], "total": 2})
    report = aggregate([two, old], "unknown-objects")
    assert report["parts_delivered_along"] == 1
    assert report["parts"]["drop_bin"] == 4 and report["successes"] == 3
    assert csv_row(two)["delivered_along"] == 1 and csv_row(old)["delivered_along"] == 0


def test_refused_calibrations_are_summed_over_the_trials():
    """The report counts the F/T calibrations the estimator refused (a load read with the
    gripper meant to be empty) and the trials that had one; records written before the
    field existed count none."""
    from diagrams.campaign_stats import aggregate

    def trial(seed, refused=None):
        t = {"experiment": "bin-picking", "seed": seed, "pile_type": "piston_rods",
             "planner": "matched-filter", "faults": "", "status": "ok", "error": "",
             "wall_s": 1.0, "sim_time": 3.0, "end": "cycles_done", "attempts": 1,
             "successes": 1, "success": [True], "failure": [""], "cycle_s": [3.5],
             "planner_ms": [3.0], "angle_error_deg": [0.5], "placement_error_mm": [0.4],
             "placement_angle_error_deg": [0.3], "destination": ["feeder"],
             "accounting": {"bin": [], "feeder": [f"rod{seed}"], "rejected": [],
                            "gripper": [], "drop_bin": [], "lost": [], "total": 1},
             "fault_events": [], "faults_wired": None, "pile_redrops": 0}
        if refused is not None:
            t["calibrations_refused"] = refused
        return t

    report = aggregate([trial(0, 2), trial(1, 0), trial(2), trial(3, 1)], "bin-picking")
    assert report["calibrations_refused"] == 3
    assert report["trials_with_refused_calibration"] == 2


def test_max_lever_reaches_the_cells_planner():
    from diagrams.campaign_trial import cell_options_for
    from diagrams.outer_grasp import MAX_LEVER

    def lever(mm):
        return cell_options_for("unknown-objects", 0, TrialSettings(max_lever_mm=mm)).max_lever

    assert lever(None) == MAX_LEVER  # the cell's default
    assert lever(25.0) == pytest.approx(0.025)
    assert lever(0.0) is None  # 0: no check
    with pytest.raises(CampaignError, match="max_lever_mm"):
        TrialSettings(max_lever_mm=-1.0).validate()


def test_the_sleep_wake_rule_reaches_the_cell_and_is_checked():
    from diagrams.campaign_trial import cell_options_for
    from diagrams.sleep import SleepConfig

    default = cell_options_for("bin-picking", 0, TrialSettings())
    assert default.sleep == SleepConfig()  # the default trial is unchanged
    got = cell_options_for("bin-picking", 0, TrialSettings(sleep_wake="proximity"))
    assert got.sleep == SleepConfig(wake="proximity")
    with pytest.raises(CampaignError, match="sleep_wake must be one of"):
        TrialSettings(sleep_wake="nearby").validate()


def test_a_trial_that_raises_mid_run_keeps_its_parts_and_attempts(monkeypatch):
    """An error inside the simulation (here: raised by the run loop's floor check once a
    pick attempt has ended) is recorded with where every part was at the last completed
    step and the attempts so far; the campaign counts its parts, not its attempts."""
    import diagrams.cell_run as cell_run

    real = cell_run.retire_floor_parts

    def failing(cell, context, t, floor_parts):
        state = cell.supervisor.get_state(cell.supervisor.GetMyContextFromRoot(context))
        if state.records:
            raise RuntimeError("solver diverged (test)")
        return real(cell, context, t, floor_parts)

    monkeypatch.setattr(cell_run, "retire_floor_parts", failing)
    rec = run_trial("unknown-objects", 0, TrialSettings(n_parts=2, max_time=8.0))
    assert rec["status"] == "error" and "solver diverged (test)" in rec["error"]
    acc = rec["accounting"]
    assert acc["total"] == 2
    assert sum(len(acc[k]) for k in ("bin", "drop_bin", "gripper", "lost")) == 2
    assert rec["partial"]["attempts"] >= 1 and rec["attempts"] == 0
    report = aggregate([rec], "unknown-objects")
    assert report["parts"]["total"] == 2 and report["parts"]["accounted"]
    assert report["parts"]["trials_unaccounted"] == []
    assert report["attempts"] == 1 and report["failures"] == {"trial_error": 1}
