"""benchmarks.scene and benchmarks.cell: the still cell really holds still, sleeping is on
or off as asked, the transfer lengthening is the OTG's, arguments are validated."""

from __future__ import annotations

import pytest

from benchmarks.cell import main as cell_main
from benchmarks.cell import transfer_lengthening
from benchmarks.scene import SceneBenchmarkError, run, still_cell_rtf
from diagrams.pile import PileConfig
from diagrams.sleep import SleepConfig
from diagrams.station import CellOptions

N_PARTS = 3


@pytest.mark.parametrize("enabled", [True, False])
def test_still_cell_holds_the_arm_and_the_pile(enabled):
    options = CellOptions(pile=PileConfig(pile_type="mix", n_parts=N_PARTS), mode="unknown",
                          sleep=SleepConfig(enabled=enabled))
    got = still_cell_rtf(options, 0.3)
    assert got["rtf"] > 0 and got["parts"] == N_PARTS
    # the ended supervisor sends no target: the arm stays at home (PD + feed-forward)
    assert got["arm_drift_rad"] < 1e-3
    # every part sleeps with sleeping on (the gripper is far), none with it off
    assert got["parts_asleep_at_end"] == (N_PARTS if enabled else 0)
    # the settled pile stays where it settled (awake parts move < 5 mm)
    assert got["part_drift_m"] < 0.005


@pytest.mark.parametrize("kwargs", [{"runs": 0}, {"sim_time": 0.0}])
def test_scene_benchmark_rejects_bad_settings(kwargs):
    with pytest.raises(SceneBenchmarkError, match="runs|sim_time"):
        run(n_parts=1, **kwargs)


def test_excited_transfer_is_no_shorter_than_the_plain_one():
    got = transfer_lengthening()  # the excitation is fitted into it: 0 % where it fits
    assert got["transfer_excited_s"] >= got["transfer_s"] > 0
    assert got["transfer_lengthening_pct"] <= 10.0
    expected = 100 * (got["transfer_excited_s"] - got["transfer_s"]) / got["transfer_s"]
    assert got["transfer_lengthening_pct"] == pytest.approx(expected, abs=0.06)


@pytest.mark.parametrize("argv", [["--parts", "0"], ["--cycles", "0"], ["--max-time", "0"]])
def test_cell_benchmark_rejects_bad_arguments(argv):
    with pytest.raises(SystemExit) as info:
        cell_main(argv)
    assert info.value.code == 2


def test_rtf_by_phase_pools_the_chunks_with_a_part_between_the_jaws_apart():
    from benchmarks.cell import rtf_by_phase

    chunks = [("approach", 0.1, 0.2), ("approach", 0.1, 0.2), ("transfer", 0.1, 0.5),
              ("place", 0.1, 0.3), ("retreat", 0.1, 0.1)]
    got = rtf_by_phase(chunks)
    assert got["by_phase"]["approach"] == {"sim_s": 0.2, "wall_s": 0.4, "rtf": 0.5}
    assert got["held"] == {"sim_s": 0.2, "wall_s": 0.8, "rtf": 0.25}  # transfer, place
    assert got["free"] == {"sim_s": 0.3, "wall_s": 0.5, "rtf": 0.6}  # approach, retreat
    assert rtf_by_phase([])["held"]["rtf"] is None
