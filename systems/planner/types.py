"""Data types of the gripper-pose planner (paper Sec. II, Algorithm 1).

Conventions (see ``models/specs.py``):
  * Depth images are in metres along the camera's view axis (camera frame C, Drake
    convention: x right, y down in the image, z = view axis).  NaN, +-inf and 0 are
    invalid pixels ("no data") and are never treated as surfaces.
  * Pixel coordinates: ``u`` = column, ``v`` = row, pixel centres at integers.
  * The gripper approaches along C's z axis.  ``phi`` [rad] is the angle of the jaw
    (closing) axis G_x in the image plane, measured from C_x towards C_y, so
    ``R_CG = RotZ(phi)`` and G_z = C_z (the view direction).  A parallel gripper is
    symmetric under phi -> phi + pi, so phi is reported in (-pi/2, pi/2].  With the cell's
    Kinect (R_WC = RotX(pi)) the jaw axis in the world points at yaw -phi.
  * ``X_WG`` puts G (the centre between the jaw tips) at the reference surface point:
    the object's top at the grasp centre (outer grasps) or the rim level of the hole
    (inner grasps).  ``d_a`` is how far the jaw tips may travel beyond it along G_z
    (paper Fig. 4); ``approach_depth`` = the recommended travel (<= d_a, palm-checked), and
    ``X_WG_grasp`` is ``X_WG`` moved by ``approach_depth`` along G_z.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

import numpy as np
from pydrake.math import RigidTransform

from models.specs import GRIPPER, KINECT


class PlannerInputError(ValueError):
    """A planner configuration value is out of range or malformed."""


class PlannerTypeError(TypeError):
    """A planner configuration value has the wrong type."""


class GraspMode(enum.Enum):
    OUTER = "outer"  # maxima of C: high regions with low surroundings, jaws close from outside
    INNER = "inner"  # minima of C: closed jaws enter a hole and open against its wall


class PlanStatus(enum.Enum):
    FOUND = "found"
    NO_CANDIDATE = "no_candidate"
    INVALID_INPUT = "invalid_input"
    NOT_REQUESTED = "not_requested"  # LeafSystem only: no plan has been requested yet


class Verdict(enum.Enum):
    """Outcome of evaluating one hypothesis (a maximum or minimum of C)."""

    ACCEPTED = "accepted"
    NO_DATA = "no_data"  # too few valid pixels at the centre or in a footprint
    FLAT = "flat"  # no height step between centre and surroundings
    TOO_WIDE = "too_wide"  # object wider than the open jaws, or hole wall out of reach
    TOO_NARROW = "too_narrow"  # object thinner than the closed jaws, or hole too small
    TWO_PARTS = "two_parts"  # outer grasp: the jaw strip spans a valley between two surfaces
    # that are not connected above it (two touching parts, not one object)
    OBLIQUE_CONTACT = "oblique_contact"  # outer grasp: the object's outline under a jaw is
    # more oblique to the closing axis than the pads' friction angle on the parts
    SWEEP_BLOCKED = "sweep_blocked"  # a separate obstacle between the jaws and the object
    APPROACH_TOO_SHALLOW = "approach_too_shallow"  # d_a <= epsilon_p
    PALM_COLLISION = "palm_collision"  # palm footprint hits something at every depth > eps
    OUTSIDE_ROI = "outside_roi"  # the refined grasp centre left the region of interest
    OPEN_HOLE = "open_hole"  # inner grasp: the low region is not enclosed by a wall (a gap)
    WALL_COLLISION = "wall_collision"  # palm or jaws would go below the container's wall tops
    # outside its interior at every depth > eps (params.container)
    THIN_WALL = "thin_wall"  # outer grasp: a wall narrower than params.thin_wall_width and
    # more than params.thin_wall_aspect times as tall as that (its thickness is unresolved)
    OFF_CENTRE = "off_centre"  # outer grasp: the visible object's centroid lies more than
    # params.max_lever from G along the jaws' long axis G_y (it would pivot in the jaws)


@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole intrinsics [px] and image size [px]."""

    fx: float
    fy: float
    cx: float
    cy: float
    width: int
    height: int

    def __post_init__(self) -> None:
        for name in ("fx", "fy", "cx", "cy"):
            value = getattr(self, name)
            if not isinstance(value, (int, float, np.floating, np.integer)):
                raise PlannerTypeError(f"intrinsics.{name} must be a number [px], got {value!r}")
            if not np.isfinite(value):
                raise PlannerInputError(f"intrinsics.{name} must be finite [px], got {value}")
        if self.fx <= 0 or self.fy <= 0:
            raise PlannerInputError(
                f"intrinsics fx, fy must be > 0 [px], got fx={self.fx}, fy={self.fy}")
        for name in ("width", "height"):
            value = getattr(self, name)
            if not isinstance(value, (int, np.integer)) or value <= 0:
                raise PlannerInputError(f"intrinsics.{name} must be a positive int [px], "
                                        f"got {value!r}")

    @staticmethod
    def kinect() -> CameraIntrinsics:
        """The cell's Kinect model (specs.KINECT), principal point at the image centre."""
        return CameraIntrinsics(KINECT.focal_px, KINECT.focal_px, (KINECT.width - 1) / 2.0,
                                (KINECT.height - 1) / 2.0, KINECT.width, KINECT.height)

    @staticmethod
    def from_camera_info(info) -> CameraIntrinsics:
        """From a Drake ``CameraInfo``."""
        return CameraIntrinsics(info.focal_x(), info.focal_y(), info.center_x(),
                                info.center_y(), info.width(), info.height())


