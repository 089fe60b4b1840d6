"""One trial of the RX60 transfer benchmark (slow): the rod stays held in the cell's
gripper, the estimators switch within the 0.6 s goal and give a pose near the truth."""

import pytest

from benchmarks.inertial import BenchConfig, draw_trials, run_trial


@pytest.mark.slow
def test_one_transfer_trial():
    cfg = BenchConfig(n_trials=1, random_seed=5)
    res = run_trial(cfg, draw_trials(cfg)[0])
    riv = res["RIV"]
    assert riv["held"] and riv["slip_deg"] < 2.0
    for name in ("RIV", "RLS", "RTLS"):
        assert res[name]["switched"] and res[name]["switch_time_s"] <= 0.6
    assert riv["mass_error_pct"] < 5.0
    assert riv["com_error_mm"] < 5.0
    if riv["angle_error_deg"] is not None:
        assert riv["angle_error_deg"] < 10.0


def test_rig_uses_the_cells_gripper_and_calibrates_above_the_rod():
    import numpy as np
    from pydrake.geometry import Box

    from benchmarks.inertial import build_rig
    from models.parts import PART_LIBRARY
    from models.specs import GRIPPER

    cfg = BenchConfig(n_trials=1, random_seed=0)
    trial = draw_trials(cfg)[0]
    h = build_rig(cfg, trial)
    plant, robot = h["plant"], h["robot"]
    inspector = plant.get_geometry_query_input_port().Eval(
        plant.GetMyContextFromRoot(h["context"])).inspector()
    jaw = plant.GetBodyByName("jaw_left", robot.gripper)
    shapes = [inspector.GetShape(g) for g in plant.GetCollisionGeometriesForBody(jaw)]
    boxes = [s for s in shapes if isinstance(s, Box)]
    assert boxes and np.allclose(boxes[0].size(), GRIPPER.jaw_size)
    # at the start (calibration) the jaw tips hang above the rod's top face
    pc = plant.GetMyContextFromRoot(h["context"])
    z_tips = robot.gripper_frame.CalcPoseInWorld(pc).translation()[2]
    ring_top = cfg.pedestal_top_z + 2.0 * float(PART_LIBRARY["piston_rod"].aabb_O[1][2])
    assert z_tips - ring_top == pytest.approx(cfg.approach_height - trial.depth, abs=1e-3)
    assert z_tips > ring_top + 0.002
