"""Types of the cell supervisor: configuration, inputs, state (paper Fig. 6).

The supervisor's state is one ``SupervisorState`` in the Context (abstract state).  It is
copied shallowly at every 2 ms update and never mutated in place: every field is a scalar,
an immutable array copy or a tuple, so a Context copy or a Simulator reset restores it.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field

import numpy as np

from systems.motion.otg_core import JointTarget
from systems.supervisor.records import CycleRecord, PhaseRecord


class SupervisorConfigError(ValueError):
    """A supervisor parameter is out of range or of the wrong form."""


class Phase(enum.Enum):
    """The robot's phase in the cycle of paper Fig. 6."""

    START = "start"  # move to the home pose, out of the camera's view
    WAIT_PLAN = "wait"  # robot idle until a gripper pose is available (dead time)
    # no pose yet: the arm moves towards the bin, staying out of the camera's view, while
    # vision works (SupervisorConfig.standby); left for the approach as soon as a pose is
    # available
    STANDBY = "standby"
    # known mode, before the first attempt and after each failed one: the arm rests with the
    # empty gripper so the estimator calibrates the sensor offsets on still samples
    # (SupervisorConfig.calibration_time; not dead time)
    CALIBRATE = "calibrate"
    APPROACH = "approach"  # joint move to the pre-grasp pose, then straight down
    GRASP = "grasp"  # close (outer) or open (inner) the jaws, wait for their state
    DEPART = "depart"  # straight up
    TRANSFER = "transfer"  # to the place pose (estimation trajectory in known mode)
    PLACE = "place"  # straight down to the place pose
    RELEASE = "release"  # jaws release the part
    RETREAT = "retreat"  # straight up, then the next cycle
    ABORT = "abort"  # failed attempt: release and lift, then retry
    DONE = "done"


class VisionPhase(enum.Enum):
    IDLE = "idle"
    ACQUIRING = "acquire"  # n frames at 30 Hz
    PLANNING = "plan"  # Algorithm 1 (its measured time is simulated as latency)
    READY = "ready"  # a gripper pose (or "none found") is available


class EndReason(enum.Enum):
    RUNNING = "running"
    BIN_EMPTY = "bin_empty"
    NO_VALID_POSE = "no_valid_pose"
    CYCLES_DONE = "cycles_done"


