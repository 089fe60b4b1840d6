"""The cycle of paper Fig. 6 as a pure step function: ``step(state, inputs) -> state``.

Two lanes run side by side.  Vision: an acquisition of n frames starts as soon as no gripper
pose is pending and the arm is out of the camera's view of the bin; the plan is requested
when the frames are in and becomes available only after the planner's measured processing
time has passed in simulated time; a plan that found no pose while the arm is still away
is dropped and the next image taken at once.  Robot: approach -> grasp -> depart -> transfer
(the estimation trajectory in known mode, cut off by the SKLD switch) -> place -> release ->
retreat, then the next pose if it is ready; every moment it waits is dead time.  Failed
grasps (collision on approach, nothing between the jaws, slip on depart or transfer) are
detected from the gripper and F/T signals, logged, and retried at once with a new pose.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Protocol

import numpy as np

from models.bins import INSIDE_MARGIN, bin_interior_bounds, drop_bin_interior_bounds, inside_box
from models.specs import GRIPPER, LAYOUT
from systems.motion import primitives as prim
from systems.motion.gripper_driver import GripperState
from systems.motion.ik import UnreachablePoseError
from systems.motion.kinematics import fk_gripper, fk_sensor
from systems.motion.otg_core import JointTarget, OtgState
from systems.motion.path import JointPathError
from systems.planner.types import PlanStatus
from systems.supervisor.records import CycleRecord, PhaseRecord
from systems.supervisor.state import (
    EndReason,
    EstimateInfo,
    GraspPlan,
    Phase,
    Step,
    SupervisorConfig,
    SupervisorState,
    VisionPhase,
)
from systems.supervisor.truth import arm_in_view, arm_occludes_markers, carried_parts, held_part

SETTLED = (GripperState.OPEN, GripperState.CLOSED_EMPTY, GripperState.CLOSED_ON_OBJECT,
           GripperState.OPEN_ON_OBJECT)
# The jaws have run to the end of their stroke: nothing is between them any more.  (While
# they are moving, e.g. under inertial loads, the driver says opening/closing: not a slip.)
EMPTY = (GripperState.OPEN, GripperState.CLOSED_EMPTY)
JKL_LOG_PERIOD = 0.01  # [s]
LIFT_LINE_TOL = 0.005  # deviation of G allowed while lifting straight up [m]
# The drop over the drop bin puts the held part's centre of mass (from the F/T: the wrench
# after the depart less the one at the pre-grasp pose, same orientation) over the bin's
# centre, G moved by at most DROP_SHIFT_MAX; a load change below DROP_MIN_LOAD is noise.
DROP_SHIFT_MAX = 0.09  # [m]
DROP_MIN_LOAD = 0.1  # [N]
# A part whose centre of mass (the same F/T estimate) lies this far from G is held near
# its end: it pivots in the jaws and slips when the transfer brakes (unknown-objects
# campaign: a piston rod held 96 mm from its big bore, 0.3 N m on the pads, slipped as the
# transfer decelerated over the drop bin).  Its transfer runs at PIVOT_TRANSFER_SCALE of
# the transfer's limits: on the 35 piston-rod piles of the unknown-objects campaign such
# grasps slipped in 7 of 41 transfers at 0.5, in 4 of 43 at 0.25 (two of them two rods
# lifted together), the carried ones' cycles 3.86 -> 4.65 s median (results/session13).
PIVOT_OFFSET = 0.04  # (assumed) [m]
PIVOT_TRANSFER_SCALE = 0.25  # (assumed) [-]
# The next image is taken only when nothing the robot does before using it can change the
# pile: while it waits, or once the part is out of the bin (paper Fig. 6); after a
# failed attempt once the released part had time to settle (SupervisorConfig).
ACQUIRE_PHASES = (Phase.START, Phase.CALIBRATE, Phase.WAIT_PLAN, Phase.STANDBY,
                  Phase.TRANSFER, Phase.PLACE, Phase.RELEASE, Phase.RETREAT)
# The standby pose (SupervisorConfig.standby): on the joint line from home_q to the IK of a
# gripper pointing down over the bin's centre STANDBY_HEIGHT above its floor (a pre-grasp
# height), STANDBY_BACKOFF of that line before the first configuration in the view.
STANDBY_HEIGHT = 0.24  # [m]
STANDBY_BACKOFF = 0.05  # [-]
STANDBY_TOL = 1e-3  # the arm is at the standby pose when every joint is this close [rad]


class Truth(Protocol):
    """Ground truth from the simulation, used for logging only, never for control."""

    def part_in_gripper(self) -> str: ...
    def part_positions(self) -> dict[str, np.ndarray]: ...
    def parts_in_bin(self) -> int: ...
    def X_GO(self, part: str) -> np.ndarray: ...
    def X_WO(self, part: str) -> np.ndarray: ...


@dataclass
class SupervisorInputs:
    t: float  # [s]
    q: np.ndarray  # OTG desired joint positions [rad]
    otg: OtgState
    gripper: GripperState
    kinect_seq: int
    plan: object  # planner BestPose
    estimate: EstimateInfo
    f_S: np.ndarray  # F/T force on the tool, in S [N]
    arm_in_view: Callable[[], bool]  # evaluated only when the vision lane needs it
    truth: Truth
    # InertialPose's chosen X_GO (4x4) or None: evaluated only when the supervisor places
    # (the hypotheses and their disambiguation cost milliseconds: not at 500 Hz)
    X_GO: Callable[[], np.ndarray | None] = lambda: None
    # the status name of that pose (PoseStatus), for the log
    pose_status: Callable[[], str] = lambda: ""
    # that pose's model-fit chi^2 (PoseResult.fit_chi2; NaN: no fit), for the switch's gate
    pose_chi2: Callable[[], float] = lambda: math.nan
    tau_S: np.ndarray | None = None  # F/T torque on the tool about So, in S [N m]
    # the rearrangement planner's BestPose (outer grasps; SupervisorConfig.max_rearrangements)
    rearrange_plan: object = None


@dataclass(frozen=True)
class Targets:
    """Where parts go (world poses as 4x4 arrays)."""

    X_WO_feeder: np.ndarray  # the rod's defined pose in the feeder
    p_W_drop: np.ndarray  # release point of G above the drop bin
    p_OC: np.ndarray | None = None  # the known part's COM in its frame O (None: origin kept)


def canonical_X_GO(X_GO: np.ndarray, p_OC: np.ndarray | None = None,
                   keep_roll: bool = False) -> np.ndarray:
    """The rod's pose in the gripper as placed: its long axis as estimated, its bore axis
    as close to the approach axis as that allows.

    The gripper looks down (z_G = world -z) and the rod lies flat in the feeder (z_O =
    world +z), so a rod held flat has R_GO = RotZ(yaw) RotX(pi).  A rod grasped where it
    lay tilted on others stays tilted in the jaws: its long axis x_O (the axis of the
    smallest principal moment, well separated from the other two) is kept in full, pitch
    included, so the place pose levels it.  The roll about the long axis is not: the other
    two moments are within 7 % of each other (the bore axis is poorly observable), and the
    piston rod is symmetric under a half turn about x_O, so z_O is taken perpendicular to
    x_O and closest to -z_G.  With ``keep_roll`` the roll is kept: z_O is the estimate's own
    (or its half-turn twin's, whichever is closer to -z_G), made perpendicular to x_O; the
    place uses it, as the cell's X_GO carries a roll only where the model fit estimated the
    rod's tilt about the jaw axis (``PoseResult.tilt_fitted``; ``with_estimated_pitch``
    levels the others).  A rod held with its long axis near the jaw axis x_G and tilted
    about it is rolled about x_O: levelled only in pitch it went down rolled 29 deg, landed
    on one edge of its ring and was left wedged 5.6 mm off its seat (B5, seed 34).  With
    ``p_OC`` (the COM in O) the estimated COM is kept where it was; otherwise the origin.
    """
    X = np.array(X_GO, dtype=float)
    x = X[:3, 0] / np.linalg.norm(X[:3, 0])
    z = np.array([0.0, 0.0, -1.0])
    if keep_roll:
        z_est = X[:3, 2] / np.linalg.norm(X[:3, 2])
        z = z_est if z_est[2] <= 0.0 else -z_est
    z = z - (z @ x) * x
    if np.linalg.norm(z) < 1e-6:  # long axis along the approach axis: not a flat part
        z = np.cross(x, [0.0, 1.0, 0.0])
    z /= np.linalg.norm(z)
    R = np.column_stack([x, np.cross(z, x), z])
    if p_OC is not None:
        p_GC = X[:3, 3] + X[:3, :3] @ np.asarray(p_OC, dtype=float)
        X[:3, 3] = p_GC - R @ np.asarray(p_OC, dtype=float)
    X[:3, :3] = R
    return X


def _load_force(wrench_ref: np.ndarray, inp: SupervisorInputs) -> np.ndarray:
    """The F/T force now less ``wrench_ref``'s (the empty tool at the pre-grasp pose), in S
    [N]: statically the weight of what hangs from the jaws."""
    return np.asarray(inp.f_S, dtype=float) - wrench_ref[:3]


def drop_shift_from_wrench(wrench_ref: np.ndarray | None, inp: SupervisorInputs,
                           clip: bool = True):
    """The held part's centre of mass relative to G, horizontal, in W [m] (2,), from the
    F/T wrench now (arm at rest after the depart) less ``wrench_ref`` (6: force, torque in
    S, at rest at the pre-grasp pose: the same orientation, the empty tool).  Statically
    the sensor carries the part's weight: dF = -m g and dtau = p_SC x dF, so the COM's
    offset perpendicular to dF is p = (dF x dtau) / |dF|^2.  None without a reference, a
    torque reading or a load above DROP_MIN_LOAD; clipped to DROP_SHIFT_MAX (``clip``)."""
    if wrench_ref is None or inp.tau_S is None:
        return None
    dF = _load_force(wrench_ref, inp)
    dtau = np.asarray(inp.tau_S, dtype=float) - wrench_ref[3:]
    n2 = float(dF @ dF)
    if n2 < DROP_MIN_LOAD**2:
        return None
    X_WS = fk_sensor(inp.q)
    p_W = X_WS[:3, :3] @ (np.cross(dF, dtau) / n2) + X_WS[:3, 3] - fk_gripper(inp.q)[:3, 3]
    shift = p_W[:2]
    norm = float(np.linalg.norm(shift))
    return shift if norm <= DROP_SHIFT_MAX or not clip else shift * (DROP_SHIFT_MAX / norm)


GRAVITY = 9.81  # [m/s^2] (the plant's default gravity)


def held_load(wrench_ref: np.ndarray | None, inp: SupervisorInputs):
    """What hangs from the jaws now (arm at rest after the depart), from the F/T load less
    ``wrench_ref`` (the empty tool at the pre-grasp pose): its mass |dF| / g [kg] and its
    centre of mass's horizontal offset from G [m] (``drop_shift_from_wrench`` unclipped).
    (nan, nan) without a reference or a torque reading; (mass, nan) below DROP_MIN_LOAD."""
    if wrench_ref is None or inp.tau_S is None:
        return math.nan, math.nan
    mass = float(np.linalg.norm(_load_force(wrench_ref, inp))) / GRAVITY
    shift = drop_shift_from_wrench(wrench_ref, inp, clip=False)
    return mass, math.nan if shift is None else float(np.linalg.norm(shift))


def load_tilt(wrench_ref: np.ndarray | None, inp: SupervisorInputs) -> float:
    """The angle between the F/T load less ``wrench_ref`` and the vertical, in W [deg]: 0
    for a part hanging freely from the jaws at rest (the sensor carries its weight only);
    a part still propped on or hooked to the pile pulls sideways.  nan without a
    reference or below DROP_MIN_LOAD."""
    if wrench_ref is None:
        return math.nan
    dF = _load_force(wrench_ref, inp)
    n = float(np.linalg.norm(dF))
    if n < DROP_MIN_LOAD:
        return math.nan
    dF_W = fk_sensor(inp.q)[:3, :3] @ dF
    return math.degrees(math.acos(max(-1.0, min(1.0, float(dF_W[2]) / n))))


def lifted_more_than(wrench_ref: np.ndarray | None, inp: SupervisorInputs,
                     mass: float | None, margin: float) -> bool:
    """Whether the F/T load now (arm at rest after the depart) less ``wrench_ref`` (the
    empty tool at the pre-grasp pose) weighs more than ``mass`` [kg] by more than the
    relative ``margin``: statically |dF| = m g of what hangs from the jaws.  False without
    a reference or a mass."""
    if wrench_ref is None or mass is None:
        return False
    return float(np.linalg.norm(_load_force(wrench_ref, inp))) > (1.0 + margin) * mass * GRAVITY


def standby_pose(home_q, view_margin: float) -> np.ndarray:
    """The standby configuration (see STANDBY_HEIGHT): as near the bin as the joint line
    from ``home_q`` goes while the arm stays out of the camera's view of the bin
    (``arm_in_view`` with ``view_margin``) and of the calibration markers
    (``arm_occludes_markers``: an image taken there keeps its depth correction).  home_q
    itself if that IK fails or home_q is in the view."""
    from systems.motion.ik import solve_ik_gripper

    home = np.asarray(home_q, dtype=float)
    x, y = LAYOUT.bin_center_xy
    res = solve_ik_gripper(prim.gripper_pose((x, y, LAYOUT.bin_floor_top_z + STANDBY_HEIGHT),
                                             0.0), home)
    if not res.ok:
        return home
    last = None
    for f in np.linspace(0.0, 1.0, 201):
        q = home + f * (res.q - home)
        if arm_in_view(q, view_margin) or arm_occludes_markers(q):
            break
        last = f
    if last is None:
        return home
    return home + max(0.0, last - STANDBY_BACKOFF) * (res.q - home)


def yaw_of(X: np.ndarray) -> float:
    return math.atan2(X[1, 0], X[0, 0])


class CycleLogic:
    def __init__(self, config: SupervisorConfig, targets: Targets,
                 excitation=None, primitive_config: prim.PrimitiveConfig | None = None):
        self.cfg = config
        self.targets = targets
        self.excitation = excitation
        self.pcfg = prim.PrimitiveConfig() if primitive_config is None else primitive_config
        # Lifting away (depart, retreat) needs no millimetre line: fewer rest-to-rest pieces.
        self.pcfg_lift = replace(self.pcfg, line_tol=max(self.pcfg.line_tol, LIFT_LINE_TOL))
        self.standby_q = None
        if config.standby:
            self.standby_q = (np.asarray(config.standby_q, dtype=float)
                              if config.standby_q is not None
                              else standby_pose(config.home_q, config.view_margin))

    # ---------------------------------------------------------------- helpers
    def _grasp(self, s: SupervisorState) -> str:
        """The grasp of the attempt under way: the cell's, or a rearrangement's outer one."""
        return "outer" if s.cycle.kind == "rearrange" else self.cfg.grasp

    def _targets(self, s: SupervisorState, primitive: prim.Primitive, phase: Phase):
        steps = []
        seq = s.seq
        for tgt in primitive.targets(seq + 1):
            steps.append(Step(phase, target=tgt))
            seq = tgt.seq
        return steps, seq

    def _enter(self, s: SupervisorState, t: float, phase: Phase, steps=()) -> SupervisorState:
        phases = s.phases
        if s.phase is not phase:
            phases = phases + (PhaseRecord(s.phase.value, s.phase_t0, t),)
            s = replace(s, phase=phase, phase_t0=t)
        return replace(s, phases=phases, queue=tuple(steps), active=None)

    def _retreat(self, s: SupervisorState, t: float, q: np.ndarray,
                 then_home: bool = False) -> SupervisorState:
        """Enter the retreat from a release.  Inner grasps leave the bore along the jaws'
        axis (a tilted place: B6); where that line leaves the workspace (a steeply tilted
        place near the reach's edge: bin-picking seed 23 in session 11), straight up; where
        that does too, none (the next motion starts at the release pose).  A fallback is
        logged in ``CycleRecord.retreat``.  ``then_home``: the arm goes on to home_q (out
        of the camera's view of the bin) before the retreat ends."""
        X_WG = fk_gripper(q)
        tries = ("along_tool", "vertical") if self._grasp(s) == "inner" else ("vertical",)
        steps, seq, how = [], s.seq, "none"
        for way in tries:
            try:
                primitive = prim.retreat(X_WG, q, self.pcfg_lift,
                                         along_tool=way == "along_tool")
            except UnreachablePoseError:
                continue
            steps, seq = self._targets(s, primitive, Phase.RETREAT)
            how = way
            break
        if how != tries[0]:
            s = replace(s, cycle=replace(s.cycle, retreat=how))
        if then_home:
            steps.append(self._home_step(Phase.RETREAT, seq + 1))
        return self._enter(s, t, Phase.RETREAT, steps)

    def _home_step(self, phase: Phase, seq: int) -> Step:
        return Step(phase, target=JointTarget.position(self.cfg.home_q, seq))

    def _fail(self, s: SupervisorState, t: float, cause: str, q: np.ndarray) -> SupervisorState:
        # stop where the arm is first (a blended line would carry it on down), then release
        seq = s.seq + 1
        stop = Step(Phase.ABORT, target=JointTarget.velocity(np.zeros(6), seq))
        release = Step(Phase.ABORT, gripper_close=self._grasp(s) == "inner")
        X_WG = fk_gripper(q)
        steps = [stop, release]
        s = replace(s, seq=seq)
        try:
            up, seq = self._targets(s, prim.retreat(X_WG, q, self.pcfg_lift), Phase.ABORT)
            steps += up
        except UnreachablePoseError:
            pass
        seq += 1
        # home, not standby: bin picking at da8f44f (aborts ending at standby), seeds 0-49,
        # 5 trials ended no_valid_pose right after one or two failures, none with the
        # standby off (results/session8)
        steps.append(self._home_step(Phase.ABORT, seq))
        cycle = replace(s.cycle, failure=cause, success=False)
        # the failed attempt may have moved parts: a pose planned before it is stale
        if s.vision in (VisionPhase.PLANNING, VisionPhase.READY):
            s = replace(s, plan=None, vision=VisionPhase.IDLE)
        s = replace(s, cycle=cycle, estimation_active=False, estimation_pending=False,
                    early_no_pose=0, consecutive_failures=s.consecutive_failures + 1,
                    abort_release_t=math.inf, calibrated=False)
        return self._enter(s, t, Phase.ABORT, steps)

    def _close_cycle(self, s: SupervisorState, t: float, then: Phase) -> SupervisorState:
        """End the current pick attempt at t (flushing the phase that ends) and go on."""
        s = self._enter(s, t, then)
        c = replace(s.cycle, t_end=t, phases=[p for p in s.phases if p.t_start >= s.cycle.t_start])
        c.dead_time_s = sum(p.duration for p in c.phases if p.name == Phase.WAIT_PLAN.value)
        records = s.records + (c,)
        retries = 0 if c.success else s.cycle.retries + 1
        nxt = CycleRecord(index=len(records), t_start=t, retries=retries, grasp=self.cfg.grasp)
        return replace(s, records=records, cycle=nxt)

    # ---------------------------------------------------------------- vision lane
    def _vision(self, s: SupervisorState, inp: SupervisorInputs) -> SupervisorState:
        t = inp.t
        if s.vision is VisionPhase.IDLE:
            settled = s.phase is Phase.ABORT \
                and t >= s.abort_release_t + self.cfg.abort_settle_time
            # a rearranged part is released over the pile: no image until it has settled
            phase_ok = s.phase is Phase.RETREAT if s.cycle.kind == "rearrange" \
                and s.phase is not Phase.ABORT else (s.phase in ACQUIRE_PHASES or settled)
            if s.plan is None and s.end is EndReason.RUNNING and t >= s.no_image_before \
                    and phase_ok and not inp.arm_in_view():
                return replace(s, vision=VisionPhase.ACQUIRING, vision_t0=t,
                               acquire_request=s.acquire_request + 1)
        elif s.vision is VisionPhase.ACQUIRING:
            if inp.kinect_seq > s.kinect_seq_seen:
                rec = PhaseRecord("acquire", s.vision_t0, t, "vision")
                s = replace(s, rearrange_request=s.rearrange_request + 1) if s.rearrange \
                    else replace(s, plan_request=s.plan_request + 1)
                return replace(s, vision=VisionPhase.PLANNING, vision_t0=t, plan_acquired_t=t,
                               kinect_seq_seen=inp.kinect_seq,
                               plan_ready_t=math.inf, phases=s.phases + (rec,))
            if inp.arm_in_view():  # the arm entered the view: these frames are spoilt
                return replace(s, vision=VisionPhase.IDLE)
        elif s.vision is VisionPhase.PLANNING:
            plan, request = (inp.rearrange_plan, s.rearrange_request) if s.rearrange \
                else (inp.plan, s.plan_request)
            if math.isinf(s.plan_ready_t) and getattr(plan, "request_seq", -1) == request:
                latency = float(getattr(plan, "cpu_s", plan.total_s))  # CPU: load-independent
                model = getattr(plan, "work_model_s", None)
                budget = self.cfg.planner_latency_budget
                if self.cfg.planner_latency == "budget" and model is not None:
                    # a slow planner's work as timed by its calibrated model: deterministic
                    latency = max(budget, float(model))
                overrun = latency > budget
                if self.cfg.planner_latency == "budget" and not overrun:
                    latency = budget
                s = replace(s, plan=plan, plan_ready_t=s.vision_t0 + latency,
                            latency_overruns=s.latency_overruns + int(overrun))
            if t >= s.plan_ready_t:
                rec = PhaseRecord("plan", s.vision_t0, t, "vision")
                s = replace(s, vision=VisionPhase.READY, phases=s.phases + (rec,))
                return self._drop_no_pose_early(s, inp)
        return s

    def _drop_no_pose_early(self, s: SupervisorState, inp: SupervisorInputs):
        """A plan that found no pose while the robot is busy elsewhere (carrying, placing,
        retreating: the arm is out of the view) is dropped at once, so the next image is
        taken now, while the motion still hides it, instead of when the robot asks for a
        pose (that wait was dead time: session 6, a retry image after the retreat).  At most
        ``max_retries`` are dropped before the robot takes one; they count as failures when
        it does, so a run ends ``no_valid_pose`` after as many images as before.  Kept for
        the robot when the bin is empty (it ends the run with that reason)."""
        if s.plan is None or s.plan.status is PlanStatus.FOUND or s.rearrange \
                or s.phase in (Phase.START, Phase.CALIBRATE, Phase.WAIT_PLAN, Phase.STANDBY) \
                or s.early_no_pose >= self.cfg.max_retries or inp.truth.parts_in_bin() == 0:
            return s
        return replace(s, plan=None, vision=VisionPhase.IDLE, early_no_pose=s.early_no_pose + 1)

    # ---------------------------------------------------------------- robot lane
    def _active_done(self, s: SupervisorState, inp: SupervisorInputs) -> tuple[bool, str]:
        step = s.active
        if step is None:
            return True, ""
        if step.target is not None:
            if inp.otg.seq_rejected == step.target.seq:
                return True, f"unreachable: {inp.otg.message}"
            return inp.otg.seq_accepted == step.target.seq and inp.otg.reached, ""
        settled = inp.gripper in SETTLED and inp.t - s.active_t0 > 0.03
        return settled or inp.t - s.active_t0 > self.cfg.grasp_timeout, ""

    def _start_pick(self, s: SupervisorState, inp: SupervisorInputs) -> SupervisorState:
        t, plan = inp.t, s.plan
        s = replace(s, plan=None, vision=VisionPhase.IDLE, early_no_pose=0,
                    consecutive_failures=s.consecutive_failures + s.early_no_pose)
        rearrange = s.rearrange  # the plan is the rearrangement planner's (outer grasp)
        if plan.status is not PlanStatus.FOUND:
            if inp.truth.parts_in_bin() == 0:
                return self._finish(s, t, EndReason.BIN_EMPTY)
            fails = s.consecutive_failures + 1
            if fails > self.cfg.max_retries:
                # (no outer grasp either after as many images: nothing to rearrange with)
                return self._finish(s, t, EndReason.NO_VALID_POSE) if rearrange \
                    else self._no_pose_left(s, inp)
            return replace(s, consecutive_failures=fails)  # take a new image
        if rearrange:
            s = replace(s, rearrange=False, rearrangements=s.rearrangements + 1)
        grasp = "outer" if rearrange else self.cfg.grasp
        pose = plan.pose
        X_WG = pose.X_WG.GetAsMatrix4()
        try:
            # approach_depth: the travel below the reference point that is palm-checked too
            pre, down = prim.approach(X_WG, pose.approach_depth, inp.q, self.pcfg)
        except (UnreachablePoseError, prim.PrimitiveConfigError) as error:
            cycle = replace(s.cycle, failure=f"unreachable pose: {error}")
            s = replace(s, cycle=cycle, consecutive_failures=s.consecutive_failures + 1)
            return self._close_cycle(s, t, Phase.WAIT_PLAN)
        # the jaws take their approach shape while the arm moves to the pre-grasp pose
        preshape = [] if s.gripper_close == (grasp == "inner") else [
            Step(Phase.APPROACH, gripper_close=grasp == "inner", wait=False)]
        steps1, seq = self._targets(s, pre, Phase.APPROACH)
        insertion = min(pose.approach_depth - self.pcfg.depth_clearance, GRIPPER.jaw_size[2])
        s = replace(s, pregrasp_seq=seq, wrench_ref=None, drop_shift=None,
                    jaw_insertion=float(insertion))
        s2 = replace(s, seq=seq)
        steps2, _ = self._targets(s2, down, Phase.APPROACH)
        cycle = replace(s.cycle, planner_ms=1e3 * float(plan.total_s),
                        planner_cpu_ms=1e3 * float(getattr(plan, "cpu_s", math.nan)),
                        d_a=float(pose.d_a), grasp=grasp,
                        lever_mm=1e3 * float(getattr(pose, "lever", math.nan)),
                        kind="rearrange" if rearrange else "pick")
        X_WG_grasp = pose.X_WG_grasp.GetAsMatrix4() if pose.X_WG_grasp is not None else X_WG
        s = replace(s, cycle=cycle, f_ref=inp.f_S.copy(),
                    grasp_plan=GraspPlan(s.grasp_plan.seq + 1, X_WG_grasp))
        return self._enter(s, t, Phase.APPROACH, [*preshape, *steps1, *steps2])

    def _no_pose_left(self, s: SupervisorState, inp: SupervisorInputs) -> SupervisorState:
        """No valid pose after ``max_retries`` images (or failed attempts): the run ends
        ``no_valid_pose``, unless a rearrangement is left (``max_rearrangements``) and so
        are parts: then the next image is planned for a rearrangement."""
        if s.rearrangements < self.cfg.max_rearrangements and inp.truth.parts_in_bin() > 0:
            return replace(s, rearrange=True, consecutive_failures=0, early_no_pose=0)
        return self._finish(s, inp.t, EndReason.NO_VALID_POSE)

    def _rearrange_steps(self, s: SupervisorState, inp: SupervisorInputs):
        """A rearrangement's motion after its depart: over the bin's centre, the part
        turned a quarter turn about the vertical, down to ``rearrange_release_height``
        (released there by the PLACE branch): the pile the next image sees has changed."""
        X_WG = fk_gripper(inp.q).copy()
        x, y = LAYOUT.bin_center_xy
        X_WG[:3, 3] = (x, y, LAYOUT.bin_floor_top_z + self.cfg.rearrange_release_height)
        R0 = X_WG[:3, :3].copy()
        error = None
        for turn in (0.5 * math.pi, -0.5 * math.pi):  # the jaws' symmetry: either works
            c, si = math.cos(turn), math.sin(turn)
            X_WG[:3, :3] = np.array([[c, -si, 0.0], [si, c, 0.0], [0.0, 0.0, 1.0]]) @ R0
            try:
                steps = self._transfer_and_place(s, X_WG, inp.q, self.pcfg)
            except UnreachablePoseError as e:
                error = e
                continue
            return steps, replace(s, place_target=None,
                                  cycle=replace(s.cycle, destination="bin"))
        raise error

    def _await_pose(self, s: SupervisorState, inp: SupervisorInputs) -> SupervisorState:
        """No pose yet: move to the standby pose, or wait (dead time) once there.  (Called
        every 2 ms while waiting: the state is left as it is.)"""
        if self.standby_q is None or float(np.max(np.abs(inp.q - self.standby_q))) < STANDBY_TOL:
            return s if s.phase is Phase.WAIT_PLAN else self._enter(s, inp.t, Phase.WAIT_PLAN)
        step = Step(Phase.STANDBY, target=JointTarget.position(self.standby_q, s.seq + 1))
        return self._enter(s, inp.t, Phase.STANDBY, [step])

    def _finish(self, s: SupervisorState, t: float, reason: EndReason) -> SupervisorState:
        s = self._enter(s, t, Phase.DONE)
        return replace(s, end=reason)

    def _place_steps(self, s, inp, X_GO: np.ndarray | None):
        if self.cfg.mode == "known" and X_GO is not None:
            X_WO = self.targets.X_WO_feeder.copy()
            X_WO[2, 3] += self.cfg.place_clearance
            X_GO_place = canonical_X_GO(X_GO, self.targets.p_OC, keep_roll=True)
            X_WG = prim.place_pose_from_grasp(X_WO, X_GO_place)
            dest = "feeder"
        else:
            X_WG = fk_gripper(inp.q).copy()
            X_WG[:3, 3] = self.targets.p_W_drop
            if s.drop_shift is not None:  # the part's COM over the drop point
                X_WG[:2, 3] -= s.drop_shift
            X_WO, dest = None, "drop_bin"
        pcfg = self.pcfg
        if X_WO is None and s.drop_shift is not None \
                and float(np.linalg.norm(s.drop_shift)) > PIVOT_OFFSET:
            pcfg = replace(pcfg, transfer_limit_scale=pcfg.transfer_limit_scale
                           * PIVOT_TRANSFER_SCALE)  # held near its end: carry it gently
        if X_WO is not None:
            steps = self._transfer_and_place(s, X_WG, inp.q, pcfg)
        else:
            steps = self._drop_steps(s, X_WG, inp.q, pcfg)
        cycle = replace(s.cycle, destination=dest)
        return steps, replace(s, place_target=X_WO, cycle=cycle)

    def _drop_steps(self, s: SupervisorState, X_WG: np.ndarray, q: np.ndarray,
                    pcfg: prim.PrimitiveConfig) -> list:
        """The transfer and place to the drop point ``X_WG`` (the grasp's orientation).  A
        part only has to fall into the drop bin, so when the arm cannot get there with the
        grasp's orientation (a tilted grasp of the antipodal planner: every IK branch out of
        the joint limits, or a path the jerk limit cannot follow) the jaws are turned half
        a turn about the vertical, then levelled (approach axis down), then both.  Raises
        the first orientation's error if none works."""
        R = X_WG[:3, :3]
        turn = np.diag([-1.0, -1.0, 1.0])  # half a turn about the world vertical
        x = np.array([R[0, 0], R[1, 0], 0.0])
        level = None
        if float(np.linalg.norm(x)) > 1e-6:  # approach down, the jaw axis as horizontal
            x /= np.linalg.norm(x)
            z = np.array([0.0, 0.0, -1.0])
            level = np.column_stack([x, np.cross(z, x), z])
        first = None
        for Rc in [R, turn @ R] + ([] if level is None else [level, turn @ level]):
            X = X_WG.copy()
            X[:3, :3] = Rc
            try:
                return self._transfer_and_place(s, X, q, pcfg)
            except (UnreachablePoseError, JointPathError) as error:
                first = first or error
        raise first

    def _transfer_and_place(self, s: SupervisorState, X_WG: np.ndarray, q: np.ndarray,
                            transfer_config: prim.PrimitiveConfig) -> list:
        """The queue steps of a (plain) transfer to above ``X_WG`` with ``transfer_config``
        and the straight place down to it."""
        transfer = prim.transfer(X_WG, q, None, transfer_config)
        steps, seq = self._targets(s, transfer, Phase.TRANSFER)
        place = prim.place(X_WG, transfer.q_end, self.pcfg, transfer.speed_end)
        down, _ = self._targets(replace(s, seq=seq), place, Phase.PLACE)
        return steps + down

    def _on_queue_empty(self, s: SupervisorState, inp: SupervisorInputs) -> SupervisorState:
        t, cfg = inp.t, self.cfg
        if s.phase is Phase.CALIBRATE:
            if t < s.phase_t0 + cfg.calibration_time:
                return s
            s = replace(s, calibrated=True)
        elif s.phase in (Phase.START, Phase.WAIT_PLAN, Phase.STANDBY) \
                and cfg.mode == "known" and not s.calibrated:
            # (the arm is at rest: its last target is reached)
            return self._enter(s, t, Phase.CALIBRATE)
        if s.phase in (Phase.START, Phase.CALIBRATE, Phase.WAIT_PLAN, Phase.STANDBY):
            # (STANDBY: the arm is there)
            return self._start_pick(s, inp) if s.vision is VisionPhase.READY \
                else self._await_pose(s, inp)
        if s.phase is Phase.APPROACH:
            return self._enter(s, t, Phase.GRASP,
                               [Step(Phase.GRASP, gripper_close=self._grasp(s) == "outer")])
        if s.phase is Phase.GRASP:
            ok = GripperState.CLOSED_ON_OBJECT if self._grasp(s) == "outer" else \
                GripperState.OPEN_ON_OBJECT
            if inp.gripper is not ok:
                return self._fail(s, t, "empty_grasp", inp.q)
            part = inp.truth.part_in_gripper()  # a first guess: the part nearest G
            X_WG = fk_gripper(inp.q)
            steps, _ = self._targets(s, prim.depart(X_WG, inp.q, self.pcfg_lift), Phase.DEPART)
            s = replace(s, grasped_part=part, cycle=replace(s.cycle, part=part),
                        grasp_snapshot=(X_WG[:3, 3].copy(), inp.truth.part_positions()))
            return self._enter(s, t, Phase.DEPART, steps)
        if s.phase is Phase.DEPART:
            if inp.gripper in EMPTY:
                return self._fail(s, t, "slip_on_depart", inp.q)
            if lifted_more_than(s.wrench_ref, inp, cfg.known_mass, cfg.entangled_load_margin):
                return self._fail(s, t, "entangled", inp.q)
            s = self._identify_held_part(s, inp)
            load_kg, load_offset = held_load(s.wrench_ref, inp)
            s = replace(s, drop_shift=drop_shift_from_wrench(s.wrench_ref, inp),
                        cycle=replace(s.cycle, load_kg=load_kg,
                                      load_offset_mm=1e3 * load_offset,
                                      load_tilt_deg=load_tilt(s.wrench_ref, inp)))
            # a drop-bin place confirms the carried part with it (known mode too: a rod
            # without an estimate or a reachable place pose goes to the drop bin)
            s = replace(s, depart_snapshot=(fk_gripper(inp.q)[:3, 3].copy(),
                                            inp.truth.part_positions()))
            if s.cycle.kind == "rearrange":
                try:
                    steps, s = self._rearrange_steps(s, inp)
                except UnreachablePoseError as error:
                    return self._fail(s, t, f"unreachable: {error}", inp.q)
                return self._enter(s, t, Phase.TRANSFER, steps)
            if cfg.mode == "known":
                X_WG = self.targets.X_WO_feeder.copy()
                X_WG[:3, :3] = fk_gripper(inp.q)[:3, :3]
                tr = prim.transfer(X_WG, inp.q, self.excitation, self.pcfg)
                steps, _ = self._targets(s, tr, Phase.TRANSFER)
                s = replace(s, estimation_pending=True, estimation_active=False,
                            estimation_reset=s.estimation_reset + 1,
                            transfer_t0=t, switched=False, X_GO_est=None, X_GO_true_est=None)
                return self._enter(s, t, Phase.TRANSFER, steps)
            try:
                steps, s = self._place_steps(s, inp, None)
            except (UnreachablePoseError, JointPathError) as error:  # released over the bin
                return self._fail(s, t, f"unreachable: drop pose: {error}", inp.q)
            return self._enter(s, t, Phase.TRANSFER, steps)
        if s.phase is Phase.TRANSFER:  # the excited transfer ended without a switch
            est = inp.estimate
            X_GO = inp.X_GO() if est.consistent else None
            if X_GO is None:
                s = replace(s, cycle=replace(s.cycle, failure="no_estimate"))
            else:  # placed with the last estimate: logged as such, counted in the report
                s = self._log_angle(s, inp, X_GO)
                s = replace(s, cycle=replace(s.cycle, estimate_gate="transfer_end"))
            s = replace(s, estimation_active=False, estimation_pending=False)
            try:
                steps, s = self._place_steps(s, inp, X_GO)
            except UnreachablePoseError as error:  # drop it into the drop bin instead
                s = replace(s, cycle=replace(s.cycle, failure=f"unreachable place pose: {error}"))
                steps, s = self._place_steps(s, inp, None)
            return replace(s, queue=tuple(steps), active=None)
        if s.phase is Phase.PLACE:
            s = self._confirm_held_part(s, inp)
            s = self._log_drift(s, inp)
            if s.cycle.kind == "rearrange":  # the next image once the part has settled
                s = replace(s, no_image_before=t + cfg.abort_settle_time)
            return self._enter(s, t, Phase.RELEASE,
                               [Step(Phase.RELEASE, gripper_close=self._grasp(s) == "inner")])
        if s.phase is Phase.RELEASE:  # a rearrangement: then home, out of the camera's view
            return self._retreat(s, t, inp.q, then_home=s.cycle.kind == "rearrange")
        if s.phase is Phase.RETREAT:
            s = self._close_cycle(self._evaluate_placement(s, inp), t, Phase.WAIT_PLAN)
            if s.successes >= cfg.max_cycles:
                return self._finish(s, t, EndReason.CYCLES_DONE)
            return s
        if s.phase is Phase.ABORT:
            s = self._close_cycle(s, t, Phase.WAIT_PLAN)
            if s.consecutive_failures > cfg.max_retries:
                return self._no_pose_left(s, inp)
            return s
        return s

    def _identify_held_part(self, s: SupervisorState, inp: SupervisorInputs):
        """The part lifted with the gripper during the depart (ground truth, for the log
        and the placement check only): it replaces the nearest-origin guess of the grasp."""
        if s.grasp_snapshot is None:
            return s
        p_WG0, before = s.grasp_snapshot
        part = held_part(before, inp.truth.part_positions(), fk_gripper(inp.q)[:3, 3] - p_WG0)
        s = replace(s, grasp_snapshot=None)
        if not part:
            return s
        return replace(s, grasped_part=part, cycle=replace(s.cycle, part=part))

    def _confirm_held_part(self, s: SupervisorState, inp: SupervisorInputs):
        """Over the drop bin or the feeder, before the release: the part that moved with G
        during the transfer (ground truth, for the log and the placement check only).  The
        depart's choice can be a neighbour the depart flung up further than the held part
        rose (unknown objects, session 5, seed 64 attempt 0: a rod thrown up 0.15 m was
        checked and counted missed while the held rod lay in the drop bin; bin picking with
        ring meshes, session 25, seed 58: a hooked neighbour lifted higher than the held
        rod fell back in the transfer, and the rod seated in the feeder was judged
        misplaced); it fell back into the bin, so it did not come along.  Kept if no part
        moved with G (nothing to replace it with).  The other parts that moved with G are
        logged as carried with it (two rods lifted together: unknown objects, seed 64,
        attempt 3)."""
        snapshot, s = s.depart_snapshot, replace(s, depart_snapshot=None)
        if snapshot is None:
            return s
        p_WG0, before = snapshot
        after, dp_WG = inp.truth.part_positions(), fk_gripper(inp.q)[:3, 3] - p_WG0
        part = held_part(before, after, dp_WG) or s.grasped_part
        carried = tuple(p for p in carried_parts(before, after, dp_WG) if p != part)
        return replace(s, grasped_part=part,
                       cycle=replace(s.cycle, part=part, carried_with=carried))

    def _evaluate_placement(self, s: SupervisorState, inp: SupervisorInputs):
        part = s.grasped_part
        c = s.cycle
        if c.kind == "rearrange":  # not a pick: where the part is now, and picking goes on
            inside = bool(part) and inside_box(inp.truth.X_WO(part)[:3, 3],
                                               bin_interior_bounds(), margin=INSIDE_MARGIN)
            failure = c.failure or ("" if inside else "rearranged_out_of_bin")
            return replace(s, cycle=replace(c, success=False, failure=failure),
                           consecutive_failures=0, calibrated=False)
        if not part:
            return replace(s, cycle=replace(c, success=False, failure=c.failure or "lost"))
        X_WO = inp.truth.X_WO(part)
        if s.place_target is not None:  # the feeder: position and yaw error of the seat
            err = X_WO[:3, 3] - s.place_target[:3, 3]
            err[2] += self.cfg.place_clearance
            R = s.place_target[:3, :3].T @ X_WO[:3, :3]
            yaw = math.degrees(math.atan2(R[1, 0], R[0, 0]))
            mm = 1e3 * float(np.linalg.norm(err))
            ok = mm < 3.0 and abs(yaw) < 3.0 and not c.failure
            c = replace(c, placement_error_mm=mm, placement_angle_error_deg=abs(yaw),
                        success=ok, failure="" if ok else (c.failure or "misplaced"))
        else:
            # x-y of the part's origin in the interior, with the final accounting's margin
            lo, hi = self.targets_drop_bounds()

            def in_drop_bin(X: np.ndarray) -> bool:
                return inside_box(X[:2, 3], (lo[:2], hi[:2]), margin=INSIDE_MARGIN)

            inside = in_drop_bin(X_WO)
            along = tuple(p for p in c.carried_with if in_drop_bin(inp.truth.X_WO(p)))
            c = replace(c, success=inside and not c.failure, destination="drop_bin",
                        failure=c.failure if inside else "missed_drop_bin",
                        also_delivered=along)
        successes = s.successes + (1 if c.success else 0)
        fails = 0 if c.success else s.consecutive_failures + 1
        return replace(s, cycle=c, successes=successes, consecutive_failures=fails)

    def targets_drop_bounds(self):
        return drop_bin_interior_bounds(LAYOUT)

    # ---------------------------------------------------------------- estimation
    def _estimation(self, s: SupervisorState, inp: SupervisorInputs) -> SupervisorState:
        if s.estimation_pending and s.phase is Phase.TRANSFER \
                and inp.t - s.transfer_t0 >= self.cfg.estimation_delay - 1e-9:
            return replace(s, estimation_pending=False, estimation_active=True)
        if not s.estimation_active or s.phase is not Phase.TRANSFER:
            return s
        t, est = inp.t, inp.estimate
        trace = s.cycle.jkl_trace
        if not trace or t - trace[-1][0] >= JKL_LOG_PERIOD - 1e-9:
            cyc = replace(s.cycle, jkl_trace=[*trace, (t, float(est.J_KL))])
            if len(est.features) == 4 and len(est.features_std) == 4:
                cyc = replace(cyc, features_trace=[*cyc.features_trace,
                                                   (t, *est.features, *est.features_std)])
            s = replace(s, cycle=cyc)
            s = self._trace_angle(s, inp)
        ready = (est.switch and est.consistent
                 and t - s.transfer_t0 >= self.cfg.min_switch_time)
        if ready and math.isfinite(self.cfg.max_fit_chi2):
            chi2 = inp.pose_chi2()  # the gate: keep estimating while the fit disagrees
            ready = math.isfinite(chi2) and chi2 <= self.cfg.max_fit_chi2
        if not ready:
            if t - s.transfer_t0 > self.cfg.estimation_timeout:
                s = replace(s, estimation_active=False)
            return s
        X_GO = inp.X_GO()
        if X_GO is None:  # no pose hypothesis survived the disambiguation: keep estimating
            return s
        s = replace(s, cycle=replace(s.cycle, switch_time_s=t - s.transfer_t0,
                                     estimate_gate="passed"))
        s = self._log_angle(s, inp, X_GO)
        s = replace(s, switched=True, X_GO_est=X_GO, estimation_active=False)
        try:
            steps, s = self._place_steps(s, inp, X_GO)
        except UnreachablePoseError as error:
            s = replace(s, cycle=replace(s.cycle, failure=f"unreachable place pose: {error}"))
            steps, s = self._place_steps(s, inp, None)
        return replace(s, queue=tuple(steps), active=None)  # the OTG switches next cycle

    def _drift(self, s: SupervisorState, inp: SupervisorInputs) -> tuple[float, float] | None:
        """(deg, mm): the true grasp now against the true grasp at the estimate."""
        X0 = s.X_GO_true_est
        if not s.grasped_part or X0 is None:
            return None
        X1 = inp.truth.X_GO(s.grasped_part)
        R = X0[:3, :3].T @ X1[:3, :3]
        angle = math.degrees(math.acos(float(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0))))
        return angle, 1e3 * float(np.linalg.norm(X1[:3, 3] - X0[:3, 3]))

    def _log_drift(self, s: SupervisorState, inp: SupervisorInputs) -> SupervisorState:
        """The true grasp at the release against the true grasp at the estimate (log)."""
        d = self._drift(s, inp)
        if d is None:
            return s
        return replace(s, cycle=replace(s.cycle, grasp_drift_deg=d[0], grasp_drift_mm=d[1]))

    def _log_preplace(self, s: SupervisorState, inp: SupervisorInputs) -> SupervisorState:
        """At the top of the place descent into the feeder: the drift so far, and the part's
        x-y offset and yaw error against its target (log, ground truth)."""
        d = self._drift(s, inp)
        if d is None or s.place_target is None:
            return s
        X_WO, T = inp.truth.X_WO(s.grasped_part), s.place_target
        R = T[:3, :3].T @ X_WO[:3, :3]
        return replace(s, cycle=replace(
            s.cycle, transfer_drift_deg=d[0], transfer_drift_mm=d[1],
            preplace_offset_mm=1e3 * float(np.linalg.norm(X_WO[:2, 3] - T[:2, 3])),
            preplace_yaw_error_deg=abs(math.degrees(math.atan2(R[1, 0], R[0, 0])))))

    def _trace_angle(self, s: SupervisorState, inp: SupervisorInputs) -> SupervisorState:
        """Diagnosis (cfg.angle_trace_period > 0, ground truth): the angle error the pose
        would have now, with the fit's chi^2 and J_KL, every period of the transfer."""
        period = self.cfg.angle_trace_period
        trace = s.cycle.angle_trace
        if not period > 0.0 or not s.grasped_part or \
                (trace and inp.t - s.transfer_t0 - trace[-1][0] < period - 1e-9):
            return s
        X_GO = inp.X_GO() if inp.estimate.consistent else None
        if X_GO is None:
            return s
        err = yaw_of(canonical_X_GO(X_GO)) - yaw_of(canonical_X_GO(
            inp.truth.X_GO(s.grasped_part)))
        err = abs(math.degrees((err + math.pi) % (2 * math.pi) - math.pi))
        row = (inp.t - s.transfer_t0, err, float(inp.pose_chi2()), float(inp.estimate.J_KL))
        return replace(s, cycle=replace(s.cycle, angle_trace=[*trace, row]))

    def _log_angle(self, s: SupervisorState, inp: SupervisorInputs, X_GO: np.ndarray):
        """The estimated and the true grasp angle about the approach axis (for the log).
        The true one is that of the part that moved with G since the depart's end, if one
        did (as ``_confirm_held_part``, the snapshot kept for it): a hooked neighbour the
        depart took for the held part may have fallen back by now (session 25, seed 58)."""
        s = replace(s, cycle=replace(s.cycle, pose_status=inp.pose_status(),
                                     fit_chi2=float(inp.pose_chi2())))
        if s.depart_snapshot is not None:
            p_WG0, before = s.depart_snapshot
            part = held_part(before, inp.truth.part_positions(),
                             fk_gripper(inp.q)[:3, 3] - p_WG0)
            if part and part != s.grasped_part:
                s = replace(s, grasped_part=part, cycle=replace(s.cycle, part=part))
        if not s.grasped_part:
            return s
        X_true = inp.truth.X_GO(s.grasped_part)
        s = replace(s, X_GO_true_est=np.array(X_true, dtype=float))
        yaw_est = yaw_of(canonical_X_GO(X_GO))
        yaw_true = yaw_of(canonical_X_GO(X_true))
        err = (yaw_est - yaw_true + math.pi) % (2 * math.pi) - math.pi
        return replace(s, cycle=replace(
            s.cycle, angle_est_deg=math.degrees(yaw_est), angle_true_deg=math.degrees(yaw_true),
            angle_error_deg=abs(math.degrees(err)),
            p_GO_est_mm=tuple(float(v) for v in 1e3 * np.asarray(X_GO)[:3, 3]),
            p_GO_true_mm=tuple(float(v) for v in 1e3 * np.asarray(X_true)[:3, 3])))

    # ---------------------------------------------------------------- the step
    def step(self, s: SupervisorState, inp: SupervisorInputs) -> SupervisorState:
        if s.end is not EndReason.RUNNING:
            return s
        s = self._vision(s, inp)
        if s.phase is Phase.APPROACH and s.f_ref is not None and s.active is not None \
                and s.active.target is not None:
            if float(np.linalg.norm(inp.f_S - s.f_ref)) > self.cfg.collision_force:
                return self._fail(s, inp.t, "collision_on_approach", inp.q)
        if s.phase in (Phase.TRANSFER, Phase.PLACE) and inp.gripper in EMPTY:
            return self._fail(s, inp.t, f"slip_on_{s.phase.value}", inp.q)
        s = self._estimation(s, inp)
        if s.phase is Phase.STANDBY and s.vision is VisionPhase.READY:
            # the pose is there: the approach starts from wherever the arm is on its way
            return self._start_pick(replace(s, active=None, queue=()), inp)
        if s.phase is Phase.START and s.active is None and not s.queue and s.seq == 0:
            home = Step(Phase.START, target=JointTarget.position(self.cfg.home_q, s.seq + 1))
            s = replace(s, queue=(home,))
        done, why = self._active_done(s, inp)
        if not done:
            return s
        if s.phase is Phase.APPROACH and s.active is not None and s.active.target is not None \
                and s.active.target.seq == s.pregrasp_seq and inp.tau_S is not None:
            # at rest at the pre-grasp pose, jaws open: the empty tool's wrench
            s = replace(s, wrench_ref=np.concatenate([inp.f_S, inp.tau_S]))
        if why and s.phase is not Phase.ABORT:
            return self._fail(s, inp.t, why, inp.q)
        if s.queue:
            nxt, rest = s.queue[0], s.queue[1:]
            if nxt.phase is not s.phase:
                if nxt.phase is Phase.PLACE:
                    s = self._log_preplace(s, inp)
                s = self._enter(s, inp.t, nxt.phase, s.queue)
            s = replace(s, active=nxt, active_t0=inp.t, queue=rest)
            if nxt.target is not None:
                return replace(s, target=nxt.target, seq=max(s.seq, nxt.target.seq))
            s = replace(s, gripper_close=bool(nxt.gripper_close))
            if s.phase is Phase.ABORT:
                s = replace(s, abort_release_t=inp.t)
            return s if nxt.wait else replace(s, active=None)
        return self._on_queue_empty(replace(s, active=None), inp)
