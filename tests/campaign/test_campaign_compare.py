"""diagrams.campaign_compare: two campaigns paired by seed (which seeds ran alike, the
paired grasp-angle difference, the CPU speed-up), and clear errors on bad input."""

import json
import statistics

import pytest

from diagrams.campaign_compare import CompareError, compare, load, main, ran_alike


def trial(seed, angles, failures=None, cpu_s=10.0, sim=4.0, status="ok",
          experiment="bin-picking"):
    """A bin-picking trial record: one attempt per angle (None: no estimate); ``failures``
    the failure of each attempt ("" a success)."""
    failures = failures if failures is not None else [""] * len(angles)
    n = len(failures)
    ok = [not f for f in failures]
    return {"experiment": experiment, "seed": seed, "pile_type": "piston_rods",
            "planner": "matched-filter", "faults": "", "status": status, "error": "",
            "wall_s": cpu_s, "cpu_s": cpu_s, "sim_time": sim, "end": "cycles_done",
            "attempts": n, "successes": sum(ok), "success": ok, "failure": failures,
            "cycle_s": [3.9] * n, "planner_ms": [4.0] * n, "angle_error_deg": angles,
            "placement_error_mm": [0.5] * n, "placement_angle_error_deg": [0.2] * n,
            "destination": ["feeder" if s else "" for s in ok],
            "accounting": {"bin": [], "feeder": [f"rod{seed}"], "rejected": [],
                           "gripper": [], "drop_bin": [], "lost": [], "total": 1},
            "fault_events": [], "faults_wired": None, "pile_redrops": 0}


def write(path, trials):
    path.mkdir(parents=True, exist_ok=True)
    (path / "trials.jsonl").write_text("".join(json.dumps(t) + "\n" for t in trials))
    return path


def test_alike_seeds_are_paired_and_the_others_kept_apart():
    a = {0: trial(0, [0.5]), 1: trial(1, [1.0]),
         2: trial(2, [None, 2.0], ["entangled", ""]), 3: trial(3, [0.8])}
    b = {0: trial(0, [0.7]), 1: trial(1, [0.9]),
         2: trial(2, [1.5]),  # ran differently: no entanglement
         3: trial(3, [1.1]), 4: trial(4, [0.1])}
    out = compare(a, b)
    assert out["seeds"]["common"] == 4 and out["seeds"]["only_in_b"] == 1
    assert out["alike_seeds"] == 3 and out["differ_seeds"] == [2]
    paired = out["paired_angle_error_deg_b_minus_a"]
    assert paired["n"] == 3
    assert paired["mean"] == pytest.approx(statistics.fmean([0.2, -0.1, 0.3]), abs=1e-4)
    lo, hi = paired["mean_ci95"]
    assert -0.1 <= lo <= paired["mean"] <= hi <= 0.3
    assert out["differ_angle_error_deg"]["a"]["mean"] == pytest.approx(2.0)
    assert out["differ_angle_error_deg"]["b"]["mean"] == pytest.approx(1.5)
    # each side's report over the common seeds: 4 trials, all seated, 5 and 4 attempts
    assert out["a"]["trials"] == 4 and out["a"]["grasp_attempts"] == 5
    assert out["b"]["grasp_attempts"] == 4 and out["b"]["all_seated"]
    assert out["a"]["angle_error_deg"]["n"] == 4


def test_the_speedup_is_the_median_of_the_seeds_cpu_per_simulated_second():
    a = {s: trial(s, [0.5], cpu_s=c) for s, c in ((0, 12.0), (1, 20.0), (2, 9.0))}
    b = {s: trial(s, [0.5], cpu_s=8.0) for s in (0, 1, 2)}
    out = compare(a, b)
    assert out["speedup_b_over_a"]["per_seed"] == {0: 1.5, 1: 2.5, 2: 1.125}
    assert out["speedup_b_over_a"]["median"] == pytest.approx(1.5)
    assert out["a"]["cpu_rtf"] == pytest.approx(12.0 / 41.0, abs=1e-3)
    assert out["b"]["cpu_rtf"] == pytest.approx(0.5)


def test_a_failed_trial_is_left_out_and_listed():
    a = {0: trial(0, [0.5]), 1: trial(1, [0.5], status="error")}
    b = {0: trial(0, [0.6]), 1: trial(1, [0.6])}
    out = compare(a, b)
    assert out["seeds"]["ok_in_both"] == 1 and out["seeds"]["not_ok"] == [1]
    assert out["a"]["trials"] == 1 and out["paired_angle_error_deg_b_minus_a"]["n"] == 1


def test_ran_alike_compares_the_causes_not_their_details():
    a = trial(0, [None, 0.5], ["unreachable pose: at p = [0.3, 0, 0.1]", ""])
    b = trial(0, [None, 0.7], ["unreachable pose: at p = [0.31, 0, 0.1]", ""])
    c = trial(0, [None, 0.7], ["collision_on_approach", ""])
    assert ran_alike(a, b) and not ran_alike(a, c)
    assert not ran_alike(trial(0, [0.5]), trial(0, [None]))


def test_the_cli_reads_directories_or_files_and_writes_the_json(tmp_path, capsys):
    da = write(tmp_path / "a", [trial(0, [0.5]), trial(1, [1.0])])
    db = write(tmp_path / "b", [trial(0, [0.4]), trial(1, [1.2])])
    out_file = tmp_path / "cmp.json"
    assert main([str(da), str(db / "trials.jsonl"), "--out", str(out_file)]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed == json.loads(out_file.read_text())
    assert printed["alike_seeds"] == 2 and printed["a_source"] == str(da)
    plot = tmp_path / "cmp.png"
    dc = write(tmp_path / "c", [trial(0, [0.4]), trial(1, [None, 0.8], ["entangled", ""])])
    assert main([str(da), str(dc), "--plot", str(plot)]) == 0
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and plot.stat().st_size > 5000


def test_a_truncated_last_line_is_skipped_and_the_last_record_of_a_seed_wins(tmp_path):
    d = write(tmp_path / "a", [trial(0, [0.5]), trial(0, [0.9])])
    with open(d / "trials.jsonl", "a") as f:
        f.write('{"experiment": "bin-pick')
    (rec,) = load(d).values()
    assert rec["angle_error_deg"] == [0.9]


@pytest.mark.parametrize("content, message", [
    (None, "no campaign records at"),
    ("", "holds no trial records"),
    ('not json\n{"seed": 0}\n', ":1 is not JSON"),
    ('{"seed": 0}\n{"seed": 1}\n', "is not a trial record: it lacks"),
])
def test_bad_records_are_errors_that_name_them(tmp_path, capsys, content, message):
    a = write(tmp_path / "a", [trial(0, [0.5])])
    b = tmp_path / "b"
    if content is not None:
        b.mkdir()
        (b / "trials.jsonl").write_text(content)
    assert main([str(a), str(b)]) == 2
    assert message in capsys.readouterr().err


def test_different_experiments_or_no_common_seed_cannot_be_compared():
    with pytest.raises(CompareError, match="different experiments"):
        compare({0: trial(0, [0.5])}, {0: trial(0, [0.5], experiment="unknown-objects")})
    with pytest.raises(CompareError, match="no seed in common: A ran 0-1, B ran 5-5"):
        compare({0: trial(0, [0.5]), 1: trial(1, [0.5])}, {5: trial(5, [0.5])})
