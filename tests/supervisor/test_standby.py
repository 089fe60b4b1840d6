"""The standby motion (SupervisorConfig.standby): while no pose is available the arm moves
towards the bin, out of the camera's view, so the first image and the retry image after a
failed attempt are hidden behind motion instead of waited for (issue 6, dead time)."""

from __future__ import annotations

import numpy as np
import pytest

from models.specs import LAYOUT
from systems.motion.kinematics import fk_gripper
from systems.motion.otg_core import JointTarget, MotionLimits, OtgPlanner
from systems.supervisor.logic import standby_pose
from systems.supervisor.state import EndReason, SupervisorConfig, SupervisorConfigError
from systems.supervisor.truth import arm_in_view, arm_occludes_markers
from tests.supervisor.test_logic import DT, MOVE_TIME, FakeCell, _run

HOME = np.array(SupervisorConfig().home_q)


def _otg_path(q_from, q_to) -> np.ndarray:
    """The OTG's samples (q) of the rest-to-rest move (the cell's OtgController plans it)."""
    from benchmarks.motion import _run as run_otg

    rows = run_otg(OtgPlanner(MotionLimits.from_spec()), np.asarray(q_from, dtype=float),
                   [JointTarget.position(np.asarray(q_to, dtype=float), 0)])
    return rows[:, :6]


def test_standby_pose_is_out_of_view_and_nearer_the_bin_than_home():
    q = standby_pose(HOME, SupervisorConfig().view_margin)
    assert not arm_in_view(q) and not arm_occludes_markers(q)
    bin_xy = np.array(LAYOUT.bin_center_xy)
    d_home = np.linalg.norm(fk_gripper(HOME)[:2, 3] - bin_xy)
    d_standby = np.linalg.norm(fk_gripper(q)[:2, 3] - bin_xy)
    assert d_standby < 0.8 * d_home
    assert np.linalg.norm(q - HOME) > 0.5


def test_the_otg_move_from_home_to_standby_never_enters_the_view():
    """The image taken while the arm goes to standby is not spoilt."""
    q = standby_pose(HOME, SupervisorConfig().view_margin)
    path = _otg_path(HOME, q)
    assert len(path) * DT > 0.3  # longer than an image and a plan: it can hide them
    assert np.allclose(path[-1], q, atol=1e-6)
    assert not any(arm_in_view(p) for p in path)
    # nor hides a calibration marker (0c53378's standby hid one: the depth correction
    # then fits two markers)
    assert not any(arm_occludes_markers(p) for p in path)


def test_first_attempt_waits_for_nothing_when_the_standby_move_hides_the_first_image():
    """The fake image takes 0.1 s and the plan the 0.05 s budget; the standby move 0.3 s."""
    s = _run(SupervisorConfig(mode="unknown", grasp="outer", max_cycles=1),
             FakeCell(interpolate=True))
    assert s.end is EndReason.CYCLES_DONE
    first = s.records[0]
    assert first.dead_time_s == pytest.approx(0.0, abs=DT)
    names = [p.name for p in first.phases if p.resource == "robot"]
    assert "standby" in names and "wait" not in names
    # the approach started when the plan was ready, on the way to standby
    plan = next(p for p in first.phases if p.name == "plan")
    approach = next(p for p in first.phases if p.name == "approach")
    assert approach.t_start == pytest.approx(plan.t_end, abs=2 * DT)
    assert approach.t_start < MOVE_TIME  # before the standby move would have ended


def test_without_standby_the_first_image_is_dead_time():
    s = _run(SupervisorConfig(mode="unknown", grasp="outer", max_cycles=1, standby=False),
             FakeCell(interpolate=True))
    assert s.records[0].dead_time_s >= 0.1 + 0.05 - 2 * DT  # image + planner budget


