"""The supervisor's cycle (paper Fig. 6) against a fake cell: an ideal OTG that reaches
every target after a fixed time, a gripper that settles after its stroke, a planner whose
result arrives when requested.  Checks the order of the phases, the hidden vision, the
dead-time accounting, the retry after an empty grasp and the end of the run."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix

from models.specs import LAYOUT
from systems.motion.gripper_driver import GripperState
from systems.motion.kinematics import fk_gripper
from systems.motion.otg_core import OtgState, OtgStatus
from systems.planner.types import BestPose, GraspPose, PlanStatus
from systems.supervisor.logic import CycleLogic, SupervisorInputs, Targets
from systems.supervisor.records import summarize
from systems.supervisor.state import (
    EndReason,
    EstimateInfo,
    Phase,
    SupervisorConfig,
    SupervisorConfigError,
    SupervisorState,
)
from systems.supervisor.truth import arm_in_view

DT = 0.002
MOVE_TIME = 0.3  # every OTG target is reached this long after it was sent [s]
PLANNER_S = 0.004  # measured planner time of the fake plan [s]


def _pose(x=0.38, y=0.0, z=0.05) -> BestPose:
    X_WG = RigidTransform(RotationMatrix.MakeXRotation(math.pi), [x, y, z])
    pose = GraspPose(u=320, v=240, phi=0.0, z=1.0, d_a=0.03, approach_depth=0.02,
                     score=0.01, width=0.03, p_CG=np.zeros(3), X_WG=X_WG, X_WG_grasp=X_WG)
    return BestPose(PlanStatus.FOUND, pose, 0, PLANNER_S, 0.002, 0.002)


class FakeTruth:
    def __init__(self):
        self.in_bin = 3

    def part_in_gripper(self):
        return "part_00"

    def parts_in_bin(self):
        return self.in_bin

    def part_positions(self):
        return {"part_00": np.zeros(3)}  # never moves: the nearest-G guess is kept

    def X_GO(self, part):
        return np.eye(4)

    def X_WO(self, part):
        X = np.eye(4)
        x, y = LAYOUT.drop_bin_center_xy
        X[:3, 3] = [x, y, 0.03]
        return X


@dataclass
class FakeCell:
    """Executes the supervisor's outputs ideally."""

    empty_grasps: int = 0  # the first attempts close on nothing
    no_pose_from: int = 10**9  # plan requests from this one on find no pose ...
    no_pose_until: int = 10**9  # ... up to (not including) this one
    # the arm moves linearly in joint space to each target over MOVE_TIME, and a target
    # where it already is is reached at once (False: every target takes MOVE_TIME and
    # the arm jumps there when it is reached)
    interpolate: bool = False

    def __post_init__(self):
        self.q = np.array(SupervisorConfig().home_q)
        self.sent_t = 0.0
        self.seq = -1
        self.close = False
        self.close_t = -1.0
        self.kinect_seq = 0
        self.acq_req = 0
        self.acq_t = math.inf
        self.plan_req = 0
        self.plan = BestPose(PlanStatus.NOT_REQUESTED, None, 0, 0.0, 0.0, 0.0)
        self.attempt = 0

    def inputs(self, t: float, s: SupervisorState, truth) -> SupervisorInputs:
        if s.target is not None and s.target.seq != self.seq:
            self.seq, self.sent_t, self.q_from = s.target.seq, t, self.q.copy()
        reached = t - self.sent_t >= MOVE_TIME or (
            self.interpolate and s.target is not None and np.allclose(self.q_from, s.target.q))
        if s.target is not None and reached:
            self.q = s.target.q.copy()
        elif s.target is not None and self.interpolate:
            self.q = self.q_from + (t - self.sent_t) / MOVE_TIME * (s.target.q - self.q_from)
        otg = replace(OtgState.hold(self.q), seq_accepted=self.seq, seq_seen=self.seq,
                      reached=reached, status=OtgStatus.REACHED if reached else
                      OtgStatus.MOVING)
        if s.gripper_close != self.close:
            self.close, self.close_t = s.gripper_close, t
            if s.gripper_close:
                self.attempt += 1
        if t - self.close_t < 0.05:
            grip = GripperState.CLOSING if self.close else GripperState.OPENING
        elif self.close:
            grip = (GripperState.CLOSED_EMPTY if self.attempt <= self.empty_grasps
                    else GripperState.CLOSED_ON_OBJECT)
        else:
            grip = GripperState.OPEN
        if s.acquire_request != self.acq_req:
            self.acq_req, self.acq_t = s.acquire_request, t
        if t - self.acq_t >= 0.1:
            self.kinect_seq, self.acq_t = self.kinect_seq + 1, math.inf
        if s.plan_request != self.plan_req:
            self.plan_req = s.plan_request
            self.plan = replace(_pose(), request_seq=s.plan_request)
            if self.no_pose_from <= s.plan_request < self.no_pose_until:
                self.plan = BestPose(PlanStatus.NO_CANDIDATE, None, s.plan_request,
                                     PLANNER_S, 0.002, 0.002)
        q = self.q.copy()
        return SupervisorInputs(t=t, q=q, otg=otg, gripper=grip,
                                kinect_seq=self.kinect_seq, plan=self.plan,
                                estimate=EstimateInfo(), f_S=np.zeros(3),
                                arm_in_view=lambda: arm_in_view(q), truth=truth)


