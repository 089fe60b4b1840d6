"""AntipodalPlanner: the point-cloud antipodal grasp sampler (``systems.planner.antipodal``,
the MIT Robotic Manipulation course's ``manipulation.clutter``) as a cell planner.

It has the ports and the ``BestPose`` output of ``GripperPosePlanner`` (depth image and
camera pose in, request-driven, processing time measured), so the supervisor does not know
which planner it has.  One plan (``plan_antipodal``):

1. the depth image -> world point cloud of the bin's interior above its floor, 5 mm voxels,
   normals towards the camera (``depth_to_cloud``, as in the benchmark);
2. candidates from ``GenerateAntipodalGraspCandidate`` until ``valid_wanted`` of them have
   a finite ``GraspCandidateCost`` with cloud points in the finger region (the package's
   notion of a valid grasp), capped by ``max_samples`` / ``max_time_s``; the lowest cost
   wins (``valid_wanted = 1``: the first valid grasp, the benchmark's setting);
3. the candidate -> ``GraspPose``: ``X_WG_grasp`` = the candidate's jaw-tip centre in our
   gripper frame G (z = approach, x = jaw axis); the reference point ``X_WG`` is moved back
   along G_z to the first cloud point between the jaws (where the tips reach the part),
   and ``d_a = approach_depth`` = that distance, the travel to the candidate (the package
   checks collisions at the candidate only, not along the approach).

Timing: ``correlation_*`` hold the point-cloud preprocessing, ``evaluation_*`` the sampling
(``PlanResult.cpu_s`` is their sum, like Algorithm 1's).  The package needs a plant with
a free gripper body; it lives in a private Diagram and Context of this system (a scratch
workspace: each candidate sets the body's pose, nothing carries over between plans).
Randomness: ``np.random.default_rng((random_seed, request))`` per request.

Latency in the simulation: the sampler's CPU time (190 ms median on the cached rod frames)
is far above the supervisor's 50 ms budget and varies from run to run by milliseconds,
which would make a seed's run depend on the machine's load.  So a plan also reports
``work_model_s``, the time of its work on this project's reference machine (2-core AMD
EPYC): ``CLOUD_S_PER_POINT`` per cloud point plus ``SAMPLE_S_PER_CANDIDATE`` per sampled
candidate (least squares on the medians of three timings of the 50 cached rod frames,
``results/session15/antipodal_cost.py``: median error 15 %, p90 40 %), and the
supervisor's "budget" latency uses it (``SupervisorConfig.planner_latency``).

Needs the optional ``bench`` extra (``pip install -e '.[bench]'``: the ``manipulation``
package); without it the constructor raises ``PlannerDependencyError``.
"""

from __future__ import annotations

import importlib.util
import math
import time
from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform

from models.specs import GRIPPER, GripperSpec
from systems.planner.core import checked_depth
from systems.planner.planner_system import RequestDrivenPlanner
from systems.planner.types import (
    CameraIntrinsics,
    GraspPose,
    Hypothesis,
    PlannerInputError,
    PlannerTypeError,
    PlanResult,
    PlanStatus,
    Verdict,
)

BENCH_EXTRA = "pip install -e '.[bench]'"
MIN_POINTS = 10  # fewer cloud points in the bin: nothing to grasp
# the latency model (module docstring; session 15 on the reference machine) [s]
CLOUD_S_PER_POINT = 1.42e-5
SAMPLE_S_PER_CANDIDATE = 2.84e-3


def work_model_s(points: int, samples: int) -> float:
    """The modelled time of a plan's work [s]: its cloud points and sampled candidates."""
    return CLOUD_S_PER_POINT * points + SAMPLE_S_PER_CANDIDATE * samples


class PlannerDependencyError(ImportError):
    """An optional dependency of a planner is not installed (names the extra)."""


def require_manipulation() -> None:
    """Raise ``PlannerDependencyError`` unless the ``manipulation`` package is importable."""
    if importlib.util.find_spec("manipulation") is None:
        raise PlannerDependencyError(
            "the antipodal planner needs the PyPI package 'manipulation' (the optional "
            f"'bench' extra): {BENCH_EXTRA}")