@dataclass(frozen=True)
class SupervisorConfig:
    """Parameters of the cycle (all times in s, lengths in m, forces in N)."""

    mode: str = "known"  # "known": piston rods into the feeder; "unknown": into the drop bin
    grasp: str = "inner"  # "inner" (minima of C, jaws open in a hole) or "outer"
    max_cycles: int = 1  # pick attempts that succeed before the run ends
    max_retries: int = 3  # consecutive failed attempts before "no_valid_pose"
    grasp_timeout: float = 0.5  # the jaws must settle within this after the command
    release_time: float = 0.15  # wait after the release command
    collision_force: float = 25.0  # |F/T force change| on approach that counts as a hit
    estimation_timeout: float = 3.0  # longest estimation trajectory before giving up
    # earliest switch after the transfer start.  The SKLD switch alone fires at 0.3-0.5 s
    # of the ~0.95 s excited transfer, where the cell's grasp angle is still 1-3 deg off
    # (bin picking, seeds 0-12, the angle error of the pose every 0.04 s against the
    # truth, benchmarks.binpick_switch --trace: mean 1.37 deg at the switch, 1.04 / 0.83 /
    # 0.91 with a floor of 0.7 / 0.8 s / the whole transfer; the chi^2 gate moved it by
    # < 0.1 deg).  0.8 s keeps most of the gain and ~0.15 s of the transfer's end.
    min_switch_time: float = 0.8
    # the switch's consistency gate: wait (keep estimating) while the inner grasp's model
    # fit has a chi^2 above this (inf: no gate); placed with the last estimate at the
    # transfer's end otherwise (CycleRecord.estimate_gate "transfer_end")
    max_fit_chi2: float = math.inf
    # diagnosis: log the pose's angle error (ground truth), chi^2 and J_KL this often
    # during the transfer (CycleRecord.angle_trace; 0: off, the pose fit costs ms)
    angle_trace_period: float = 0.0
    # the estimator starts this long after the transfer start: while the part leaves the
    # pile it may still drag or carry a neighbour (the F/T then reads forces no inertial
    # model of the part explains)
    estimation_delay: float = 0.08
    # known mode: the known part's mass [kg] (None: no check).  At the depart's end (arm at
    # rest) the F/T load above it by more than entangled_load_margin (relative) means that
    # neighbours hooked into the held rod were lifted with it: the attempt is aborted
    # ("entangled": the jaws release it over the pile) instead of carrying them off (BP:
    # seeds 7 and 23 lifted 2-3 interlocked rods, 0.46 / 1.11 kg against the rod's 0.389 kg;
    # single rods read 0.39-0.41 kg)
    known_mass: float | None = None
    entangled_load_margin: float = 0.10  # (assumed) between 5 % (one rod) and 19 % measured
    view_margin: float = 0.06  # arm points within this of the bin's view cone occlude it
    home_q: tuple[float, ...] = (1.24, 0.01, 1.86, 0.0, 1.27, -1.9)  # out of view [rad]
    # While no pose is available the arm moves to a standby pose nearer the bin, out of the
    # view, instead of waiting idle (an image of the bin can be taken meanwhile; the
    # approach starts from wherever the arm is when the pose arrives).  ``standby_q`` None:
    # ``logic.standby_pose`` (on the joint line from home_q towards a pre-grasp over the
    # bin's centre, the last configuration out of the view).  Failed attempts end there too
    # instead of at home_q.  standby False: wait at home_q (sessions 1-7).
    standby: bool = True
    standby_q: tuple[float, ...] | None = None
    # after a failed attempt's release the next image is taken once the arm has left the
    # view and the released part(s) had this long to settle (a rod dropped from the
    # depart's top, 0.12 m, lands after 0.16 s)
    abort_settle_time: float = 0.3  # (assumed) [s]
    # known mode: the arm rests this long (Phase.CALIBRATE) before the run's first attempt
    # and after each failed one, so the estimator calibrates the sensor offsets on still
    # samples (InertialEstimatorConfig min_still_samples = 10 at 2 ms; 3x that).  With no
    # rest the calibration window holds only the approach's samples: bin picking, seeds
    # 0-32 at 0c53378, first attempts' grasp-angle errors 3-16 deg (10 misplaced rods
    # against 3); at 33ebf58 (a rest before the first attempt only), seeds 0-49: 0.96 deg
    # mean on first attempts, 2.74 on retries (session 7: 0.93 / 1.25).
    calibration_time: float = 0.06  # [s]
    drop_height: float = 0.12  # release height of unknown parts above the drop bin floor
    place_clearance: float = 0.003  # release the rod this far above its seat
    # When a plan becomes available: acquisition end + the planner's processing time.
    # "budget": the fixed budget below unless the measured time exceeds it (then the
    # measured one, logged as an overrun): deterministic runs; a plan that gives the
    # modelled time of its work (``work_model_s``: the antipodal sampler, far above the
    # budget) takes that instead of its measured time, deterministic as well.
    # "measured": always the measured time (honest to the last microsecond, not
    # reproducible).
    planner_latency: str = "budget"
    planner_latency_budget: float = 0.05  # [s]
    # Inner grasps: when no valid pose remains (the run would end ``no_valid_pose``) while
    # parts are left, up to this many rearrangements: the next image is planned for an
    # outer grasp (``rearrange_pose``), the part is lifted, lowered over the bin's centre
    # turned by a quarter turn and released there, and picking goes on with a new image
    # (CycleRecord.kind "rearrange").  0: off (the run ends).
    max_rearrangements: int = 0
    rearrange_release_height: float = 0.08  # G above the bin floor at the release [m]

    def __post_init__(self) -> None:
        if self.mode not in ("known", "unknown"):
            raise SupervisorConfigError(f"mode must be 'known' or 'unknown', got {self.mode!r}")
        if self.grasp not in ("inner", "outer"):
            raise SupervisorConfigError(f"grasp must be 'inner' or 'outer', got {self.grasp!r}")
        if not (isinstance(self.max_cycles, int) and self.max_cycles >= 1):
            raise SupervisorConfigError(f"max_cycles must be an int >= 1, got {self.max_cycles!r}")
        if not (isinstance(self.max_retries, int) and self.max_retries >= 0):
            raise SupervisorConfigError(f"max_retries must be an int >= 0, got "
                                        f"{self.max_retries!r}")
        if not (isinstance(self.max_rearrangements, int) and self.max_rearrangements >= 0):
            raise SupervisorConfigError(f"max_rearrangements must be an int >= 0, got "
                                        f"{self.max_rearrangements!r}")
        if self.max_rearrangements and self.grasp != "inner":
            raise SupervisorConfigError("max_rearrangements must be 0 for outer grasps (a "
                                        "rearrangement is an outer grasp for an inner-grasp "
                                        f"cell), got {self.max_rearrangements}")
        if not (isinstance(self.estimation_delay, int | float)
                and 0.0 <= self.estimation_delay < self.estimation_timeout):
            raise SupervisorConfigError("estimation_delay must be a number in [0, "
                                        f"estimation_timeout), got {self.estimation_delay!r}")
        for name in ("grasp_timeout", "release_time", "collision_force", "estimation_timeout",
                     "view_margin", "drop_height", "planner_latency_budget",
                     "abort_settle_time", "calibration_time", "rearrange_release_height"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise SupervisorConfigError(f"{name} must be a finite number > 0, got {value!r}")
        if self.planner_latency not in ("budget", "measured"):
            raise SupervisorConfigError("planner_latency must be 'budget' or 'measured', got "
                                        f"{self.planner_latency!r}")
        if len(self.home_q) != 6:
            raise SupervisorConfigError("home_q must be 6 joint angles [rad]")
        if self.standby_q is not None and (
                len(self.standby_q) != 6
                or not all(isinstance(v, int | float) and math.isfinite(v)
                           for v in self.standby_q)):
            raise SupervisorConfigError("standby_q must be None or 6 finite joint angles "
                                        f"[rad], got {self.standby_q!r}")
        if self.known_mass is not None and not (isinstance(self.known_mass, int | float)
                                                and math.isfinite(self.known_mass)
                                                and self.known_mass > 0):
            raise SupervisorConfigError(f"known_mass must be None or a finite mass > 0 [kg], "
                                        f"got {self.known_mass!r}")
        if not (isinstance(self.entangled_load_margin, int | float)
                and math.isfinite(self.entangled_load_margin) and self.entangled_load_margin >= 0):
            raise SupervisorConfigError(f"entangled_load_margin must be a finite number >= 0, "
                                        f"got {self.entangled_load_margin!r}")


@dataclass(frozen=True)
class EstimateInfo:
    """What the inertial chain tells the supervisor each cycle (known mode)."""

    switch: bool = False  # SkldSwitch: J_KL below its threshold
    J_KL: float = math.inf  # symmetric KL divergence (Eq. 7)
    consistent: bool = False  # physically consistent estimate
    # the estimate's invariant features f_o = [m, I1, I2, I3] [kg, kg m^2] and their std
    features: tuple[float, ...] = ()
    features_std: tuple[float, ...] = ()
    # (the chosen pose hypothesis X_GO is read from InertialPose only when placing:
    # SupervisorInputs.X_GO)


@dataclass(frozen=True)
class GraspPlan:
    """The planned grasp of the current pick attempt (the supervisor's ``grasp_plan``)."""

    seq: int = 0  # counts approach starts (0: none yet)
    X_WG: np.ndarray | None = None  # the planned gripper pose at the grasp (4x4) [m]


@dataclass(frozen=True)
class Step:
    """One entry of the robot's queue: a joint target or a gripper command."""

    phase: Phase
    target: JointTarget | None = None  # wait for the OTG to reach it
    gripper_close: bool | None = None  # set the valve and wait for the jaws to settle
    wait: bool = True  # False: set the valve and go on (the jaws move during what follows)


@dataclass(frozen=True)
class SupervisorState:
    phase: Phase = Phase.START
    phase_t0: float = 0.0
    queue: tuple[Step, ...] = ()
    active: Step | None = None
    active_t0: float = 0.0
    seq: int = 0  # last OTG target sequence number sent
    target: JointTarget | None = None
    gripper_close: bool = False
    # vision lane
    vision: VisionPhase = VisionPhase.IDLE
    vision_t0: float = 0.0
    acquire_request: int = 0
    kinect_seq_seen: int = 0
    plan_request: int = 0
    plan_ready_t: float = math.inf  # when the pending plan becomes available [s]
    plan: object | None = None  # the BestPose in use / pending
    plan_acquired_t: float = 0.0
    latency_overruns: int = 0  # plans slower than the latency budget
    grasp_plan: GraspPlan = GraspPlan()  # the plan of the approach under way (kept after
    # ``plan`` is cleared at its start)
    # estimation lane
    estimation_active: bool = False
    estimation_pending: bool = False  # the transfer started; estimation starts after a delay
    estimation_reset: int = 0
    transfer_t0: float = math.nan
    switched: bool = False
    X_GO_est: np.ndarray | None = None
    X_GO_true_est: np.ndarray | None = None  # the true grasp when it was estimated (log)
    # bookkeeping
    cycle: CycleRecord = field(default_factory=lambda: CycleRecord(index=0))
    records: tuple[CycleRecord, ...] = ()
    phases: tuple[PhaseRecord, ...] = ()
    consecutive_failures: int = 0
    # images whose plan found no pose while the robot was busy elsewhere (carrying,
    # placing, retreating): dropped at once for a new image, counted as failures when
    # the robot next takes a plan
    early_no_pose: int = 0
    calibrated: bool = False  # known mode: rested for the calibration since the last failure
    abort_release_t: float = math.inf  # when a failed attempt's release began [s]
    successes: int = 0
    # rearrangements (SupervisorConfig.max_rearrangements): the next plan is an outer grasp
    # of the rearrangement planner (its own request counter); how many were started; no
    # image is taken before this time (a released part settling in the bin) [s]
    rearrange: bool = False
    rearrangements: int = 0
    rearrange_request: int = 0
    no_image_before: float = -math.inf
    end: EndReason = EndReason.RUNNING
    grasped_part: str = ""
    # (p_WG [m], {part: origin in W [m]}) at the grasp: the held part is the one that rises
    # with G during the depart (ground truth, for the log only)
    grasp_snapshot: tuple | None = None
    # the same at the depart's end: the part carried to the drop bin is the one that moves
    # with G during the transfer (a neighbour flung up by the depart can rise further
    # with G than the held part and be taken for it; it falls back into the bin)
    depart_snapshot: tuple | None = None
    # the F/T wrench (force, torque in S) at rest at the pre-grasp pose (the OTG target
    # seq that ends there), and the held part's COM offset from G (horizontal, W) it gives
    pregrasp_seq: int = -1
    # how far the jaw tips go beyond the planned pose's reference point (the surface the
    # depth image saw) along z_G [m] (inner grasps: the depth prior of the hole's centre)
    jaw_insertion: float = math.nan
    wrench_ref: np.ndarray | None = None
    drop_shift: np.ndarray | None = None
    f_ref: np.ndarray | None = None  # F/T force at the approach start, for collisions
    place_target: np.ndarray | None = None  # X_WO the part is placed at (4x4)

    def __deepcopy__(self, memo):
        # Drake clones abstract state at every update; this state is never mutated in place
        # (updates build a new one with dataclasses.replace), so a clone may share it.
        return self
