"""CellSupervisor: the cycle of paper Fig. 6 as a LeafSystem (adapter over ``logic``)."""

from __future__ import annotations

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialForce
from pydrake.systems.framework import BasicVector, LeafSystem

from models.specs import LAYOUT, RX60
from systems.inertial.pose import PoseResult, PoseStatus
from systems.motion.gripper_driver import GripperState
from systems.motion.otg_core import JointTarget, OtgState
from systems.planner.types import BestPose, PlanResult, PlanStatus
from systems.supervisor.logic import CycleLogic, SupervisorInputs, Targets
from systems.supervisor.state import (
    EndReason,
    EstimateInfo,
    GraspPlan,
    Phase,
    SupervisorConfig,
    SupervisorState,
)
from systems.supervisor.truth import PlantTruth, arm_in_view


def estimator_mode(s: SupervisorState) -> float:
    """The InertialParameterEstimator's mode (its EstimatorMode values)."""
    if s.estimation_active:
        return 2.0
    # the gripper is empty: calibrate the sensor offsets (the estimator uses the samples at
    # which the arm is still: at home, between the approach's moves)
    if s.phase in (Phase.START, Phase.CALIBRATE, Phase.WAIT_PLAN, Phase.STANDBY,
                   Phase.APPROACH):
        return 1.0
    return 0.0


def with_estimated_pitch(result, p_OC: np.ndarray | None = None) -> np.ndarray:
    """InertialPose's chosen X_GO (4x4) with the long axis pitched as the estimate says.

    For inner grasps InertialPose levels the chosen pose (hole axis along z_G) and refines
    its angle about z_G; a rod grasped where it lay tilted on others stays tilted in the
    jaws, and placing it level would drop its far end onto the feeder first.  The long
    axis's elevation out of the G x-y plane is taken from the unlevelled hypothesis (the
    axis of the smallest principal moment, well determined); the angle about z_G and the
    COM (``p_OC``: the COM in O; None keeps the origin) from the chosen pose.
    ``canonical_X_GO`` then levels the rod about that axis."""
    X = result.X_GO.GetAsMatrix4()
    hyps = result.hypotheses_X_GO
    if getattr(result, "tilt_fitted", False):  # the model fit's own tilt (with the depth)
        return X
    if not hyps or not 0 <= result.chosen < len(hyps):
        return X
    u_raw = hyps[result.chosen].rotation().matrix()[:, 0]
    x = X[:3, 0]
    horiz = np.hypot(x[0], x[1])
    if horiz < 1e-9:
        return X
    sign = 1.0 if u_raw[:2] @ x[:2] >= 0.0 else -1.0
    el = math.asin(float(np.clip(sign * u_raw[2], -1.0, 1.0)))
    u = np.array([x[0] / horiz * math.cos(el), x[1] / horiz * math.cos(el), math.sin(el)])
    # rotate X about the axis perpendicular to x and u, about the COM
    axis = np.cross(x / np.linalg.norm(x), u)
    s, c = np.linalg.norm(axis), float(np.clip(x @ u / np.linalg.norm(x), -1.0, 1.0))
    if s < 1e-12:
        return X
    k = axis / s
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    Rk = np.eye(3) + s * K + (1.0 - c) * K @ K
    out = X.copy()
    out[:3, :3] = Rk @ X[:3, :3]
    if p_OC is not None:
        p_OC = np.asarray(p_OC, dtype=float)
        out[:3, 3] = X[:3, 3] + X[:3, :3] @ p_OC - out[:3, :3] @ p_OC
    return out


