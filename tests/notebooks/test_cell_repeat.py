"""benchmarks.cell --runs / --compare (benchmarks.cell_repeat): medians over repeated runs,
side-by-side ratios, the same outcome from every run of one scenario and seed, failed
runs listed and not counted."""

import io
import json
import statistics
import subprocess
import sys

import pytest

from benchmarks.cell import main as cell_main
from benchmarks.cell_repeat import RepeatError, aggregate, outcome, repeat, subprocess_runner


def fake(rtf: float, cpu_rtf: float | None = None, picks: int = 2, errors=None) -> dict:
    """A benchmarks.cell object with the fields the aggregation reads."""
    cpu_rtf = rtf if cpu_rtf is None else cpu_rtf
    return {"rtf": rtf, "rtf_with_build": rtf * 0.9, "cpu_rtf": cpu_rtf,
            "rtf_held": rtf * 0.7, "rtf_free": rtf * 1.5,
            "by_mode": {"known": {"rtf": rtf * 0.8}, "unknown": {"rtf": rtf * 2.0}},
            "modes": {"known": {"sim_time_s": 21.2, "end": "cycles_done",
                                "summary": {"picks": picks, "attempts": 3},
                                "cycle_s": [3.704, 3.728], "dead_time_s": [0.12, 0.002]},
                      "unknown": {"sim_time_s": 3.7, "end": "no_valid_pose",
                                  "summary": {"picks": 1, "attempts": 1},
                                  "cycle_s": [3.612], "dead_time_s": [0.0]}},
            "cycle_s_median": 3.704, "dead_time_s_median": 0.002,
            "machine": {"load_average_before": [0.9, 1.0, 1.0]}, "errors": errors or {}}


def test_aggregate_reports_the_medians_and_every_run():
    runs = [fake(0.38), fake(0.33), fake(0.356)]
    out = aggregate(runs)
    assert out["runs_n"] == 3
    assert out["rtf"] == pytest.approx(0.356)
    assert out["rtf_held"] == pytest.approx(statistics.median([0.38 * 0.7, 0.33 * 0.7,
                                                               0.356 * 0.7]), abs=1e-3)
    assert out["rtf_by_mode"]["unknown"] == pytest.approx(0.712, abs=1e-3)
    assert [r["rtf"] for r in out["runs"]] == [0.38, 0.33, 0.356]
    assert out["same_outcome"] and out["outcome_differences"] == []
    assert out["cycle_s_median"] == 3.704 and out["first_run"] is runs[0]


def test_aggregate_flags_a_run_that_did_something_else():
    out = aggregate([fake(0.4), fake(0.4, picks=1)])
    assert not out["same_outcome"]
    (diff,) = out["outcome_differences"]
    assert diff["run"] == 2 and diff["mode"] == "known"
    assert diff["this"]["picks"] == 1 and diff["first"]["picks"] == 2


def test_outcome_leaves_the_timings_out():
    assert outcome(fake(0.4)) == outcome(fake(0.9, cpu_rtf=0.1))
    assert outcome(fake(0.4)) != outcome(fake(0.4, picks=3))


def test_repeat_alternates_base_and_variant_and_pairs_the_ratios():
    calls = []
    figures = iter([0.40, 0.60, 0.30, 0.33, 0.50, 0.55])

    def runner(argv):
        calls.append(argv)
        return fake(next(figures))

    out = repeat(["--quick"], 3, ["compliant_bins=false"], runner=runner, log=io.StringIO())
    assert calls == [["--quick"], ["--quick", "--set", "compliant_bins=false"]] * 3
    assert out["pairs"] == 3 and out["rtf_ratios"] == [1.5, 1.1, 1.1]
    assert out["rtf_ratio_median"] == pytest.approx(1.1)
    assert out["base"]["rtf"] == pytest.approx(0.40)
    assert out["variant"]["rtf"] == pytest.approx(0.55)
    assert out["same_run"] and out["errors"] == []


def test_a_failed_run_is_listed_and_the_others_go_on():
    results = iter([fake(0.4), RuntimeError("exit 1, no JSON"),
                    fake(0.3, errors={"known": {"error": "SAP failed"}}), fake(0.5),
                    fake(0.45), fake(0.5)])

    def runner(argv):
        r = next(results)
        if isinstance(r, Exception):
            raise r
        return r

    log = io.StringIO()
    out = repeat([], 3, ["standby=true"], runner=runner, log=log)
    # pair 1: the variant failed; pair 2: the base reported an error; pair 3 ran
    assert [(e["run"], e["variant"]) for e in out["errors"]] == [(1, True), (2, False)]
    assert "SAP failed" in out["errors"][1]["error"]
    assert out["pairs"] == 1 and out["rtf_ratios"] == [round(0.5 / 0.45, 3)]
    assert out["base"]["runs_n"] == 2 and out["variant"]["runs_n"] == 2
    assert "run 2/6 (variant) failed" in log.getvalue()


@pytest.mark.parametrize("runs", [0, -1, True, 1.5])
def test_repeat_rejects_a_bad_number_of_runs(runs):
    with pytest.raises(RepeatError, match="--runs must be an integer >= 1"):
        repeat([], runs, runner=lambda argv: fake(0.4), log=io.StringIO())


@pytest.mark.parametrize("argv, message", [
    (["--runs", "0"], "--runs must be >= 1, got 0"),
    (["--compare", "bogus=1"], "'bogus=1'"),
    (["--compare", "jaw_pad_modulus=-3"], "jaw_pad_modulus"),
])
def test_the_cli_rejects_bad_runs_and_compare_items(argv, message, capsys):
    with pytest.raises(SystemExit) as error:
        cell_main(argv)
    assert error.value.code == 2
    assert message in capsys.readouterr().err


def test_two_runs_in_fresh_processes_do_the_same_thing():
    """The same scenario and seed, two processes: the same picks, cycle and dead times
    (determinism), and the medians are those of the two runs."""
    proc = subprocess.run([sys.executable, "-m", "benchmarks.cell", "--runs", "2", "--quick",
                           "--mode", "unknown"], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    out = json.loads(proc.stdout)
    assert out["runs_n"] == 2 and out["errors"] == []
    assert out["same_outcome"], out["outcome_differences"]
    rtfs = [r["rtf"] for r in out["runs"]]
    assert all(r > 0 for r in rtfs)
    assert out["rtf"] == pytest.approx(statistics.median(rtfs), abs=1e-3)
    assert out["first_run"]["modes"]["unknown"]["summary"]["attempts"] >= 1
    assert "run 2/2 (base)" in proc.stderr


def test_a_run_past_its_time_budget_is_stopped_and_reported():
    with pytest.raises(RuntimeError, match="longer than 0.01 s"):
        subprocess_runner(["--quick"], timeout_s=0.01)


def test_a_run_that_prints_no_json_reports_its_stderr():
    with pytest.raises(RuntimeError, match=r"(?s)exit 2, no JSON on stdout.*--runs must be"):
        subprocess_runner(["--runs", "0"])
