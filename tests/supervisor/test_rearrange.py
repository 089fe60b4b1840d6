"""Rearrangements (SupervisorConfig.max_rearrangements): when no inner grasp is valid, an
outer grasp lifts a rod and releases it over the bin's centre, and picking goes on.

Bin picking seeds 43, 78, 81 and 82 (session 11) found no inner pose in their first images
and ended ``no_valid_pose`` with every rod still in the bin.  The supervisor is run here
against test_logic's fake cell, whose inner plans find nothing for the first images."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from models.bins import bin_interior_bounds, inside_box
from models.fixtures.feeder import X_WO_feeder
from models.specs import LAYOUT
from systems.motion.gripper_driver import GripperState
from systems.motion.kinematics import fk_gripper
from systems.planner.types import BestPose, PlanStatus
from systems.supervisor.logic import CycleLogic, Targets
from systems.supervisor.records import summarize
from systems.supervisor.state import (
    EndReason,
    SupervisorConfig,
    SupervisorConfigError,
    SupervisorState,
)
from tests.supervisor.test_logic import DT, PLANNER_S, FakeCell, FakeTruth, _pose


class BinTruth(FakeTruth):
    """The part is where it was last released (KnownFakeCell sets ``where`` to G's
    position during every release): in the bin (rearranged) or the drop bin."""

    def __init__(self):
        super().__init__()
        self.where = np.array([*LAYOUT.bin_center_xy, 0.03])
        self.follow = True

    def X_WO(self, part):
        X = np.eye(4)
        X[:3, 3] = self.where
        return X


class KnownFakeCell(FakeCell):
    """FakeCell for inner grasps: opened jaws hold the part (OPEN_ON_OBJECT) while an inner
    attempt is under way; the rearrangement planner answers its own requests (a pose, or
    nothing with ``rearrange_finds=False``)."""

    def __init__(self, rearrange_finds: bool = True, **kw):
        super().__init__(**kw)
        self.rearrange_finds = rearrange_finds
        self.rearrange_req = 0
        self.rearrange_plan = BestPose(PlanStatus.NOT_REQUESTED, None, 0, 0.0, 0.0, 0.0)
        self.close = True  # inner grasps start with the jaws closed
        self.grasp_close_at = []  # (t, close, phase, kind) of every valve change

    def inputs(self, t, s, truth):
        if s.gripper_close != self.close:
            self.grasp_close_at.append((t, s.gripper_close, s.phase.value, s.cycle.kind))
        inp = super().inputs(t, s, truth)
        if s.rearrange_request != self.rearrange_req:
            self.rearrange_req = s.rearrange_request
            self.rearrange_plan = replace(_pose(), request_seq=s.rearrange_request) \
                if self.rearrange_finds else BestPose(
                    PlanStatus.NO_CANDIDATE, None, s.rearrange_request, PLANNER_S, 0.0, 0.0)
        if s.phase.value == "release" and isinstance(truth, BinTruth) and truth.follow:
            truth.where = fk_gripper(self.q)[:3, 3].copy()
        grip = inp.gripper
        if grip is GripperState.OPEN and s.cycle.grasp == "inner" \
                and s.phase.value in ("grasp", "depart", "transfer", "place"):
            grip = GripperState.OPEN_ON_OBJECT
        return replace(inp, gripper=grip, rearrange_plan=self.rearrange_plan)


def _run_known(cfg: SupervisorConfig, cell: KnownFakeCell, t_end: float = 40.0,
               n_records: int = 10**9):
    x, y = LAYOUT.drop_bin_center_xy
    logic = CycleLogic(cfg, Targets(X_WO_feeder().GetAsMatrix4(), np.array([x, y, 0.13])))
    truth = BinTruth()
    s, t, trace = SupervisorState(), 0.0, []
    while t < t_end and s.end is EndReason.RUNNING and len(s.records) < n_records:
        s = logic.step(s, cell.inputs(t, s, truth))
        trace.append((t, s.phase.value, s.cycle.kind, fk_gripper(cell.q)[:3, 3].copy(),
                      cell.q.copy()))
        t += DT
    return s, trace


KNOWN = dict(mode="known", grasp="inner", max_cycles=1, max_retries=1)


def test_without_rearrangements_no_inner_pose_ends_the_run():
    s, _ = _run_known(SupervisorConfig(**KNOWN), KnownFakeCell(no_pose_from=1))
    assert s.end is EndReason.NO_VALID_POSE and s.records == ()
    assert s.rearrange_request == 0


def test_a_rearrangement_lifts_a_part_with_an_outer_grasp_and_picking_goes_on():
    # inner plans 1 and 2 (max_retries + 1 images) find nothing; the 3rd, after the
    # rearrangement, finds the pose
    # (the fake has no inertial chain: the pick goes to the drop bin, "no_estimate")
    cell = KnownFakeCell(no_pose_from=1, no_pose_until=3)
    s, trace = _run_known(SupervisorConfig(**KNOWN, max_rearrangements=2), cell,
                          n_records=2)
    assert s.end is EndReason.RUNNING
    assert [c.kind for c in s.records] == ["rearrange", "pick"]
    rearr, pick = s.records
    assert rearr.grasp == "outer" and pick.grasp == "inner"
    assert not rearr.success and rearr.failure == "" and rearr.destination == "bin"
    assert pick.failure == "no_estimate" and pick.destination == "drop_bin"
    assert s.rearrangements == 1 and s.consecutive_failures == 1
    assert cell.rearrange_req == 1  # and plans 1-2 (none), 3 (the pick), 4 (while it went)
    assert cell.plan_req == 4
    # the outer grasp closes the jaws on the part and opens them to release it; the pick
    # after it opens them in the bore
    valve = [(close, phase) for _, close, phase, kind in cell.grasp_close_at
             if kind == "rearrange"]
    assert (True, "grasp") in valve and (False, "release") in valve
    # released over the bin's centre at rearrange_release_height, inside the bin
    t_rel = next(p.t_start for p in rearr.phases if p.name == "release")
    p_rel = next(p for t, _, _, p, _ in trace if t >= t_rel)
    cell_q = [(t, q) for t, _, _, _, q in trace]
    cfg = SupervisorConfig()
    np.testing.assert_allclose(p_rel, [*LAYOUT.bin_center_xy,
                                       LAYOUT.bin_floor_top_z + cfg.rearrange_release_height],
                               atol=1e-3)
    assert inside_box(p_rel, bin_interior_bounds())
    # then the arm goes home, out of the camera's view, where the rearrangement ends
    t_end = rearr.t_end
    q_end = next(q for t, q in cell_q if t >= t_end - 1e-9)
    np.testing.assert_allclose(q_end, SupervisorConfig().home_q, atol=1e-9)
    # no image of the pile while the part is carried over it or settling after the release
    acquires = [p for p in s.phases if p.resource == "vision" and p.name == "acquire"]
    t_app = next(p.t_start for p in rearr.phases if p.name == "approach")
    first_after = min(p.t_start for p in acquires if p.t_start > t_app)
    assert first_after >= t_rel + cfg.abort_settle_time - DT
    # the totals count the pick attempts only
    totals = summarize(list(s.records), 40.0)
    assert totals["attempts"] == 1 and totals["picks"] == 0 and totals["rearrangements"] == 1


def test_rearrangements_are_bounded_and_the_run_ends_no_valid_pose():
    cell = KnownFakeCell(no_pose_from=1)  # no inner pose ever
    s, _ = _run_known(SupervisorConfig(**KNOWN, max_rearrangements=2), cell)
    assert s.end is EndReason.NO_VALID_POSE
    assert [c.kind for c in s.records] == ["rearrange", "rearrange"]
    assert s.rearrangements == 2 and cell.rearrange_req == 2


def test_no_outer_grasp_either_after_max_retries_images_ends_the_run():
    cell = KnownFakeCell(rearrange_finds=False, no_pose_from=1)
    s, _ = _run_known(SupervisorConfig(**KNOWN, max_rearrangements=3), cell)
    assert s.end is EndReason.NO_VALID_POSE and s.records == ()
    # max_retries + 1 = 2 images each: the inner planner's, then the rearrangement's
    assert cell.plan_req == 2 and cell.rearrange_req == 2 and s.rearrangements == 0


def test_a_part_released_outside_the_bin_is_logged():
    cell = KnownFakeCell(no_pose_from=1, no_pose_until=3)
    truth_out = BinTruth()
    truth_out.where = np.array([1.0, 1.0, 0.0])  # on the floor (it fell off)
    truth_out.follow = False
    x, y = LAYOUT.drop_bin_center_xy
    logic = CycleLogic(SupervisorConfig(**KNOWN, max_rearrangements=1),
                       Targets(X_WO_feeder().GetAsMatrix4(), np.array([x, y, 0.13])))
    s, t = SupervisorState(), 0.0
    while t < 12.0 and not s.records:
        s = logic.step(s, cell.inputs(t, s, truth_out))
        t += DT
    assert s.records[0].kind == "rearrange"
    assert s.records[0].failure == "rearranged_out_of_bin"


@pytest.mark.parametrize("field,value", [("max_rearrangements", -1),
                                         ("max_rearrangements", 1.5),
                                         ("rearrange_release_height", 0.0)])
def test_bad_rearrangement_config_names_the_field(field, value):
    with pytest.raises(SupervisorConfigError, match=field):
        SupervisorConfig(**{field: value})


def test_rearrangements_are_for_inner_grasps():
    with pytest.raises(SupervisorConfigError, match="max_rearrangements"):
        SupervisorConfig(mode="unknown", grasp="outer", max_rearrangements=1)