def _run(cfg: SupervisorConfig, cell: FakeCell, t_end: float = 30.0, truth=None):
    x, y = LAYOUT.drop_bin_center_xy
    logic = CycleLogic(cfg, Targets(np.eye(4), np.array([x, y, 0.13])))
    s, truth, t = SupervisorState(), truth or FakeTruth(), 0.0
    while t < t_end and s.end is EndReason.RUNNING:
        s = logic.step(s, cell.inputs(t, s, truth))
        t += DT
    return s


def test_unknown_mode_cycles_in_paper_order_with_vision_hidden():
    s = _run(SupervisorConfig(mode="unknown", grasp="outer", max_cycles=2), FakeCell())
    assert s.end is EndReason.CYCLES_DONE
    assert [c.success for c in s.records] == [True, True]
    robot = [p.name for p in s.records[1].phases if p.resource == "robot"]
    order = ["approach", "grasp", "depart", "transfer", "place", "release", "retreat"]
    assert [p for p in robot if p in order] == order
    # the second pose was planned while the first part was carried: no dead time
    assert s.records[1].dead_time_s == pytest.approx(0.0, abs=DT)
    # the first approach cannot start before the first image and plan exist
    first = next(p for p in s.records[0].phases if p.name == "approach")
    assert first.t_start >= 0.1 + PLANNER_S
    vision = [p for p in s.records[1].phases if p.resource == "vision"]
    assert [p.name for p in vision][:2] == ["acquire", "plan"]
    assert vision[1].duration >= PLANNER_S - 1e-9  # the planner's time is not free
    for c in s.records:
        assert c.destination == "drop_bin" and c.planner_ms == pytest.approx(1e3 * PLANNER_S)


class CarriedTruth(FakeTruth):
    """Parts 00 and 01 hang from the jaws once they close (01 hooked on 00, 60 mm lower)
    and stay where the gripper opens; part 02 never moves."""

    def __init__(self, cell: FakeCell):
        super().__init__()
        self.cell = cell

    def part_positions(self):
        p = fk_gripper(self.cell.q)[:3, 3] if self.cell.close else np.array([0.38, 0.0, 0.02])
        if not self.cell.close and self.cell.attempt:  # released: where the jaws opened
            p = self.released
        else:
            self.released = p.copy()
        return {"part_00": p - [0.0, 0.0, 0.01], "part_01": p - [0.0, 0.0, 0.07],
                "part_02": np.array([0.30, 0.05, 0.02])}

    def X_WO(self, part):
        X = np.eye(4)
        X[:3, 3] = self.part_positions()[part]
        return X


def test_a_part_carried_with_the_held_one_is_logged_as_delivered_along():
    cell = FakeCell()
    s = _run(SupervisorConfig(mode="unknown", grasp="outer", max_cycles=1), cell,
             truth=CarriedTruth(cell))
    assert s.end is EndReason.CYCLES_DONE
    (c,) = s.records
    assert c.success and c.part == "part_00"
    assert c.carried_with == ("part_01",) and c.also_delivered == ("part_01",)
    assert summarize(s.records, 10.0)["parts_delivered_along"] == 1
    # nothing moved with the gripper (FakeTruth): nothing carried along
    s = _run(SupervisorConfig(mode="unknown", grasp="outer", max_cycles=1), FakeCell())
    assert s.records[0].carried_with == () and s.records[0].also_delivered == ()


