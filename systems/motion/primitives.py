"""Motion primitives (approach, close, depart, transfer, place, open, retreat) as data.

Each primitive is a pure function of poses and the current configuration that returns a
``Primitive``: joint waypoints (from the analytic IK) for the OTG, and/or a gripper
command.  Straight-line primitives (approach, depart, place, retreat) split the Cartesian
segment of G into pieces short enough that G stays within ``line_tol`` of the line;
consecutive waypoints keep the IK branch of the previous one.  The supervisor sequences
the primitives: it sends the next waypoint when ``target_reached`` rises
(``Primitive.targets``).

Blending (``PrimitiveConfig.blend``): the OTG passes through the intermediate waypoints
without stopping.  The pass-through joint velocity at a waypoint is the line's joint
tangent dq/dl there (from the IK at l +- 0.1 mm) times a speed along the line taken from a
trapezoidal profile whose speed and acceleration are ``blend_share`` of what the joint
limits allow along the line.  Each blended piece is planned exactly as the OTG will run it
(from the previous waypoint's p, v, a = 0) and split further until G stays within
``line_tol`` of the line and moves forward along it.  The approach's joint move reaches the
pre-grasp pose already moving down the approach line (``pregrasp_speed``), the transfer
reaches the pre-place pose moving down the place line (``preplace_speed``), and the depart
leaves its top moving up (``depart_speed``) into the transfer.  A pass-through target that
gets no successor is braked to rest by the OTG (``OtgPlanner.pass_through_grace``).

Poses: the planner's gripper pose X_WG_pick has G on the picked surface, z_G along the
camera axis (world -z, ``R_WG = RotZ(phi) RotX(pi)``); the approach ends ``d_grasp`` below
it along z_G.  The place pose X_WG_place is where G must be when the part is released.
"""

import enum
from dataclasses import dataclass, field

import numpy as np

from models.specs import GRIPPER
from systems.motion.excitation import ExcitationParams
from systems.motion.ik import UnreachablePoseError, solve_ik_gripper
from systems.motion.kinematics import fk_gripper, make_pose, rot_z
from systems.motion.otg_core import JointTarget, MotionLimits, target_state_fits
from systems.motion.path import JointPath, path_limits, reachable_speed

R_DOWN = np.diag([1.0, -1.0, -1.0])  # RotX(pi): z_G along world -z


class GripperCommand(enum.Enum):
    NONE = "none"
    CLOSE = "close"
    OPEN = "open"


class PrimitiveConfigError(ValueError):
    """A primitive parameter (height, depth, speed) has the wrong sign or size."""


@dataclass
class PrimitiveConfig:
    """Geometry of the primitives (YAML-loadable with ``yaml_load_typed``)."""

    pregrasp_height: float = 0.10  # start of the approach above X_WG_pick [m]
    depth_clearance: float = 0.003  # stay this far short of the planned d_a [m]
    depart_height: float = 0.12  # lift after the grasp [m]
    preplace_height: float = 0.06  # start of the place descent above X_WG_place [m]
    retreat_height: float = 0.10  # lift after the release [m]
    line_tol: float = 1e-3  # max deviation of G from a straight-line primitive [m]
    blend: bool = True  # pass through intermediate waypoints (False: rest-to-rest)
    blend_share: float = 0.8  # share of the line speed/acceleration the joints allow [-]
    pregrasp_speed: float = 0.5  # G's speed down the approach line at the pre-grasp [m/s]
    preplace_speed: float = 0.5  # G's speed down the place line at the pre-place [m/s]
    depart_speed: float = 0.5  # G's speed up at the top of the depart [m/s]
    retreat_speed: float = 0.5  # G's speed up at the top of the retreat [m/s]
    path_knot_spacing: float = 0.01  # IK knots of a blended line's joint path [m]
    # (assumed) share of the RX60's v, a, j for the transfer of a part held by friction.
    # Measured on the slow full known cycle (4 rods, seed 0): at 1.0 no rod was seated in
    # 3 attempts (2 slipped off the inner grasp in the transfer, the first also on main;
    # 1 misplaced 4.8 mm), at 0.7 and 0.5 the 2nd attempt was seated (0.6 / 2.0 mm).
    transfer_limit_scale: float = 0.7

    def __post_init__(self):
        self.validate()

    def validate(self) -> None:
        for name in ("pregrasp_height", "depart_height", "preplace_height", "retreat_height",
                     "line_tol"):
            if not getattr(self, name) > 0:
                raise PrimitiveConfigError(f"primitive {name} must be > 0 (metres or m/s)")
        if self.depth_clearance < 0:
            raise PrimitiveConfigError("primitive depth_clearance [m] must be >= 0")
        for name in ("pregrasp_speed", "preplace_speed", "depart_speed", "retreat_speed"):
            if not getattr(self, name) >= 0:
                raise PrimitiveConfigError(f"primitive {name} [m/s] must be >= 0")
        if not 0.0 < self.transfer_limit_scale <= 1.0:
            raise PrimitiveConfigError("primitive transfer_limit_scale [-] must be in (0, 1]")
        if not self.path_knot_spacing > 0:
            raise PrimitiveConfigError("primitive path_knot_spacing [m] must be > 0")
        if not 0.0 < self.blend_share <= 1.0:
            raise PrimitiveConfigError("primitive blend_share [-] must be in (0, 1]")