@pytest.mark.parametrize("standby", [True, False])
def test_retry_image_after_a_failed_attempt_is_taken_during_the_abort(standby):
    """An empty grasp: the retry's image is taken as soon as the arm has left the view,
    abort_settle_time after the release, while it goes home, instead of once it is there
    (sessions 1-7: the retry waited the whole image, 0.158 s in session 7's benchmark).
    The abort ends at home also with the standby on: ending it at standby left 5 of 50
    bin-picking trials without a pose right after a failure (results/session8)."""
    cfg = SupervisorConfig(mode="unknown", grasp="outer", max_cycles=1, standby=standby)
    s = _run(cfg, FakeCell(empty_grasps=1, interpolate=True))
    assert [c.failure for c in s.records] == ["empty_grasp", ""]
    abort = next(p for p in s.records[0].phases if p.name == "abort")
    second = [p for p in s.phases if p.name == "acquire"][1]
    assert abort.t_start < second.t_start < abort.t_end  # taken during the abort ...
    release_t = abort.t_start + MOVE_TIME  # ... after the stop (one fake move) and the
    assert second.t_start >= release_t + cfg.abort_settle_time - DT  # release + settling
    assert s.records[1].dead_time_s <= DT + 1e-9  # one control cycle


def test_bad_standby_q_names_the_field():
    with pytest.raises(SupervisorConfigError, match="standby_q"):
        SupervisorConfig(standby_q=(0.0, 1.0))
    with pytest.raises(SupervisorConfigError, match="standby_q"):
        SupervisorConfig(standby_q=(0.0, 1.0, 2.0, 3.0, 4.0, float("nan")))


def test_known_mode_rests_for_the_sensor_calibration_first():
    """The estimator calibrates the offsets on still samples of the empty gripper: the
    standby move starts only after calibration_time at rest (phase calibrate; the first
    image is taken meanwhile, so the rest is not dead time)."""
    cfg = SupervisorConfig(mode="known", grasp="inner", max_cycles=1)
    s = _run(cfg, FakeCell(interpolate=True), t_end=1.0)
    robot = [p for p in s.phases if p.resource == "robot"]
    assert [p.name for p in robot[:3]] == ["start", "calibrate", "standby"]
    assert robot[1].duration == pytest.approx(cfg.calibration_time, abs=2 * DT)
    unknown = _run(SupervisorConfig(mode="unknown", grasp="outer", max_cycles=1),
                   FakeCell(interpolate=True), t_end=1.0)
    assert "calibrate" not in [p.name for p in unknown.phases]


def test_known_mode_rests_for_the_calibration_again_after_a_failed_attempt():
    """After an abort the retry's calibration window would hold only the approach's
    samples (33ebf58: retries 2.74 deg mean against 0.96 on first attempts)."""
    from models.fixtures.feeder import X_WO_feeder
    from systems.supervisor.logic import CycleLogic, Targets
    from systems.supervisor.state import Phase, SupervisorState
    from tests.supervisor.test_logic import FakeTruth

    cfg = SupervisorConfig(mode="known", grasp="outer", max_cycles=1)
    x, y = LAYOUT.drop_bin_center_xy
    logic = CycleLogic(cfg, Targets(X_WO_feeder().GetAsMatrix4(), np.array([x, y, 0.13])))
    s, truth, cell, t, approaches = SupervisorState(), FakeTruth(), \
        FakeCell(empty_grasps=1, interpolate=True), 0.0, 0
    while t < 10.0 and approaches < 2:
        phase = s.phase
        s = logic.step(s, cell.inputs(t, s, truth))
        approaches += s.phase is Phase.APPROACH and phase is not Phase.APPROACH
        t += DT
    assert [c.failure for c in s.records] == ["empty_grasp"]
    after = [p for p in s.phases if p.resource == "robot" and p.t_start >= s.records[0].t_end]
    names = [p.name for p in after]
    assert "calibrate" in names
    rest = after[names.index("calibrate")]
    assert rest.duration == pytest.approx(cfg.calibration_time, abs=2 * DT)
    assert sum(p.duration for p in after if p.name == "wait") <= DT + 1e-9  # not dead time


def test_the_marker_check_sees_an_arm_over_a_marker():
    """A gripper 0.1 m above a marker occludes it; home occludes none."""
    from systems.motion.ik import solve_ik_gripper
    from systems.motion.primitives import gripper_pose

    assert not arm_occludes_markers(HOME)
    reachable = 0
    for m in LAYOUT.markers:  # (the far markers are out of the RX60's reach from above)
        res = solve_ik_gripper(gripper_pose((m[0], m[1], m[2] + 0.1), 0.0), HOME)
        if res.ok:
            reachable += 1
            assert arm_occludes_markers(res.q)
    assert reachable >= 1