class CellSupervisor(LeafSystem):
    """Sequences vision, motion, grasping, estimation and placing (paper Fig. 6).

    .. pydrake_system::

        name: CellSupervisor
        input_ports:
        - q_desired
        - otg_status
        - gripper_state
        - kinect_sequence
        - best_pose
        - rearrange_pose
        - estimate
        - pose_result
        - reaction_forces
        - body_poses
        output_ports:
        - otg_target
        - gripper_command
        - kinect_acquire
        - planner_request
        - rearrange_request
        - estimation_enable
        - estimation_reset
        - estimator_mode
        - status
        - done
        - grasp_plan

    Inputs: ``q_desired`` (6, rad) of the OtgController; ``otg_status`` (OtgState);
    ``gripper_state`` (GripperState); ``kinect_sequence`` (1: completed acquisitions);
    ``best_pose`` (planner BestPose); ``rearrange_pose`` (optional: the BestPose of the
    outer-grasp planner of rearrangements, ``SupervisorConfig.max_rearrangements``);
    ``estimate`` (EstimateInfo, optional: unconnected
    means no estimate); ``pose_result`` (PoseResult, optional: InertialPose's chosen
    pose X_GO, evaluated only when the supervisor places); ``reaction_forces`` (the
    plant's list of SpatialForce; the F/T weld's entry is the wrench on the tool at S,
    in S); ``body_poses`` (the plant's list of RigidTransform: ground truth for the log
    only, never for control).
    Outputs: ``otg_target`` (JointTarget); ``gripper_command`` (1: 1 = close);
    ``kinect_acquire``, ``planner_request`` and ``rearrange_request`` (1: request
    sequence numbers; the last for the rearrangement planner);
    ``estimation_enable`` (1) and ``estimation_reset`` (1: a change resets the estimator);
    ``estimator_mode`` (1: 0 idle, 1 calibrate the F/T and IMU offsets with the empty
    gripper during the approach, 2 estimate during the transfer);
    ``status`` (SupervisorState with the log); ``done`` (1: 1.0 when the run has ended);
    ``grasp_plan`` (GraspPlan: the planned X_WG at the grasp and a counter of approach
    starts, for the depth-image clue of ``GraspClue``).

    Args:
        config: the cycle's parameters.
        truth: ground-truth adapter over the plant's body poses (see ``PlantTruth``).
        ft_joint_index: index of the F/T weld joint in the reaction-force list.
        excitation: ExcitationParams of the estimation trajectory (known mode).
        period: update period [s] (the 2 ms control cycle).
        targets: where parts go (None: the feeder and the drop bin of the layout).
        primitive_config: the motion primitives' PrimitiveConfig (None: its defaults).
    """

    def __init__(self, config: SupervisorConfig, truth: PlantTruth, ft_joint_index: int,
                 excitation=None, period: float = 0.002,
                 targets: Targets | None = None, primitive_config=None):
        super().__init__()
        from models.fixtures.feeder import X_WO_feeder

        if targets is None:
            x, y = LAYOUT.drop_bin_center_xy
            from models.parts import PART_LIBRARY

            targets = Targets(X_WO_feeder().GetAsMatrix4(),
                              np.array([x, y, LAYOUT.bin_floor_top_z + config.drop_height]),
                              p_OC=np.asarray(PART_LIBRARY["piston_rod"].p_OBcm, dtype=float))
        self._logic = CycleLogic(config, targets, excitation, primitive_config)
        self._truth = truth
        self._ft_index = int(ft_joint_index)
        q0 = np.asarray(config.home_q, dtype=float)
        init = SupervisorState(target=JointTarget.position(q0, -1))
        self._state = self.DeclareAbstractState(AbstractValue.Make(init))
        self.q_port = self.DeclareVectorInputPort("q_desired", RX60.n_joints)
        self.otg_port = self.DeclareAbstractInputPort("otg_status",
                                                      AbstractValue.Make(OtgState.hold(q0)))
        self.gripper_port = self.DeclareAbstractInputPort(
            "gripper_state", AbstractValue.Make(GripperState.OPEN))
        self.kinect_port = self.DeclareVectorInputPort("kinect_sequence", 1)
        self.plan_port = self.DeclareAbstractInputPort(
            "best_pose", AbstractValue.Make(BestPose.from_result(
                PlanResult(PlanStatus.NOT_REQUESTED))))
        self.rearrange_plan_port = self.DeclareAbstractInputPort(
            "rearrange_pose", AbstractValue.Make(BestPose.from_result(
                PlanResult(PlanStatus.NOT_REQUESTED))))
        self.estimate_port = self.DeclareAbstractInputPort(
            "estimate", AbstractValue.Make(EstimateInfo()))
        self.pose_port = self.DeclareAbstractInputPort(
            "pose_result", AbstractValue.Make(PoseResult(
                PoseStatus.INVALID_INPUT, RigidTransform(), (), np.full(4, np.inf), -1, 0.0)))
        self.forces_port = self.DeclareAbstractInputPort(
            "reaction_forces", AbstractValue.Make([SpatialForce()]))
        self.poses_port = self.DeclareAbstractInputPort(
            "body_poses", AbstractValue.Make([RigidTransform()]))
        st = {self.abstract_state_ticket(self._state)}
        self.target_port = self.DeclareAbstractOutputPort(
            "otg_target", lambda: AbstractValue.Make(init.target), self._calc_target, st)
        self.gripper_command_port = self._vec("gripper_command",
                                              lambda s: float(s.gripper_close), st)
        self.acquire_port = self._vec("kinect_acquire", lambda s: float(s.acquire_request), st)
        self.request_port = self._vec("planner_request", lambda s: float(s.plan_request), st)
        self.rearrange_request_port = self._vec("rearrange_request",
                                                lambda s: float(s.rearrange_request), st)
        self.enable_port = self._vec("estimation_enable",
                                     lambda s: float(s.estimation_active), st)
        self.reset_port = self._vec("estimation_reset", lambda s: float(s.estimation_reset), st)
        self.estimator_mode_port = self._vec("estimator_mode", estimator_mode, st)
        self.jaw_insertion_port = self._vec("jaw_insertion", lambda s: s.jaw_insertion, st)
        self.done_port = self._vec("done", lambda s: float(s.end is not EndReason.RUNNING), st)
        self.status_port = self.DeclareAbstractOutputPort(
            "status", lambda: AbstractValue.Make(init), self._calc_status, st)
        self.grasp_plan_port = self.DeclareAbstractOutputPort(
            "grasp_plan", lambda: AbstractValue.Make(GraspPlan()), self._calc_grasp_plan, st)
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self._update)

    def _vec(self, name, fn, tickets):
        def calc(context, output: BasicVector):
            output.SetAtIndex(0, fn(context.get_abstract_state(self._state).get_value()))

        return self.DeclareVectorOutputPort(name, 1, calc, tickets)

    def _calc_target(self, context, output):
        output.set_value(context.get_abstract_state(self._state).get_value().target)

    def _calc_status(self, context, output):
        output.set_value(context.get_abstract_state(self._state).get_value())

    def get_state(self, context) -> SupervisorState:
        return context.get_abstract_state(self._state).get_value()

    def _chosen_pose(self, context) -> np.ndarray | None:
        if not self.pose_port.HasValue(context):
            return None
        result = self.pose_port.Eval(context)
        if result.status is PoseStatus.INVALID_INPUT:
            return None
        return with_estimated_pitch(result, self._logic.targets.p_OC)

    def _pose_status(self, context) -> str:
        return self.pose_port.Eval(context).status.name if self.pose_port.HasValue(context) \
            else ""

    def _pose_chi2(self, context) -> float:
        return float(self.pose_port.Eval(context).fit_chi2) if self.pose_port.HasValue(context) \
            else float("nan")

    def _calc_grasp_plan(self, context, output):
        output.set_value(context.get_abstract_state(self._state).get_value().grasp_plan)

    def _update(self, context, state):
        s = context.get_abstract_state(self._state).get_value()
        if s.end is not EndReason.RUNNING:
            return
        q = np.asarray(self.q_port.Eval(context), dtype=float)
        forces = self.forces_port.Eval(context)
        has_ft = len(forces) > self._ft_index
        f_S = np.asarray(forces[self._ft_index].translational()) if has_ft else np.zeros(3)
        tau_S = np.asarray(forces[self._ft_index].rotational()) if has_ft else None
        # the logic reads the estimate only in the transfer (the inertial chain's J_KL and
        # status cost ~0.1 ms an evaluation at 500 Hz)
        estimate = (self.estimate_port.Eval(context) if s.phase is Phase.TRANSFER
                    and self.estimate_port.HasValue(context) else EstimateInfo())
        self._truth.bind(lambda: self.poses_port.Eval(context))
        inputs = SupervisorInputs(
            t=context.get_time(), q=q, otg=self.otg_port.Eval(context),
            gripper=self.gripper_port.Eval(context),
            kinect_seq=int(self.kinect_port.Eval(context)[0]),
            plan=self.plan_port.Eval(context), estimate=estimate, f_S=f_S,
            arm_in_view=lambda: arm_in_view(q), truth=self._truth,
            X_GO=lambda: self._chosen_pose(context),
            pose_status=lambda: self._pose_status(context),
            pose_chi2=lambda: self._pose_chi2(context), tau_S=tau_S,
            rearrange_plan=self.rearrange_plan_port.Eval(context)
            if s.rearrange and self.rearrange_plan_port.HasValue(context) else None)
        state.get_mutable_abstract_state(self._state).set_value(self._logic.step(s, inputs))