@dataclass
class PlannerParams:
    """Tunable parameters of Algorithm 1.  Values marked (assumed) are not in the paper."""

    mode: GraspMode = GraspMode.OUTER
    epsilon_p: float = GRIPPER.epsilon_p  # min approach depth d_a of a valid pose [m]
    min_score: float = 0.004  # (assumed) min height step C of a hypothesis [m]
    max_hypotheses: int = 40  # (assumed) extrema of C evaluated at most
    max_poses: int = 1  # valid poses to collect (1 = Algorithm 1: stop at the first)
    suppression_radius: float = 0.015  # (assumed) local area deleted in C around a maximum [m]
    correlation_downsample: int = 2  # (assumed) C computed at 1/k resolution, evaluation at full
    line_fit: str = "ransac"  # "ransac" (paper) or "lstsq" (deterministic total least squares)
    refine_phi: bool = True  # refine the skeleton line by the structure's principal axis
    # Inner grasps: jaw angles tried (pi / n apart, from the skeleton's normal); the one
    # whose closed jaws reach deepest into the hole is taken (1 = the skeleton's normal)
    inner_phi_candidates: int = 12
    # Inner grasps: epsilon_p measured from the top of the wall beside each closed jaw (the
    # lower side's), not from z_ref (the annulus' 25 % quantile: on a tilted ring or next to
    # a taller neighbour it lies above the rim the jaws enter; results/b7/README.md)
    inner_rim_depth: bool = False
    skeleton_downsample: int = 1  # (assumed) skeleton at 1/q resolution (2: paper-like 20-30 px)
    ransac_iterations: int = 48  # (assumed)
    ransac_inlier_px: float = 1.0  # (assumed) inlier distance to the line [skeleton px]
    palm_clearance: float = 0.005  # (assumed) free space kept under the palm [m]
    depth_tolerance: float = 0.004  # (assumed) depth noise margin (~Kinect step at 1.09 m) [m]
    edge_jump: float = 0.008  # (assumed) depth jump between pixels that separates parts [m]
    min_valid_fraction: float = 0.3  # (assumed) valid pixels needed in a footprint [-]
    # Outer grasps: a valley in the jaw strip's height profile between the contacts deeper
    # than this below the lower of the surfaces on its two sides, where those surfaces are
    # not connected (within the window) at a level this far below the lower one, is a gap
    # between two touching parts: the angle is rejected (TWO_PARTS).  (assumed) 1.5 x
    # depth_tolerance, the noise margin; the notch between two 24 mm cylinders lying side by
    # side shows 7.4 mm at the Kinect's 1.85 mm pixels (the tests); None = no check
    strip_valley: float | None = 0.006
    # Outer grasps: reject a pose whose object outline under either jaw (the depth
    # gradient's direction at the contact) is more oblique to the closing axis than the
    # pads' friction angle on the parts, atan of the coefficient Drake combines from
    # gripper.friction and the parts' (diagrams.plant_config.combined_friction; 31.6 deg for
    # the cell's 0.8 pads on 0.5 parts) (OBLIQUE_CONTACT)
    contact_obliquity: bool = True
    # Outer grasps: the measured width (the band's extreme pixel centres b - a, plus one
    # pixel) plus this many pixels must fit in the opening.  The object's edges lie up to
    # a pixel beyond the extreme pixel centres that see it, so its true width is below
    # b - a + 2 px: with 1 the open jaws, centred between those pixels, clear it (a 65 mm
    # "width" at the 65 mm opening put a jaw on a rod that reached under it: session 13);
    # 0 accepts widths up to the opening.
    width_clearance_px: float = 1.0
    # The jaws' footprints at the final grasp centre checked over the whole image, as the
    # palm's (d_a the nearer of it and the window's), not only within the hypothesis'
    # window: the centring can move the grasp far enough that the far jaw's outer part
    # lies beyond the window, where a neighbour it lands on went unseen (results/session13)
    full_jaw_footprints: bool = True
    # Outer grasps: reject a wall (THIN_WALL) whose measured width is below thin_wall_width
    # while the jaws would span more than thin_wall_aspect times that width of it: from its
    # highest point between the open jaws down to the jaw tips (d_a, capped at the jaws'
    # length).  The Kinect's 1.85 mm pixels (3 frames averaged, despiked) show the 4 mm
    # upright legs of the angle steels and brackets 7.6-14.9 mm wide and ~30 mm tall
    # between the jaws: their thickness is not resolved, and the closed jaws stop at 5 mm,
    # so such grasps closed on air (session 14).  None = no check
    thin_wall_width: float | None = 0.016  # (assumed) [m]
    thin_wall_aspect: float = 2.0  # (assumed) [-]
    # Outer grasps: reject a pose whose lever (GraspPose.lever: the offset along G_y from G
    # to the centroid of the object's visible top surface, the connected region at the
    # grasped level, over the whole image) exceeds this [m]: the object's weight would
    # turn it in the jaws about the closing axis, which only the pads' torsional friction
    # resists (OFF_CENTRE).  None = no check (Algorithm 1); the cell sets it for unknown
    # objects (diagrams.outer_grasp.MAX_LEVER)
    max_lever: float | None = None
    # an OFF_CENTRE hypothesis is evaluated again at the object's centroid (then halfway
    # to it) along G_y, and the first of those accepted is taken (core._recentred)
    recentre: bool = True
    roi: tuple[int, int, int, int] | None = None  # u0, v0, u1, v1 [px], half-open; None = all
    # The container's interior, an axis-aligned box (lo_W, hi_W) in the world frame [m] (e.g.
    # models.bins.bin_interior_bounds()), hi_W[2] = its wall tops; needs the camera pose.
    # The palm and the jaws may go below the wall tops only inside the interior: their
    # rectangles are checked against it exactly (the depth image shows a thin, partly
    # invalid rim and steep inner faces, which the palm's depth check cannot be trusted on).
    container: tuple[tuple[float, float, float], tuple[float, float, float]] | None = None
    keep_debug: bool = False  # keep C, kernel and patches in the result
    random_seed: int = 0  # seeds RANSAC (each fit's draws: this seed and its point count)

    def __post_init__(self) -> None:
        if isinstance(self.mode, str):
            self.mode = GraspMode(self.mode)
        if not isinstance(self.mode, GraspMode):
            raise PlannerTypeError(f"mode must be a GraspMode or 'outer'/'inner', "
                                   f"got {self.mode!r}")
        for name in ("epsilon_p", "min_score", "suppression_radius", "palm_clearance",
                     "depth_tolerance", "edge_jump"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not np.isfinite(value) or value < 0:
                raise PlannerInputError(f"{name} must be a finite number >= 0 [m], got {value!r}")
        if self.strip_valley is not None and (
                not isinstance(self.strip_valley, (int, float))
                or not np.isfinite(self.strip_valley) or self.strip_valley <= 0):
            raise PlannerInputError(f"strip_valley must be a finite number > 0 [m] or None, "
                                    f"got {self.strip_valley!r}")
        if not (isinstance(self.width_clearance_px, (int, float))
                and not isinstance(self.width_clearance_px, bool)
                and np.isfinite(self.width_clearance_px) and self.width_clearance_px >= 0):
            raise PlannerInputError(f"width_clearance_px must be a finite number >= 0 [px], "
                                    f"got {self.width_clearance_px!r}")
        if self.max_lever is not None and (
                not isinstance(self.max_lever, (int, float)) or isinstance(self.max_lever, bool)
                or not np.isfinite(self.max_lever) or self.max_lever <= 0):
            raise PlannerInputError(f"max_lever must be a finite number > 0 [m] or None, "
                                    f"got {self.max_lever!r}")
        if self.thin_wall_width is not None and (
                not isinstance(self.thin_wall_width, (int, float))
                or isinstance(self.thin_wall_width, bool)
                or not np.isfinite(self.thin_wall_width) or self.thin_wall_width <= 0):
            raise PlannerInputError(f"thin_wall_width must be a finite number > 0 [m] or "
                                    f"None, got {self.thin_wall_width!r}")
        if not (isinstance(self.thin_wall_aspect, (int, float))
                and not isinstance(self.thin_wall_aspect, bool)
                and np.isfinite(self.thin_wall_aspect) and self.thin_wall_aspect > 0):
            raise PlannerInputError(f"thin_wall_aspect must be a finite number > 0 [-], "
                                    f"got {self.thin_wall_aspect!r}")
        if not isinstance(self.recentre, bool):
            raise PlannerTypeError(f"recentre must be a bool, got {self.recentre!r}")
        if not isinstance(self.full_jaw_footprints, bool):
            raise PlannerTypeError(f"full_jaw_footprints must be a bool, "
                                   f"got {self.full_jaw_footprints!r}")
        if not isinstance(self.contact_obliquity, bool):
            raise PlannerTypeError(f"contact_obliquity must be a bool, "
                                   f"got {self.contact_obliquity!r}")
        for name in ("max_hypotheses", "max_poses", "correlation_downsample",
                     "skeleton_downsample", "ransac_iterations", "inner_phi_candidates"):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                raise PlannerInputError(f"{name} must be an int >= 1, got {value!r}")
        seed = self.random_seed
        if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or seed < 0:
            raise PlannerInputError(f"random_seed must be an int >= 0, got {seed!r}")
        self.random_seed = int(self.random_seed)
        if self.line_fit not in ("ransac", "lstsq"):
            raise PlannerInputError(f"line_fit must be 'ransac' or 'lstsq', got {self.line_fit!r}")
        if not 0.0 <= self.min_valid_fraction <= 1.0:
            raise PlannerInputError(
                f"min_valid_fraction must be in [0, 1], got {self.min_valid_fraction!r}")
        if self.roi is not None:
            roi = tuple(self.roi)
            if len(roi) != 4 or not all(isinstance(x, (int, np.integer)) for x in roi):
                raise PlannerInputError(f"roi must be 4 ints (u0, v0, u1, v1) [px], got {roi!r}")
            if roi[2] <= roi[0] or roi[3] <= roi[1]:
                raise PlannerInputError(f"roi must have u1 > u0 and v1 > v0, got {roi!r}")
            self.roi = tuple(int(x) for x in roi)
        if self.container is not None:
            try:
                lo, hi = (np.asarray(c, dtype=float) for c in self.container)
            except (TypeError, ValueError) as error:
                raise PlannerInputError(f"container must be two 3-vectors (lo_W, hi_W) [m], "
                                        f"got {self.container!r}") from error
            if lo.shape != (3,) or hi.shape != (3,) or not (np.all(np.isfinite(lo))
                                                           and np.all(np.isfinite(hi))):
                raise PlannerInputError(f"container must be two finite 3-vectors (lo_W, hi_W) "
                                        f"[m], got {self.container!r}")
            if np.any(hi <= lo):
                raise PlannerInputError(f"container needs hi_W > lo_W on every axis [m], "
                                        f"got lo={lo.tolist()}, hi={hi.tolist()}")
            self.container = (tuple(lo.tolist()), tuple(hi.tolist()))


@dataclass(frozen=True)
class GraspPose:
    """One valid gripper pose {x_g, y_g, z_g, Phi} with d_a (conventions: module docstring)."""

    u: float  # grasp centre, pixel column [px]
    v: float  # grasp centre, pixel row [px]
    phi: float  # jaw axis angle about C_z, from C_x towards C_y, in (-pi/2, pi/2] [rad]
    z: float  # depth of the reference surface point along C_z [m]
    d_a: float  # free approach depth beyond the reference point (paper Fig. 4) [m]
    approach_depth: float  # recommended travel beyond the reference point, <= d_a [m]
    score: float  # value of the correlation extremum (height step) [m]
    width: float  # grasped width: object (outer) or hole at the contacts (inner) [m]
    p_CG: np.ndarray  # reference point in the camera frame [m]
    X_WG: RigidTransform | None  # at the reference point; None without a camera pose
    X_WG_grasp: RigidTransform | None  # moved by approach_depth along G_z
    clearance: float = float("nan")  # inner grasps: closed jaws to the hole's wall [m]
    # outer grasps: signed offset along G_y from G to the centroid of the object's visible
    # top surface (PlannerParams.max_lever) [m]; NaN for inner grasps
    lever: float = float("nan")

    def as_dict(self) -> dict:
        out = {"u": float(self.u), "v": float(self.v), "phi": float(self.phi),
               "z": float(self.z), "d_a": float(self.d_a),
               "approach_depth": float(self.approach_depth), "score": float(self.score),
               "width": float(self.width), "p_CG": [float(x) for x in self.p_CG]}
        if np.isfinite(self.clearance):
            out["clearance"] = float(self.clearance)
        if np.isfinite(self.lever):
            out["lever"] = float(self.lever)
        if self.X_WG is not None:
            out["X_WG"] = self.X_WG.GetAsMatrix4().tolist()
            out["X_WG_grasp"] = self.X_WG_grasp.GetAsMatrix4().tolist()
        return out


@dataclass(frozen=True)
class Hypothesis:
    """An evaluated extremum of C and what became of it."""

    u: float  # [px]
    v: float  # [px]
    score: float  # [m]
    verdict: Verdict
    phi: float = float("nan")  # [rad]
    d_a: float = float("nan")  # [m]


@dataclass
class PatchDebug:
    """What Fig. 3 shows for one hypothesis (all arrays in full-resolution pixels)."""

    origin: tuple[int, int]  # (u, v) of the patch's top-left pixel
    depth: np.ndarray  # depth patch [m]
    binary: np.ndarray  # thresholded structure (object for outer, hole for inner)
    skeleton: np.ndarray  # its topological skeleton
    line_point: np.ndarray  # (u, v) on the fitted line, patch coordinates [px]
    line_dir: np.ndarray  # unit direction of the line in pixels
    index: int = -1  # index of the hypothesis in PlanResult.hypotheses


@dataclass
class PlanDebug:
    """Intermediate results: C, the kernel, hypotheses and patches (paper Figs. 2, 3)."""

    correlation: np.ndarray  # C (height step, high = outer candidates), at 1/k resolution [m]
    origin: tuple[int, int]  # full-res (u, v) of S[0, 0]'s block corner
    downsample: int
    kernel: np.ndarray  # K'_G as used (at 1/k resolution)
    M_d: float  # global minimum depth [m]
    roi: tuple[int, int, int, int]
    patches: list[PatchDebug] = field(default_factory=list)


@dataclass
class PlanResult:
    status: PlanStatus
    poses: list[GraspPose] = field(default_factory=list)  # ranked, best first
    hypotheses: list[Hypothesis] = field(default_factory=list)
    message: str = ""
    correlation_s: float = 0.0  # correlation and extremum search [s]
    evaluation_s: float = 0.0  # evaluation of hypotheses [s]
    total_s: float = 0.0  # whole plan() call [s]
    correlation_cpu_s: float = 0.0  # CPU time of this thread in the correlation phase [s]
    evaluation_cpu_s: float = 0.0  # CPU time of this thread in the evaluation phase [s]
    debug: PlanDebug | None = None
    request_seq: int = 0  # LeafSystem: the request this result answers
    # a planner whose measured time varies with its random work (the antipodal sampler)
    # also gives the time its work takes on the reference machine, from a calibrated
    # model: the simulation's latency, so that a seed gives the same run [s]; None: none
    work_model_s: float | None = None

    def __deepcopy__(self, memo):
        """A result is never changed once it is latched (the LeafSystem replaces it whole),
        so Drake's state copies (one per 2 ms update step) share it instead of copying C,
        the hypotheses and the poses."""
        return self

    @property
    def best(self) -> GraspPose | None:
        return self.poses[0] if self.poses else None

    @property
    def cpu_s(self) -> float:
        """CPU time of the planning thread (correlation + evaluation) [s]."""
        return self.correlation_cpu_s + self.evaluation_cpu_s


@dataclass(frozen=True)
class BestPose:
    """The ``best_pose`` output of ``GripperPosePlanner``: the chosen pose with its status
    and the measured processing time of the plan that produced it."""

    status: PlanStatus
    pose: GraspPose | None  # None unless status is FOUND
    request_seq: int  # the request this answers (0 = none yet)
    total_s: float  # processing time of Algorithm 1 [s]
    correlation_s: float  # correlation and extremum search [s]
    evaluation_s: float  # hypothesis evaluation [s]
    message: str = ""
    cpu_s: float = 0.0  # CPU time of the planning thread [s]
    work_model_s: float | None = None  # PlanResult.work_model_s [s]

    def __deepcopy__(self, memo):  # immutable (frozen, its pose frozen): copies share it
        return self

    @staticmethod
    def from_result(result: PlanResult) -> BestPose:
        return BestPose(result.status, result.best, result.request_seq, result.total_s,
                        result.correlation_s, result.evaluation_s, result.message,
                        result.cpu_s, result.work_model_s)