@dataclass
class AntipodalParams:
    """Parameters of the antipodal planner.  Values marked (assumed) are ours."""

    max_samples: int = 500  # (assumed, = the benchmark) candidates sampled per plan at most
    max_time_s: float = 30.0  # (assumed, = the benchmark) wall-time budget per plan [s]
    valid_wanted: int = 1  # valid candidates to collect; the lowest cost wins (1 = first)
    voxel: float = 0.005  # point-cloud voxel size [m]
    floor_margin: float = 0.003  # cloud points kept above the bin floor + this [m]
    random_seed: int = 0

    def __post_init__(self) -> None:
        for name in ("max_samples", "valid_wanted"):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                raise PlannerInputError(f"{name} must be an int >= 1, got {value!r}")
        for name in ("max_time_s", "voxel"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                raise PlannerInputError(f"{name} must be a finite number > 0, got {value!r}")
        if not isinstance(self.floor_margin, (int, float)) or not self.floor_margin >= 0:
            raise PlannerInputError(f"floor_margin must be a number >= 0 [m], "
                                    f"got {self.floor_margin!r}")


def bin_scene(gripper: GripperSpec = GRIPPER):
    """The package's scene: our free-floating gripper copy and the bins (the bin floor and
    walls are collision geometry there, not cloud points), as in the benchmark."""
    from models.bins import add_bins
    from systems.planner.antipodal import build_scene

    return build_scene(lambda plant, parser: add_bins(plant, parser), gripper)


def grasp_pose(X_WB: RigidTransform, cost: float, cloud_W: np.ndarray,
               intrinsics: CameraIntrinsics, X_WC: RigidTransform,
               gripper: GripperSpec = GRIPPER) -> GraspPose:
    """A package candidate (body frame B) as our ``GraspPose`` (see the module docstring)."""
    from systems.planner.antipodal import X_GB

    X_WG_grasp = X_WB @ X_GB.inverse()
    p_G = X_WG_grasp.inverse().multiply(cloud_W)  # (3, N)
    between = ((np.abs(p_G[0]) <= gripper.opening_max / 2.0)
               & (np.abs(p_G[1]) <= gripper.jaw_size[1] / 2.0)
               & (p_G[2] <= 0.0) & (p_G[2] >= -gripper.jaw_size[2]))
    depth = float(-p_G[2, between].min()) if between.any() else 0.0
    width = float(np.ptp(p_G[0, between])) if between.any() else 0.0
    X_WG = X_WG_grasp @ RigidTransform([0.0, 0.0, -depth])
    X_CG = X_WC.inverse() @ X_WG
    p_CG = X_CG.translation()
    z = float(p_CG[2])
    u = intrinsics.fx * p_CG[0] / z + intrinsics.cx if z > 0 else float("nan")
    v = intrinsics.fy * p_CG[1] / z + intrinsics.cy if z > 0 else float("nan")
    x_C = X_CG.rotation().matrix()[:, 0]  # the jaw axis in the camera frame
    phi = math.remainder(math.atan2(x_C[1], x_C[0]), math.pi)
    phi = math.pi / 2 if phi <= -math.pi / 2 else phi
    return GraspPose(u=float(u), v=float(v), phi=phi, z=z, d_a=depth, approach_depth=depth,
                     score=-float(cost), width=width, p_CG=np.array(p_CG), X_WG=X_WG,
                     X_WG_grasp=X_WG_grasp)


def plan_antipodal(depth, intrinsics: CameraIntrinsics, X_WC: RigidTransform, scene,
                   params: AntipodalParams, rng: np.random.Generator,
                   gripper: GripperSpec = GRIPPER) -> PlanResult:
    """One plan of the antipodal sampler on a depth image [m] (see the module docstring);
    never raises on bad image data."""
    from models.bins import bin_interior_bounds
    from systems.planner.antipodal import depth_to_cloud, valid_grasps

    t0, c0 = time.perf_counter(), time.thread_time()
    D, invalid = checked_depth(depth, intrinsics)
    if invalid is not None:
        return invalid
    lo, hi = bin_interior_bounds()
    lo = lo + np.array([0.0, 0.0, params.floor_margin])
    try:
        cloud = depth_to_cloud(D, intrinsics, X_WC, lo, hi, params.voxel)
    except (RuntimeError, ValueError) as error:  # too few points for the normals
        cloud, msg = None, f"point cloud: {error}"
    t1, c1 = time.perf_counter(), time.thread_time()
    result = PlanResult(PlanStatus.NO_CANDIDATE)
    if cloud is None or cloud.size() < MIN_POINTS:
        result.message = msg if cloud is None else (
            f"{cloud.size()} cloud points in the bin (< {MIN_POINTS}): nothing to grasp")
        found, samples = [], 0
    else:
        found, samples = valid_grasps(scene, cloud, rng, params.max_samples, params.max_time_s,
                                      params.valid_wanted)
    t2, c2 = time.perf_counter(), time.thread_time()
    if found:
        xyz = cloud.xyzs()
        poses = sorted((grasp_pose(X_WB, cost, xyz, intrinsics, X_WC, gripper)
                        for cost, X_WB in found), key=lambda p: -p.score)
        result.poses = poses
        result.hypotheses = [Hypothesis(p.u, p.v, p.score, Verdict.ACCEPTED, p.phi, p.d_a)
                             for p in poses]
        result.status = PlanStatus.FOUND
        result.message = f"{len(found)} valid of {samples} sampled candidates"
    elif cloud is not None and cloud.size() >= MIN_POINTS:
        result.message = f"no valid grasp among {samples} sampled candidates"
    result.correlation_s, result.correlation_cpu_s = t1 - t0, c1 - c0
    result.evaluation_s, result.evaluation_cpu_s = t2 - t1, c2 - c1
    result.total_s = time.perf_counter() - t0
    result.work_model_s = work_model_s(0 if cloud is None else cloud.size(), samples)
    return result


class AntipodalPlanner(RequestDrivenPlanner):
    """Plans an outer grasp with the antipodal sampler from a depth image, on request.

    .. pydrake_system::

        name: AntipodalPlanner
        input_ports:
        - depth_image
        - X_WC
        - request
        output_ports:
        - best_pose
        - hypotheses
        - debug

    Ports and events: as ``GripperPosePlanner`` (``hypotheses``: the valid candidates,
    ``debug``: always empty).

    Args:
      intrinsics: the depth camera's intrinsics [px].
      gripper: the gripper geometry (the package's free body is built from it).
      params: sampler parameters (``AntipodalParams``).
      X_WC: camera pose used when the ``X_WC`` port is unconnected.
    """

    def __init__(self, intrinsics: CameraIntrinsics, gripper: GripperSpec = GRIPPER,
                 params: AntipodalParams | None = None,
                 X_WC: RigidTransform | None = None) -> None:
        require_manipulation()
        if not isinstance(gripper, GripperSpec):
            raise PlannerTypeError(f"gripper must be a GripperSpec, got {type(gripper).__name__}")
        params = AntipodalParams() if params is None else params
        if not isinstance(params, AntipodalParams):
            raise PlannerTypeError(f"params must be an AntipodalParams, "
                                   f"got {type(params).__name__}")
        super().__init__(intrinsics, X_WC)
        self._gripper = gripper
        self._params = params
        self._scene = bin_scene(gripper)

    def _compute(self, image, X_WC: RigidTransform, seq: int) -> PlanResult:
        rng = np.random.default_rng((self._params.random_seed, seq))
        return plan_antipodal(image, self._intrinsics, X_WC, self._scene, self._params, rng,
                              self._gripper)


__all__ = ["AntipodalParams", "AntipodalPlanner", "PlannerDependencyError", "bin_scene",
           "grasp_pose", "plan_antipodal", "require_manipulation"]
