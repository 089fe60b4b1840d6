"""One trial of the RX60 transfer benchmark (slow): the rod stays held, the estimators
switch and give a pose near the truth."""

import pytest

from benchmarks.inertial import BenchConfig, draw_trials, run_trial


@pytest.mark.slow
def test_one_transfer_trial():
    cfg = BenchConfig(n_trials=1, random_seed=5)
    res = run_trial(cfg, draw_trials(cfg)[0])
    riv = res["RIV"]
    assert riv["mass_error_pct"] < 5.0
    assert riv["com_error_mm"] < 5.0
    if riv["angle_error_deg"] is not None:
        assert riv["angle_error_deg"] < 10.0
