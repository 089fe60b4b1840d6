"""Gripper-pose planner: Algorithm 1 of Buchholz et al. (ICRA 2014), Sec. II."""

from systems.planner.core import as_depth_array, plan
from systems.planner.kernel import kernel_radii, make_kernel, pixel_size
from systems.planner.planner_system import GripperPosePlanner
from systems.planner.roi import bin_roi, kinect_X_WC, roi_from_box
from systems.planner.types import (
    BestPose,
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
    "BestPose", "GripperPosePlanner", "bin_roi", "kinect_X_WC", "roi_from_box",
    "CameraIntrinsics", "GraspMode", "GraspPose", "Hypothesis", "PlanDebug",
    "PlannerInputError", "PlannerParams", "PlannerTypeError", "PlanResult", "PlanStatus",
    "Verdict", "as_depth_array", "kernel_radii", "make_kernel", "pixel_size", "plan",
]
