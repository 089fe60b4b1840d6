"""GripperPosePlanner: the LeafSystem adapter of Algorithm 1 (``systems.planner.core.plan``)."""

from __future__ import annotations

import time

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import EventStatus, LeafSystem
from pydrake.systems.sensors import ImageDepth32F

from models.specs import GRIPPER, GripperSpec
from systems.planner.core import plan
from systems.planner.roi import kinect_X_WC
from systems.planner.types import (
    BestPose,
    CameraIntrinsics,
    PlanDebug,
    PlannerParams,
    PlannerTypeError,
    PlanResult,
    PlanStatus,
)

PLANNERS = ("matched-filter", "antipodal")  # the cell's planners (CellOptions.planner)

_EMPTY_DEBUG = PlanDebug(np.zeros((0, 0), np.float32), (0, 0), 1, np.zeros((0, 0), np.float32),
                         float("nan"), (0, 0, 0, 0))


class RequestDrivenPlanner(LeafSystem):
    """The ports, the request-driven events and the latched result shared by the cell's
    gripper-pose planners (``GripperPosePlanner``, ``AntipodalPlanner``): a subclass
    implements ``_compute(image, X_WC, seq) -> PlanResult``; the supervisor cannot tell them
    apart (same ports, same ``BestPose`` output, measured processing time)."""

    def __init__(self, intrinsics: CameraIntrinsics, X_WC: RigidTransform | None) -> None:
        super().__init__()
        if not isinstance(intrinsics, CameraIntrinsics):
            raise PlannerTypeError(f"intrinsics must be a CameraIntrinsics, "
                                   f"got {type(intrinsics).__name__}")
        if X_WC is not None and not isinstance(X_WC, RigidTransform):
            raise PlannerTypeError(f"X_WC must be a RigidTransform, got {type(X_WC).__name__}")
        self._intrinsics = intrinsics
        self._X_WC_default = kinect_X_WC() if X_WC is None else X_WC
        self._depth_port = self.DeclareAbstractInputPort(
            "depth_image", AbstractValue.Make(ImageDepth32F(intrinsics.width, intrinsics.height)))
        self._X_WC_port = self.DeclareAbstractInputPort(
            "X_WC", AbstractValue.Make(RigidTransform()))
        self._request_port = self.DeclareVectorInputPort("request", 1)
        self._result_index = self.DeclareAbstractState(
            AbstractValue.Make(PlanResult(PlanStatus.NOT_REQUESTED, message="no request yet")))
        self._seq_index = self.DeclareDiscreteState(1)  # last request answered
        self.DeclarePerStepUnrestrictedUpdateEvent(self._on_step)
        self.DeclareForcedUnrestrictedUpdateEvent(self._on_forced)
        state = {self.abstract_state_ticket(self._result_index)}
        self._best_port = self.DeclareAbstractOutputPort(
            "best_pose", lambda: AbstractValue.Make(BestPose.from_result(
                PlanResult(PlanStatus.NOT_REQUESTED))), self._calc_best, state)
        self._hypotheses_port = self.DeclareAbstractOutputPort(
            "hypotheses", lambda: AbstractValue.Make([]), self._calc_hypotheses, state)
        self._debug_port = self.DeclareAbstractOutputPort(
            "debug", lambda: AbstractValue.Make(_EMPTY_DEBUG), self._calc_debug, state)


    def _compute(self, image, X_WC: RigidTransform, seq: int) -> PlanResult:
        """One plan on ``image`` for request ``seq``; may raise (reported as INVALID_INPUT)."""
        raise NotImplementedError

    # Port accessors.
    def get_depth_image_input_port(self):
        return self._depth_port

    def get_X_WC_input_port(self):
        return self._X_WC_port

    def get_request_input_port(self):
        return self._request_port

    def get_best_pose_output_port(self):
        return self._best_port

    def get_hypotheses_output_port(self):
        return self._hypotheses_port

    def get_debug_output_port(self):
        return self._debug_port

    def latest_result(self, context) -> PlanResult:
        """The latched PlanResult (ranked poses, hypotheses, timing)."""
        return context.get_abstract_state(self._result_index).get_value()

    # Events.
    def _on_step(self, context, state):
        if not self._request_port.HasValue(context):
            return EventStatus.DidNothing()
        seq = self._request_port.Eval(context)[0]
        last = context.get_discrete_state(self._seq_index).get_value()[0]
        if not np.isfinite(seq) or seq <= last:
            return EventStatus.DidNothing()
        self._plan_into(context, state, int(seq))
        return EventStatus.Succeeded()

    def _on_forced(self, context, state):
        last = int(context.get_discrete_state(self._seq_index).get_value()[0])
        seq = last + 1
        if self._request_port.HasValue(context):
            requested = self._request_port.Eval(context)[0]
            if np.isfinite(requested) and requested > last:
                seq = int(requested)
        self._plan_into(context, state, seq)
        return EventStatus.Succeeded()

    def _plan_into(self, context, state, seq: int) -> None:
        t0 = time.perf_counter()
        try:
            X_WC = (self._X_WC_port.Eval(context) if self._X_WC_port.HasValue(context)
                    else self._X_WC_default)
            image = self._depth_port.Eval(context)
            result = self._compute(image, X_WC, seq)
        except Exception as error:  # a bad input must not escape the simulation step
            result = PlanResult(PlanStatus.INVALID_INPUT, message=f"{type(error).__name__}: "
                                f"{error}", total_s=time.perf_counter() - t0)
        result.request_seq = seq
        state.get_mutable_abstract_state(self._result_index).set_value(result)
        state.get_mutable_discrete_state(self._seq_index).SetAtIndex(0, float(seq))

    # Outputs.
    def _calc_best(self, context, output):
        output.set_value(BestPose.from_result(self.latest_result(context)))

    def _calc_hypotheses(self, context, output):
        output.set_value(list(self.latest_result(context).hypotheses))

    def _calc_debug(self, context, output):
        debug = self.latest_result(context).debug
        output.set_value(_EMPTY_DEBUG if debug is None else debug)