@dataclass(frozen=True)
class Waypoint:
    q: np.ndarray  # (6,) [rad]
    v: np.ndarray  # (6,) via velocity [rad/s], zero at the end of a primitive
    X_WG: np.ndarray  # (4, 4) pose of G at q
    a: np.ndarray | None = None  # (6,) acceleration at q [rad/s^2] (None: zero)
    path: JointPath | None = None  # blended line: the OTG follows this path to q


@dataclass(frozen=True)
class Primitive:
    name: str
    waypoints: list[Waypoint] = field(default_factory=list)
    gripper: GripperCommand = GripperCommand.NONE
    excitation: ExcitationParams | None = None
    straight: bool = False  # Cartesian straight line: pieces are straight joint moves
    limit_scale: float = 1.0  # the OTG plans the joint moves with this share of the limits
    # G's speed [m/s] along the next line at the end (a transfer: the place line's entry
    # speed, ``preplace_speed`` unless lowered to fit ``limit_scale`` of the limits)
    speed_end: float = 0.0

    @property
    def q_end(self) -> np.ndarray | None:
        return self.waypoints[-1].q if self.waypoints else None

    def targets(self, seq0: int) -> list[JointTarget]:
        """OTG targets, sequence numbers seq0, seq0 + 1, ..."""
        return [JointTarget.along(w.path, seq0 + i) if w.path is not None else
                JointTarget.position(w.q, seq0 + i, w.v, self.excitation, self.straight, w.a,
                                     self.limit_scale)
                for i, w in enumerate(self.waypoints)]


def _cfg(cfg: PrimitiveConfig | None) -> PrimitiveConfig:
    cfg = PrimitiveConfig() if cfg is None else cfg
    cfg.validate()
    return cfg


def advance(targets: list[JointTarget], index: int, otg_state) -> int:
    """Sequencing helper for the supervisor: the index of the target to send next, given
    the OTG's status (``OtgState``) while ``targets[index]`` is on its input;
    ``len(targets)`` when the last one has been reached."""
    if index >= len(targets):
        return index
    if otg_state.reached and otg_state.seq_accepted == targets[index].seq:
        return index + 1
    return index


def gripper_pose(p_WG, phi: float) -> np.ndarray:
    """X_WG with G at p_WG, z_G along world -z and the jaw axis x_G at angle phi."""
    return make_pose(rot_z(phi) @ R_DOWN, np.asarray(p_WG, dtype=float))


def _ik(X_WG: np.ndarray, q_ref: np.ndarray, what: str, along: bool = False) -> np.ndarray:
    """The IK solution for X_WG nearest q_ref; ``along``: a point of a line followed from
    q_ref, which stays on q_ref's branch (no preference for wrist room, which would make
    the wrist flip mid-line where J4 or J6 comes near its limit)."""
    res = solve_ik_gripper(X_WG, q_ref, wrist_room=not along)
    if not res.ok:
        p = np.round(X_WG[:3, 3], 4).tolist()
        raise UnreachablePoseError(f"{what} at p_WG = {p} m: {res.status.value}: {res.message}")
    return res.q


def joint_line_deviation(q0: np.ndarray, q1: np.ndarray, X0: np.ndarray,
                         X1: np.ndarray, n: int = 21) -> float:
    """Largest distance of G from the segment X0 -> X1 while q moves linearly q0 -> q1."""
    p0, p1 = X0[:3, 3], X1[:3, 3]
    d = p1 - p0
    dd = float(d @ d)
    worst = 0.0
    for s in np.linspace(0.0, 1.0, n):
        p = fk_gripper(q0 + s * (q1 - q0))[:3, 3]
        u = 0.0 if dd == 0 else np.clip((p - p0) @ d / dd, 0.0, 1.0)
        worst = max(worst, float(np.linalg.norm(p - p0 - u * d)))
    return worst


