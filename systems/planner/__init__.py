"""Gripper-pose planner: Algorithm 1 of Buchholz et al. (ICRA 2014), Sec. II."""

from systems.planner.core import as_depth_array, plan
from systems.planner.kernel import kernel_radii, make_kernel, pixel_size
from systems.planner.types import (
    CameraIntrinsics,
    GraspMode,
    GraspPose,
    Hypothesis,
    PlanDebug,
    PlannerInputError,
    PlannerParams,
    PlannerTypeError,
    PlanResult,
    PlanStatus,
    Verdict,
)

__all__ = [
    "CameraIntrinsics", "GraspMode", "GraspPose", "Hypothesis", "PlanDebug",
    "PlannerInputError", "PlannerParams", "PlannerTypeError", "PlanResult", "PlanStatus",
    "Verdict", "as_depth_array", "kernel_radii", "make_kernel", "pixel_size", "plan",
]
