"""Planner faults on ``best_pose``: "the planner finds nothing" and "an unreachable pose"."""

from __future__ import annotations

import dataclasses
import enum

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import LeafSystem

from systems.faults.config import FaultConfig, FaultConfigError, FaultTypeError, schedule_rng
from systems.planner.types import BestPose, PlanStatus


class Sabotage(enum.Enum):
    NONE = "none"
    NO_CANDIDATE = "no_candidate"
    UNREACHABLE = "unreachable"


def _moved(X: RigidTransform | None, offset: np.ndarray) -> RigidTransform | None:
    return None if X is None else RigidTransform(X.rotation(), X.translation() + offset)


def sabotage_pose(best: BestPose, kind: Sabotage, offset_W: np.ndarray) -> BestPose:
    """``best`` turned into NO_CANDIDATE, or its pose moved by ``offset_W`` [m] (out of the
    arm's reach); a BestPose that is not FOUND passes unchanged."""
    if not isinstance(best, BestPose):
        raise FaultTypeError(f"best_pose must be a BestPose, got {type(best).__name__}")
    if kind is Sabotage.NONE or best.status is not PlanStatus.FOUND or best.pose is None:
        return best
    if kind is Sabotage.NO_CANDIDATE:
        return dataclasses.replace(best, status=PlanStatus.NO_CANDIDATE, pose=None,
                                   message="fault injected: planner found nothing")
    pose = dataclasses.replace(best.pose, X_WG=_moved(best.pose.X_WG, offset_W),
                               X_WG_grasp=_moved(best.pose.X_WG_grasp, offset_W))
    return dataclasses.replace(best, pose=pose,
                               message="fault injected: pose moved out of reach")


class PlanSabotage(LeafSystem):
    """Sabotages a seeded choice of the planner's answers (one decision per request).

    .. pydrake_system::

        name: PlanSabotage
        input_ports:
        - best_pose
        output_ports:
        - best_pose
        - sabotage

    ``sabotage`` (1-vector) is 0 (none), 1 (no candidate) or 2 (unreachable) for the
    request the current ``best_pose`` answers.

    Args:
        no_candidate_rate: probability per request of NO_CANDIDATE [-].
        unreachable_rate: probability per request that the pose moves out of reach [-].
        offset_W: the unreachable displacement, in W [m] (3-vector).
        random_seed: seeds the schedule (request k is decided by (seed, k) alone).
    """

    def __init__(self, no_candidate_rate: float, unreachable_rate: float,
                 offset_W=(2.0, 0.0, 0.0), random_seed: int = 0):
        super().__init__()
        for name, r in (("no_candidate", no_candidate_rate), ("unreachable", unreachable_rate)):
            if not isinstance(r, int | float) or not 0 <= r <= 1:
                raise FaultConfigError(f"{name} rate must be a probability in [0, 1], got {r!r}")
        if no_candidate_rate + unreachable_rate > 1:
            raise FaultConfigError("no_candidate + unreachable rates must sum to <= 1, got "
                                   f"{no_candidate_rate + unreachable_rate}")
        offset = np.asarray(offset_W, dtype=float)
        if offset.shape != (3,) or not np.all(np.isfinite(offset)):
            raise FaultConfigError(f"offset_W must be a finite 3-vector [m], got {offset_W!r}")
        self._p_none, self._p_far = float(no_candidate_rate), float(unreachable_rate)
        self._offset, self._seed = offset, int(random_seed)
        model = AbstractValue.Make(BestPose(PlanStatus.NOT_REQUESTED, None, 0, 0.0, 0.0, 0.0))
        self.best_pose_input = self.DeclareAbstractInputPort("best_pose", model)
        self.best_pose_output = self.DeclareAbstractOutputPort(
            "best_pose", lambda: model.Clone(), self._calc)
        self.sabotage_output = self.DeclareVectorOutputPort("sabotage", 1, self._calc_kind)

    def decide(self, request_seq: int) -> Sabotage:
        """The sabotage of request ``request_seq`` (request 0 = none yet, never sabotaged)."""
        if request_seq <= 0:
            return Sabotage.NONE
        u = schedule_rng(self._seed, "plan", request_seq).random()
        if u < self._p_none:
            return Sabotage.NO_CANDIDATE
        if u < self._p_none + self._p_far:
            return Sabotage.UNREACHABLE
        return Sabotage.NONE

    def _kind(self, context) -> Sabotage:
        best = self.best_pose_input.Eval(context)
        if best.status is not PlanStatus.FOUND:
            return Sabotage.NONE
        return self.decide(best.request_seq)

    def _calc(self, context, output):
        best = self.best_pose_input.Eval(context)
        output.set_value(sabotage_pose(best, self._kind(context), self._offset))

    def _calc_kind(self, context, output):
        output.SetAtIndex(0, float(list(Sabotage).index(self._kind(context))))


def plan_sabotage_from_config(config: FaultConfig) -> PlanSabotage | None:
    p_none, p_far = config.rate("no_candidate"), config.rate("unreachable")
    if not (config.enabled("no_candidate") or config.enabled("unreachable")):
        return None
    return PlanSabotage(p_none, p_far, (config.unreachable_offset, 0.0, 0.0),
                        config.random_seed)