_LIMITS = MotionLimits.from_spec()


def _line_pose(X_start: np.ndarray, X_end: np.ndarray, s: float) -> np.ndarray:
    return make_pose(X_end[:3, :3], X_start[:3, 3] + s * (X_end[:3, 3] - X_start[:3, 3]))


def _tangent(X_start, X_end, s: float, q: np.ndarray, what: str, h: float = 1e-4):
    """dq/dl [rad/m] of the line's IK at the fraction s (l: metres along the line)."""
    length = float(np.linalg.norm(X_end[:3, 3] - X_start[:3, 3]))
    ds = min(h / length, 0.5)
    s0, s1 = max(0.0, s - ds), min(1.0, s + ds)
    q0 = _ik(_line_pose(X_start, X_end, s0), q, what, along=True)
    q1 = _ik(_line_pose(X_start, X_end, s1), q, what, along=True)
    return (q1 - q0) / ((s1 - s0) * length)


def _refuse_branch_change(l, qs, dq, what: str) -> None:
    """Raise ``UnreachablePoseError`` if the knots' IK changes branch between two knots (a
    joint steps far more than its tangents allow: a wrist flip or a 2 pi turn of J4/J6,
    where the branch followed would leave the joint limits).  A spline through such knots
    turns the wrist by ~pi within one knot interval."""
    for i in range(len(l) - 1):
        h = l[i + 1] - l[i]
        step = np.abs(qs[i + 1] - qs[i])
        bound = 10.0 * h * np.maximum(np.abs(dq[i]), np.abs(dq[i + 1])) + 0.05
        bad = np.nonzero(step > bound)[0]
        if bad.size:
            j = int(bad[0])
            raise UnreachablePoseError(
                f"{what}: the line's IK changes branch between {l[i]:.4g} and "
                f"{l[i + 1]:.4g} m along it (J{j + 1} steps {step[j]:.3g} rad, its tangents "
                f"allow {bound[j]:.3g}): the branch followed leaves the joint limits")


def line_path(X_start: np.ndarray, X_end: np.ndarray, q_start: np.ndarray,
              cfg: PrimitiveConfig, what: str, v_start: float = 0.0,
              v_end: float = 0.0) -> JointPath:
    """The joint path of the straight segment X_start -> X_end (same rotation) from
    q_start's IK branch: knots every ``path_knot_spacing``, entered at ``v_start`` and left
    at ``v_end`` [m/s] (both capped by the path's speed limit)."""
    length = float(np.linalg.norm(X_end[:3, 3] - X_start[:3, 3]))
    n = max(2, int(np.ceil(length / cfg.path_knot_spacing)) + 1)
    ss = np.linspace(0.0, 1.0, n)
    qs, q = [], np.asarray(q_start, dtype=float)
    for s in ss:
        q = _ik(_line_pose(X_start, X_end, s), q, what, along=True)
        qs.append(q)
    dq = [_tangent(X_start, X_end, s, q, what) for s, q in zip(ss, qs)]
    _refuse_branch_change(ss * length, qs, dq, what)
    lim = path_limits(ss * length, qs, dq, _LIMITS.v_max, _LIMITS.a_max, _LIMITS.j_max,
                      cfg.blend_share)
    # entry and exit speeds from (to) which a stop (start) fits into 80 % of the line:
    # the 1-D profile then never overshoots the line's end or starts backwards
    v_fit = min(lim[0], reachable_speed(0.8 * length, lim[1], lim[2]))
    return JointPath(ss * length, qs, dq, *lim, min(v_start, v_fit), min(v_end, v_fit))


def path_line_deviation(path: JointPath, X_start: np.ndarray, X_end: np.ndarray) -> float:
    """Largest distance of G from the segment X_start -> X_end along the spline q(l)."""
    p0, d = X_start[:3, 3], X_end[:3, 3] - X_start[:3, 3]
    worst = 0.0
    for q in path.eval(path.dense(8)):
        p = fk_gripper(q)[:3, 3]
        u = np.clip((p - p0) @ d / (d @ d), 0.0, 1.0)
        worst = max(worst, float(np.linalg.norm(p - p0 - u * d)))
    return worst