def test_empty_grasp_is_retried_at_once_and_logged():
    s = _run(SupervisorConfig(mode="unknown", grasp="outer", max_cycles=1),
             FakeCell(empty_grasps=1))
    assert s.end is EndReason.CYCLES_DONE
    assert [c.failure for c in s.records] == ["empty_grasp", ""]
    assert s.records[1].retries == 1 and s.records[1].success


def test_too_many_failures_end_with_no_valid_pose():
    s = _run(SupervisorConfig(mode="unknown", grasp="outer", max_cycles=1, max_retries=1),
             FakeCell(empty_grasps=10))
    assert s.end is EndReason.NO_VALID_POSE
    assert len(s.records) == 2 and not any(c.success for c in s.records)


def test_no_pose_plan_during_the_transfer_is_retried_while_the_arm_is_away():
    """Plan 2 (the image taken while the first part is carried) finds nothing: a new image
    is taken at once, behind the same motion, so the second attempt waits for nothing
    (session 6's benchmark: it waited 0.186 s, the retry image after the retreat)."""
    cell = FakeCell(no_pose_from=2, no_pose_until=3)
    s = _run(SupervisorConfig(mode="unknown", grasp="outer", max_cycles=2), cell)
    assert s.end is EndReason.CYCLES_DONE
    assert [c.success for c in s.records] == [True, True]
    assert cell.plan_req == 4  # 1st pick, dropped, its replacement, taken during the 2nd
    plans = [p for p in s.phases if p.resource == "vision" and p.name == "plan"]
    retreat = next(p for p in s.records[0].phases if p.name == "retreat")
    assert plans[2].t_end < retreat.t_end  # the retry was ready before the robot asked
    assert s.records[1].dead_time_s == pytest.approx(0.0, abs=DT)


def test_no_pose_images_while_busy_still_end_the_run_after_max_retries():
    """After the first pick no image finds a pose: the run ends no_valid_pose after the
    same max_retries + 1 images as when each one waited for the robot."""
    for max_retries in (0, 1, 3):
        cell = FakeCell(no_pose_from=2)
        s = _run(SupervisorConfig(mode="unknown", grasp="outer", max_cycles=3,
                                  max_retries=max_retries), cell)
        assert s.end is EndReason.NO_VALID_POSE
        assert [c.success for c in s.records] == [True]
        assert cell.plan_req == 1 + max_retries + 1


def test_home_pose_is_out_of_view_and_pick_pose_in_view():
    assert not arm_in_view(np.array(SupervisorConfig().home_q))
    from systems.motion.ik import solve_ik_gripper
    from systems.motion.primitives import gripper_pose

    res = solve_ik_gripper(gripper_pose((0.38, 0.0, 0.06), 0.0),
                           np.array(SupervisorConfig().home_q))
    assert res.ok and arm_in_view(res.q)
    assert fk_gripper(res.q)[2, 3] == pytest.approx(0.06)


@pytest.mark.parametrize("field,value", [("mode", "fast"), ("grasp", "side"),
                                         ("max_cycles", 0), ("grasp_timeout", -1.0)])
def test_bad_config_names_the_field(field, value):
    with pytest.raises(SupervisorConfigError, match=field):
        SupervisorConfig(**{field: value})


@dataclass
class SlowPlannerCell(FakeCell):
    """Plans that measure ``cpu_s`` and model their work as ``work_model_s`` (the
    antipodal sampler's BestPose)."""

    cpu_s: float = 0.9
    work_model_s: float | None = 0.3

    def inputs(self, t, s, truth):
        inp = super().inputs(t, s, truth)
        if inp.plan.status is PlanStatus.FOUND:
            inp = replace(inp, plan=replace(inp.plan, cpu_s=self.cpu_s,
                                            work_model_s=self.work_model_s))
        return inp


@pytest.mark.parametrize("latency,model,expected", [
    ("budget", 0.3, 0.3),  # the modelled work, not the measured 0.9 s: deterministic
    ("budget", 0.01, 0.05),  # a model under the budget: the budget
    ("budget", None, 0.9),  # no model: the measured time of an overrun
    ("measured", 0.3, 0.9),  # measured: always the measured time
])
def test_a_slow_plans_latency_is_its_modelled_work_in_budget_mode(latency, model, expected):
    cell = SlowPlannerCell(work_model_s=model)
    s = _run(SupervisorConfig(mode="unknown", grasp="outer", max_cycles=1,
                              planner_latency=latency), cell)
    plan = next(p for p in s.records[0].phases if p.name == "plan")
    assert plan.duration == pytest.approx(expected, abs=DT + 1e-9)
    assert (s.latency_overruns > 0) == (expected > 0.05)  # (the next image is planned too)


