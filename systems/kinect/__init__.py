"""The Kinect v1 depth chain: intrinsics, noise model, frame averaging, marker correction."""

from systems.kinect.averaging import FrameAverager, nan_mean_frames
from systems.kinect.camera import CameraIntrinsics
from systems.kinect.errors import KinectTypeError, KinectValueError
from systems.kinect.marker_correction import (
    FitStatus,
    MarkerCorrectionConfig,
    MarkerDepthCorrection,
    MarkerFit,
    MarkerStatus,
    fit_marker_drift,
)
from systems.kinect.noise import KinectNoise, KinectNoiseConfig, ThermalDriftConfig, kinect_frame

__all__ = [
    "CameraIntrinsics", "FitStatus", "FrameAverager", "KinectNoise", "KinectNoiseConfig",
    "KinectTypeError", "KinectValueError", "MarkerCorrectionConfig", "MarkerDepthCorrection",
    "MarkerFit", "MarkerStatus", "ThermalDriftConfig", "fit_marker_drift", "kinect_frame",
    "nan_mean_frames",
]
