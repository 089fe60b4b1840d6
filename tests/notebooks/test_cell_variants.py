"""benchmarks.cell --set and benchmarks.cell_ab: cell variants by CellOptions field, side by
side in one process, with their outcome beside their cost."""

from __future__ import annotations

import pytest

from benchmarks.cell import main as cell_main
from benchmarks.cell import parse_overrides
from benchmarks.cell_ab import main as ab_main
from benchmarks.cell_ab import run as ab_run
from diagrams.sleep import SleepConfig


def test_overrides_set_booleans_and_sleep_numbers():
    got = parse_overrides(["lazy_render=false", "rigid_parts=TRUE", "sleep.rest_time=0.1",
                           "sleep.sleep_radius=0.3"])
    assert got["lazy_render"] is False and got["rigid_parts"] is True
    assert got["sleep"] == SleepConfig(rest_time=0.1, sleep_radius=0.3)
    assert parse_overrides([]) == {}


def test_overrides_set_optional_booleans_or_the_modes_default():
    assert parse_overrides(["standby=TRUE"]) == {"standby": True}
    assert parse_overrides(["standby=none"]) == {"standby": None}
    assert parse_overrides(["ring_meshes=false"]) == {"ring_meshes": False}
    with pytest.raises(ValueError, match=r"FIELD=true\|false\|none with FIELD one of "
                                         r"\['ring_meshes', 'standby'\]") as info:
        parse_overrides(["standby=sometimes"])
    assert "'standby=sometimes'" in str(info.value)


def test_overrides_choose_the_sleepers_wake_rule():
    got = parse_overrides(["sleep.wake=proximity", "sleep.wake_margin=0.02"])
    assert got["sleep"] == SleepConfig(wake="proximity", wake_margin=0.02)
    with pytest.raises(ValueError, match="sleep.wake=RULE with RULE one of") as info:
        parse_overrides(["sleep.wake=nearby"])
    assert "'sleep.wake=nearby'" in str(info.value)


def test_overrides_set_optional_numbers_checked_by_cell_options():
    got = parse_overrides(["jaw_pad_modulus=1e7", "max_lever=none"])
    assert got == {"jaw_pad_modulus": 1.0e7, "max_lever": None}
    for item in ("jaw_pad_modulus=-3e6", "jaw_pad_modulus=nan", "max_lever=0"):
        with pytest.raises(ValueError, match="must be None or a finite number > 0") as info:
            parse_overrides([item])
        assert repr(item) in str(info.value)


@pytest.mark.parametrize("item", ["lazy_render=1", "mode=known", "sleep.enabled=false",
                                  "sleep.rest_time=slow", "lazy_render"])
def test_bad_overrides_name_the_item_and_the_expected_form(item):
    with pytest.raises(ValueError, match="FIELD=true|false") as info:
        parse_overrides([item])
    assert repr(item) in str(info.value)


@pytest.mark.parametrize("main", [cell_main, ab_main])
def test_the_benchmarks_reject_a_bad_set(main):
    argv = ["--set", "nothing=true"] if main is cell_main else ["--variant", "nothing=true"]
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2


def test_variants_advance_in_turns_to_the_same_simulated_time():
    got = ab_run(["", "lazy_render=false"], mode="unknown", n_parts=1, max_time=0.2,
                 window=0.1)
    a, b = got["variants"]
    assert (a["variant"], b["variant"]) == ("default", "lazy_render=false")
    for row in (a, b):
        assert row["sim_s"] == pytest.approx(0.2) and row["wall_s"] > 0
        assert row["ms_per_step"] > 0 and row["rtf"] > 0
    assert a["step_cost_ratio_to_first"] == 1.0 and b["step_cost_ratio_to_first"] > 0
    for row in (a, b):  # the process CPU time beside the wall time, and the contacts
        assert row["cpu_ms_per_step"] > 0 and row["cpu_cost_ratio_to_first"] > 0
        assert row["cpu_ms_per_step_by_phase"].keys() == row["ms_per_step_by_phase"].keys()
        assert sum(row["sim_s_by_phase"].values()) == pytest.approx(0.2)
        for counts in row["contacts_by_phase"].values():
            assert counts.keys() == {"patches", "polygons", "point_pairs"}
            assert min(counts.values()) >= 0
    # the same cell in both: the same phases, the same (still running) outcome
    assert a["ms_per_step_by_phase"].keys() == b["ms_per_step_by_phase"].keys()
    assert (a["end"], a["attempts"]) == (b["end"], b["attempts"])