def _drop_attempts(monkeypatch, reachable):
    """Patches the transfer-and-place so that only orientations ``reachable(R)`` reach the
    drop point; returns the list of orientations tried there."""
    from systems.motion.ik import UnreachablePoseError

    tried = []
    real = CycleLogic._transfer_and_place

    def transfer_and_place(self, s, X_WG, q, cfg):
        if np.allclose(X_WG[:3, 3], self.targets.p_W_drop):
            tried.append(X_WG[:3, :3].copy())
            if not reachable(X_WG[:3, :3]):
                raise UnreachablePoseError("every IK branch violates a joint limit (test)")
        return real(self, s, X_WG, q, cfg)

    monkeypatch.setattr(CycleLogic, "_transfer_and_place", transfer_and_place)
    return tried


def test_a_drop_pose_out_of_reach_is_tried_turned_and_levelled(monkeypatch):
    """A part only has to fall into the drop bin: when the grasp's orientation cannot
    reach the drop point, the jaws are turned half a turn about the vertical, then
    levelled (approach axis straight down)."""
    tried = _drop_attempts(monkeypatch, lambda R: R[2, 2] < -1.0 + 1e-9 and len(tried) > 2)
    s = _run(SupervisorConfig(mode="unknown", grasp="outer", max_cycles=1), FakeCell())
    assert s.records[0].success and s.records[0].destination == "drop_bin"
    R0, R1, R2 = tried[:3]
    np.testing.assert_allclose(R1, np.diag([-1.0, -1.0, 1.0]) @ R0, atol=1e-12)
    np.testing.assert_allclose(R2[:, 2], [0.0, 0.0, -1.0], atol=1e-12)  # levelled
    np.testing.assert_allclose(R2.T @ R2, np.eye(3), atol=1e-12)
    assert np.linalg.det(R2) == pytest.approx(1.0)


def test_an_unreachable_drop_pose_fails_the_attempt_instead_of_the_run(monkeypatch):
    """No orientation reaches the drop point: the attempt fails as ``unreachable`` (the
    part released over the bin) and the run goes on to its next attempt."""
    tried = _drop_attempts(monkeypatch, lambda R: False)
    s = _run(SupervisorConfig(mode="unknown", grasp="outer", max_cycles=1), FakeCell(),
             t_end=8.0)
    first = s.records[0]
    assert not first.success and first.failure.startswith("unreachable: drop pose")
    assert len(tried) >= 3 and len(s.records) >= 2  # tried every orientation, then retried


@dataclass
class BrakingCell(FakeCell):
    """The OTG brakes the first place motion halfway (a path sample past a joint's v_max,
    otg_core's emergency brake): the target counts as refused, the arm stops where it is."""

    braked_seq: int = -1

    def inputs(self, t: float, s: SupervisorState, truth) -> SupervisorInputs:
        inp = super().inputs(t, s, truth)
        placing = s.phase is Phase.PLACE and s.target is not None
        if placing and self.braked_seq < 0 and t - self.sent_t >= MOVE_TIME / 2:
            self.braked_seq = s.target.seq
        if self.braked_seq >= 0 and self.seq == self.braked_seq:
            otg = replace(inp.otg, seq_rejected=self.braked_seq, reached=True,
                          status=OtgStatus.LIMIT_STOP,
                          message=f"target seq {self.braked_seq}: its path would turn J4 at "
                                  "-7.25 rad/s, past v_max 7.156: braked")
            inp = replace(inp, otg=otg)
        return inp


def test_a_place_motion_braked_by_the_otg_fails_the_attempt_and_the_run_goes_on():
    cell = BrakingCell()
    s = _run(SupervisorConfig(mode="unknown", grasp="outer", max_cycles=1), cell, t_end=12.0)
    assert cell.braked_seq >= 0
    first = s.records[0]
    assert not first.success
    assert first.failure.startswith("unreachable: target seq") and "past v_max" in first.failure
    assert s.end is EndReason.CYCLES_DONE and s.records[-1].success  # retried at once