def line_start_velocity(X_start: np.ndarray, X_end: np.ndarray, q_start: np.ndarray,
                        speed: float, cfg: PrimitiveConfig | None = None,
                        what: str = "line") -> tuple[np.ndarray, np.ndarray]:
    """(v, a): the joint velocity [rad/s] and acceleration [rad/s^2] with which to arrive
    at q_start for G to enter the line X_start -> X_end at ``speed`` [m/s] (capped by the
    line path's limit), i.e. the start state of ``line_path``; zeros without blending."""
    cfg = _cfg(cfg)
    if not cfg.blend or speed <= 0:
        return np.zeros(6), np.zeros(6)
    path = line_path(X_start, X_end, q_start, cfg, what, v_start=speed)
    _, v, a = path.state(0.0, path.speed_start, 0.0)
    return v, a


def _line_primitive(name: str, X_start, X_end, q_start, cfg: PrimitiveConfig,
                    v_start: float = 0.0, v_end: float = 0.0) -> Primitive:
    if not cfg.blend:
        return Primitive(name, line_waypoints(X_start, X_end, q_start, cfg, name),
                         straight=True)
    path = line_path(X_start, X_end, q_start, cfg, name, v_start, v_end)
    q, v, a = path.state(path.length, path.speed_end, 0.0)
    return Primitive(name, [Waypoint(q, v, X_end, a, path)], straight=True)


def _chord_waypoints(X_start, X_end, q_start, cfg, what):
    """(fractions s, waypoints at rest): split until each straight joint move keeps G within
    line_tol of the line (the deviation grows with the square of the piece length)."""
    ss: list[float] = []
    wps: list[Waypoint] = []
    s0, q0, X0 = 0.0, np.asarray(q_start, dtype=float), X_start
    while s0 < 1.0 - 1e-12:
        s1 = 1.0
        while True:
            X1 = _line_pose(X_start, X_end, s1)
            q1 = _ik(X1, q0, what, along=True)
            if joint_line_deviation(q0, q1, X0, X1) <= cfg.line_tol or s1 - s0 < 1e-3:
                break
            s1 = s0 + 0.5 * (s1 - s0)
        ss.append(s1)
        wps.append(Waypoint(q1, np.zeros(6), X1))
        s0, q0, X0 = s1, q1, X1
    return ss, wps


def line_waypoints(X_start: np.ndarray, X_end: np.ndarray, q_start: np.ndarray,
                   cfg: PrimitiveConfig, what: str) -> list[Waypoint]:
    """Rest-to-rest waypoints along the straight segment X_start -> X_end (same rotation),
    excluding the start.  Each piece is a straight joint-space move (the OTG's phase
    synchronisation), split until G deviates from the line by at most ``cfg.line_tol``
    (the deviation grows with the square of the piece length)."""
    return _chord_waypoints(X_start, X_end, q_start, cfg, what)[1]


def _shift(X: np.ndarray, dz_W: float) -> np.ndarray:
    Y = X.copy()
    Y[2, 3] += dz_W
    return Y


def approach(X_WG_pick: np.ndarray, d_a: float, q_now: np.ndarray,
             cfg: PrimitiveConfig | None = None) -> tuple[Primitive, Primitive]:
    """(joint move to the pre-grasp pose, straight line along z_G to the grasp depth)."""
    cfg = _cfg(cfg)
    if not d_a > cfg.depth_clearance:
        raise PrimitiveConfigError(f"approach depth d_a = {d_a} m must exceed the clearance "
                                   f"{cfg.depth_clearance} m")
    z_G = X_WG_pick[:3, 2]
    d_grasp = min(d_a - cfg.depth_clearance, GRIPPER.jaw_size[2])
    X_pre = X_WG_pick.copy()
    X_pre[:3, 3] -= cfg.pregrasp_height * z_G
    X_grasp = X_WG_pick.copy()
    X_grasp[:3, 3] += d_grasp * z_G
    q_pre = _ik(X_pre, q_now, "pre-grasp pose")
    v_pre, a_pre = line_start_velocity(X_pre, X_grasp, q_pre, cfg.pregrasp_speed, cfg,
                                       "approach")
    first = Waypoint(q_pre, v_pre, X_pre, a_pre)
    return Primitive("approach_joint", [first]), _line_primitive(
        "approach", X_pre, X_grasp, q_pre, cfg, v_start=cfg.pregrasp_speed)


def close() -> Primitive:
    return Primitive("close", gripper=GripperCommand.CLOSE)


def open_gripper() -> Primitive:
    return Primitive("open", gripper=GripperCommand.OPEN)


