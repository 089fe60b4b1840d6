"""benchmarks.step_cost: the plant's step timed inside the benchmark's own run leaves that run
exactly as it was, and its split adds up."""

from __future__ import annotations

import json

import numpy as np
import pytest

from benchmarks.step_cost import STEP, StepCostProbe, main, rtf_figures
from diagrams.cell_run import run_cell
from diagrams.pile import PileConfig
from diagrams.station import CellOptions


def short_run(probe=None, t_end: float = 0.6):
    """A known-mode benchmark cell for ``t_end`` [s]; the plant's positions at every chunk."""
    options = CellOptions(pile=PileConfig(pile_type="piston_rods", n_parts=3, random_seed=0),
                          mode="known", cycles=1, random_seed=0)
    q = []

    def record(t, cell, context):
        if probe is not None:
            probe.probe(t, cell, context)
        q.append(cell.plant.GetPositionsAndVelocities(
            cell.plant.GetMyContextFromRoot(context)).copy())

    result = run_cell(options, None, max_time=t_end, record=False, probe=record,
                      progress=probe.progress if probe is not None else None)
    return result, np.array(q)


def test_the_probe_leaves_the_run_as_it_was():
    meter = StepCostProbe(repeat=2)
    plain, q_plain = short_run()
    probed, q_probed = short_run(meter)
    assert np.array_equal(q_plain, q_probed)  # bit for bit, every chunk
    assert plain.sim_time == probed.sim_time
    assert plain.state.phase == probed.state.phase
    rows = meter.rows
    assert len(rows) == len(q_probed) - 1  # every chunk after the first probe
    assert all(r["plant_ms_per_step"] > 0 and r["diagram_ms_per_step"] > 0 for r in rows)
    summary = meter.summary()
    share = summary["plant_share_of_cpu"]
    assert 0.0 < share < 1.5  # an estimate (timed at each chunk's first state only)
    assert sum(g["chunks"] for g in summary["by_awake"].values()) == len(rows)
    assert sum(g["chunks"] for g in summary["by_phase"].values()) == len(rows)


def test_the_command_prints_one_json_object(capsys):
    assert main(["--max-time", "0.3", "--parts", "2", "--cycles", "1", "--chunks"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["mode"] == "known" and out["sim_time_s"] == pytest.approx(0.3)
    assert out["chunks_measured"] == len(out["chunks"]) == 2


def test_the_real_time_factors_weigh_each_chunk_by_its_steps():
    rows = [{"steps": 50, "diagram_ms_per_step": 4.0, "plant_ms_per_step": 3.0},
            {"steps": 10, "diagram_ms_per_step": 1.0, "plant_ms_per_step": 0.5}]
    sim = 60 * STEP  # 0.12 s simulated; CPU 0.21 s for the Diagram, 0.155 s for the plant
    assert rtf_figures(rows) == {"rtf_cpu": round(sim / 0.21, 3),
                                 "rtf_plant_only": round(sim / 0.155, 3)}
    assert rtf_figures([]) == {"rtf_cpu": None, "rtf_plant_only": None}


def test_both_modes_add_up_over_the_two_runs(capsys, tmp_path):
    plot = tmp_path / "cost" / "step_cost.png"
    argv = ["--mode", "both", "--max-time", "0.3", "--parts", "2", "--cycles", "1", "--chunks",
            "--plot", str(plot)]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["plot"] == str(plot) and plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(out["modes"]) == ["known", "unknown"]
    assert out["sim_time_s"] == pytest.approx(0.6)
    rows = [r for m in out["modes"].values() for r in m["chunks"]]
    assert len(rows) == 4
    for name, key in (("rtf_cpu", "diagram_ms_per_step"), ("rtf_plant_only", "plant_ms_per_step")):
        cpu = 1e-3 * sum(r[key] * r["steps"] for r in rows)
        assert out[name] == pytest.approx(STEP * sum(r["steps"] for r in rows) / cpu, rel=1e-2)
        assert all(m[name] > 0 for m in out["modes"].values())


@pytest.mark.parametrize("argv", [["--repeat", "0"], ["--parts", "0"], ["--max-time", "-1"],
                                  ["--set", "sleep.rest_time=slow"], ["--plot", "cost.pdf"]])
def test_bad_arguments_are_refused_by_name(argv, capsys):
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert argv[0].lstrip("-").split(".")[0] in err or "sleep.rest_time" in err
