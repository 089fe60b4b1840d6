"""benchmarks.campaign's arithmetic and its argument checks (the measurement itself is
the command; results/session7 and results/session20 hold runs of it)."""

import pytest

from benchmarks.campaign import main, same_cpu_speedup


def test_same_cpu_speedup_removes_a_drift_of_the_machine_speed():
    # 2 workers, each trial costing the same CPU: the rate ratio stands
    one = {"trials_per_minute": 10.0, "trial_cpu_s_mean": 4.0}
    two = {"trials_per_minute": 19.0, "trial_cpu_s_mean": 4.0}
    assert same_cpu_speedup(one, two) == 19.0 / 10.0
    # the machine ran 25 % slower during the 1-worker phase (5 s CPU a trial instead of
    # 4): the raw ratio 2.5 overstates the scaling; with the CPU held equal it is 2.0
    slow_one = {"trials_per_minute": 8.0, "trial_cpu_s_mean": 5.0}
    two = {"trials_per_minute": 20.0, "trial_cpu_s_mean": 4.0}
    assert same_cpu_speedup(slow_one, two) == pytest.approx(2.0)


@pytest.mark.parametrize("argv", [["--trials", "1"], ["--parts", "0"], ["--max-time", "0"]])
def test_bad_arguments_exit_with_a_usage_error(argv, capsys):
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2
    assert "need --trials >= 2" in capsys.readouterr().err


def test_warm_piles_settles_each_trial_pile_once_into_the_cache(tmp_path, monkeypatch):
    # both timed phases must find the piles settled: the first call settles them into the
    # cache, a later process (here: an emptied memory cache) loads them from disk
    import diagrams.pile as pile_mod
    from benchmarks.campaign import warm_piles
    from diagrams.campaign_trial import TrialSettings

    monkeypatch.setattr(pile_mod, "CACHE_DIR", tmp_path)
    monkeypatch.setattr(pile_mod, "_MEMORY", {})
    settings = TrialSettings(n_parts=1, picks=1, max_time=1.0)
    first = warm_piles([0, 1], settings)
    assert first["piles"] == 2 and first["settled_now"] == 2
    assert len(list(tmp_path.glob("*.npz"))) == 2
    monkeypatch.setattr(pile_mod, "_MEMORY", {})
    again = warm_piles([0, 1], settings)
    assert again["settled_now"] == 0