def vertical(name: str, X_WG_now: np.ndarray, q_now: np.ndarray, height: float,
             cfg: PrimitiveConfig | None = None, v_end: float = 0.0) -> Primitive:
    """Straight up by ``height`` (world +z) from rest, leaving the top at ``v_end`` [m/s]."""
    cfg = _cfg(cfg)
    X_up = _shift(X_WG_now, height)
    return _line_primitive(name, X_WG_now, X_up, q_now, cfg, v_end=v_end)


def depart(X_WG_now, q_now, cfg: PrimitiveConfig | None = None) -> Primitive:
    """Straight up from the pick pose; leaves the top moving up (``depart_speed``)."""
    cfg = _cfg(cfg)
    return vertical("depart", X_WG_now, q_now, cfg.depart_height, cfg, cfg.depart_speed)


def retreat(X_WG_now, q_now, cfg: PrimitiveConfig | None = None,
            along_tool: bool = False) -> Primitive:
    """Straight up from the release pose; leaves the top moving up (``retreat_speed``):
    the OTG brakes if the next approach does not follow at once.  With ``along_tool`` the
    line runs back along -z_G (``retreat_height`` long) instead of world +z: jaws released
    in a hole they entered tilted (a feeder place that levels a rod held tilted) come out
    along their own axis; straight up, their cross-section in the hole's plane would move
    sideways by tan(tilt) per metre and drag the part up with them."""
    cfg = _cfg(cfg)
    if not along_tool:
        return vertical("retreat", X_WG_now, q_now, cfg.retreat_height, cfg,
                        cfg.retreat_speed)
    X_back = np.array(X_WG_now, dtype=float)
    X_back[:3, 3] -= cfg.retreat_height * X_back[:3, 2]
    return _line_primitive("retreat", X_WG_now, X_back, q_now, cfg, v_end=cfg.retreat_speed)


def transfer(X_WG_place: np.ndarray, q_now: np.ndarray,
             excitation: ExcitationParams | None = None,
             cfg: PrimitiveConfig | None = None) -> Primitive:
    """One time-optimal joint move to the pre-place pose (with or without excitation),
    arriving there moving down the place line (``preplace_speed``)."""
    cfg = _cfg(cfg)
    X_pre = _shift(X_WG_place, cfg.preplace_height)
    q_pre = _ik(X_pre, q_now, "pre-place pose")

    # the place line's joint path (its geometry does not depend on the entry speed): the
    # arrival state at a lower speed is its state there (as line_start_velocity's)
    path = (line_path(X_pre, X_WG_place, q_pre, cfg, "place", v_start=cfg.preplace_speed)
            if cfg.blend and cfg.preplace_speed > 0 else None)

    def arrival(speed):
        if path is None or speed <= 0:
            v, a = np.zeros(6), np.zeros(6)
        else:
            _, v, a = path.state(0.0, min(speed, path.speed_start), 0.0)
        target = JointTarget.position(q_pre, 0, v, excitation, False, a,
                                      cfg.transfer_limit_scale)
        return v, a, target_state_fits(_LIMITS, target)

    speed = cfg.preplace_speed
    v_pre, a_pre, fits = arrival(speed)
    if not fits:  # the entry speed does not fit the transfer's (scaled) limits: lower it
        lo, hi = 0.0, speed
        for _ in range(12):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if arrival(mid)[2] else (lo, mid)
        speed = lo
        v_pre, a_pre, _ = arrival(speed)
    name = "transfer_excited" if excitation is not None else "transfer"
    return Primitive(name, [Waypoint(q_pre, v_pre, X_pre, a_pre)], excitation=excitation,
                     limit_scale=cfg.transfer_limit_scale, speed_end=speed)


def place(X_WG_place: np.ndarray, q_now: np.ndarray,
          cfg: PrimitiveConfig | None = None, v_start: float | None = None) -> Primitive:
    """Straight down from the pre-place pose to X_WG_place, entered at ``v_start`` [m/s]
    (default ``preplace_speed``; pass the transfer's ``speed_end``)."""
    cfg = _cfg(cfg)
    X_pre = _shift(X_WG_place, cfg.preplace_height)
    return _line_primitive("place", X_pre, X_WG_place, q_now, cfg,
                           v_start=cfg.preplace_speed if v_start is None else v_start)


def place_pose_from_grasp(X_WO_target: np.ndarray, X_GO: np.ndarray) -> np.ndarray:
    """X_WG_place that puts the object (grasped at X_GO) at X_WO_target."""
    R, p = X_GO[:3, :3], X_GO[:3, 3]
    X_OG = make_pose(R.T, -R.T @ p)
    return X_WO_target @ X_OG