class GripperPosePlanner(RequestDrivenPlanner):
    """Plans a gripper pose {x, y, z, Phi} and d_a from a depth image, on request.

    .. pydrake_system::

        name: GripperPosePlanner
        input_ports:
        - depth_image
        - X_WC
        - request
        output_ports:
        - best_pose
        - hypotheses
        - debug

    Ports:
      * ``depth_image`` (AbstractValue ImageDepth32F): depth [m], NaN = no data.
      * ``X_WC`` (AbstractValue RigidTransform): camera pose; if unconnected, the
        constructor's ``X_WC`` (default: the cell's Kinect per ``models.specs.LAYOUT``).
      * ``request`` (vector, size 1): a sequence number.  When it exceeds the last one
        answered, the planner plans once, at the start of the next simulation step
        (per-step unrestricted update that reads only this port otherwise), and latches
        the result in its abstract state.  The depth image is read only then, so the
        rendering chain and Algorithm 1 run on demand, never every step.  Unconnected:
        plans only on forced events (``ExecuteForcedEvents``).
      * ``best_pose`` (AbstractValue BestPose): status, the best GraspPose, the request
        sequence number it answers and the measured processing time [s].
      * ``hypotheses`` (AbstractValue list[Hypothesis]): every evaluated extremum of C
        with its verdict; the ranked valid poses are in ``latest_result(context).poses``.
      * ``debug`` (AbstractValue PlanDebug): C, the kernel, the patches (empty arrays when
        there is no plan yet or ``keep_debug`` is False).
    Outputs are read from the latched state: evaluating them costs nothing.

    Args:
      intrinsics: the depth camera's intrinsics [px].
      gripper: the gripper geometry (jaw and palm boxes, opening range, epsilon_p).
      params: planner parameters (mode outer/inner, roi, ...).
      X_WC: camera pose used when the ``X_WC`` port is unconnected.
      keep_debug: keep C and the patches for the ``debug`` output.
    """

    def __init__(self, intrinsics: CameraIntrinsics, gripper: GripperSpec = GRIPPER,
                 params: PlannerParams | None = None, X_WC: RigidTransform | None = None,
                 keep_debug: bool = True) -> None:
        if not isinstance(gripper, GripperSpec):
            raise PlannerTypeError(f"gripper must be a GripperSpec, got {type(gripper).__name__}")
        params = PlannerParams() if params is None else params
        if not isinstance(params, PlannerParams):
            raise PlannerTypeError(f"params must be a PlannerParams, got {type(params).__name__}")
        super().__init__(intrinsics, X_WC)
        self._gripper = gripper
        self._params = PlannerParams(**{**params.__dict__, "keep_debug": bool(keep_debug)})

    def _compute(self, image, X_WC: RigidTransform, seq: int) -> PlanResult:
        return plan(image, self._intrinsics, X_WC, self._gripper, self._params)
