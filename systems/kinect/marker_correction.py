"""Online depth correction with three known markers (paper Sec. II-A, Fiedler & Mueller 2012).

Each marker top centre p_i (world) is projected into the image; its depth is measured
robustly (median of a small window on the top, then the mean of the pixels within
``inlier_gate`` of the median, which keeps the 1/8 px disparity quantisation from biasing
it).  The drift model is z_measured = (1 + scale) z_true + bias; with the markers at three
heights both are observable and the third marker checks the fit (its residual).  A tilt
term is not fitted: with three markers it would leave no residual to check the model with.
"""


import enum
from dataclasses import dataclass

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import BasicVector, Context, LeafSystem

from models.specs import LAYOUT
from systems.kinect.camera import CameraIntrinsics
from systems.kinect.errors import (
    KinectTypeError,
    KinectValueError,
    require_int_at_least,
    require_positive,
    require_probability,
)
from systems.kinect.images import depth_model_value, image_to_array, write_array


class MarkerStatus(enum.Enum):
    OK = "ok"
    OUT_OF_IMAGE = "out_of_image"  # projects outside the image or behind the camera
    TOO_FEW_VALID = "too_few_valid"  # too many NaN pixels in its window
    OCCLUDED = "occluded"  # measured depth farther than ``gate`` from the expected one


class FitStatus(enum.Enum):
    BIAS_AND_SCALE = "bias_and_scale"  # >= 2 markers at distinct depths
    BIAS_ONLY = "bias_only"  # one usable marker (or no depth spread): scale = 0
    NO_MARKERS = "no_markers"  # no usable marker: the image passes uncorrected


@dataclass
class MarkerCorrectionConfig:
    """Parameters of the marker measurement and fit."""

    window_half_px: int = 3  # half-size of the square window on each marker top [px]
    min_valid_fraction: float = 0.5  # of the window's pixels that must be valid [-]
    inlier_gate: float = 0.01  # pixels within this of the window median are averaged [m]
    gate: float = 0.05  # largest |measured - expected| depth of a visible marker [m]
    min_depth_spread: float = 0.02  # depth spread of the markers needed to fit a scale [m]
    fit_scale: bool = True  # fit bias and scale (else bias only)

    def validate(self) -> None:
        require_int_at_least("window_half_px", self.window_half_px, 0)
        require_probability("min_valid_fraction", self.min_valid_fraction)
        require_positive("inlier_gate", self.inlier_gate, "m")
        require_positive("gate", self.gate, "m")
        require_positive("min_depth_spread", self.min_depth_spread, "m")


@dataclass(frozen=True)
class MarkerFit:
    """Result of a marker fit; arrays have one entry per marker (NaN where unusable)."""

    status: FitStatus
    bias: float  # [m]
    scale: float  # relative depth scale error [-]
    expected: np.ndarray  # true depth of each marker top [m]
    measured: np.ndarray  # measured depth [m]
    residuals: np.ndarray  # measured - ((1 + scale) expected + bias) [m]
    marker_status: tuple[MarkerStatus, ...]

    def correct(self, depth: np.ndarray) -> np.ndarray:
        """The depth image with the fitted drift removed [m] (NaN stays NaN)."""
        z = np.asarray(depth, dtype=np.float32)
        return (z - np.float32(self.bias)) * np.float32(1.0 / (1.0 + self.scale))


def marker_pixels(intrinsics: CameraIntrinsics, X_WC: RigidTransform,
                  p_W_markers: np.ndarray) -> np.ndarray:
    """(n x 3) of (u [px], v [px], expected depth [m]) of each marker top centre."""
    return intrinsics.project_world(X_WC, np.asarray(p_W_markers, dtype=float))


def measure_marker(depth: np.ndarray, u: float, v: float, z_expected: float,
                   cfg: MarkerCorrectionConfig) -> tuple[MarkerStatus, float]:
    """Robust depth [m] of the window around pixel (u, v), with its status."""
    h, w = depth.shape
    if not (z_expected > 0 and 0 <= round(u) < w and 0 <= round(v) < h):
        return MarkerStatus.OUT_OF_IMAGE, float("nan")
    r = cfg.window_half_px
    iu, iv = int(round(u)), int(round(v))
    window = depth[max(iv - r, 0):iv + r + 1, max(iu - r, 0):iu + r + 1]
    values = window[np.isfinite(window)]
    if values.size < max(1, cfg.min_valid_fraction * (2 * r + 1) ** 2):
        return MarkerStatus.TOO_FEW_VALID, float("nan")
    median = float(np.median(values))
    z = float(np.mean(values[np.abs(values - median) <= cfg.inlier_gate]))
    if abs(z - z_expected) > cfg.gate:
        return MarkerStatus.OCCLUDED, z
    return MarkerStatus.OK, z


def fit_marker_drift(depth: np.ndarray, intrinsics: CameraIntrinsics, X_WC: RigidTransform,
                     p_W_markers: np.ndarray, cfg: MarkerCorrectionConfig) -> MarkerFit:
    """Measures every marker and fits bias and scale by least squares."""
    uvz = marker_pixels(intrinsics, X_WC, p_W_markers)
    statuses, measured = [], []
    for u, v, z in uvz:
        s, m = measure_marker(depth, u, v, z, cfg)
        statuses.append(s)
        measured.append(m if s == MarkerStatus.OK else np.nan)
    measured = np.array(measured)
    expected = uvz[:, 2].copy()
    ok = np.array([s == MarkerStatus.OK for s in statuses])
    bias, scale = 0.0, 0.0
    if not ok.any():
        status = FitStatus.NO_MARKERS
    elif cfg.fit_scale and ok.sum() >= 2 and np.ptp(expected[ok]) >= cfg.min_depth_spread:
        A = np.column_stack([expected[ok], np.ones(ok.sum())])
        (gain, bias), *_ = np.linalg.lstsq(A, measured[ok], rcond=None)
        scale = gain - 1.0
        status = FitStatus.BIAS_AND_SCALE
    else:
        bias = float(np.mean(measured[ok] - expected[ok]))
        status = FitStatus.BIAS_ONLY
    residuals = np.where(ok, measured - ((1.0 + scale) * expected + bias), np.nan)
    return MarkerFit(status, float(bias), float(scale), expected, measured, residuals,
                     tuple(statuses))


class MarkerDepthCorrection(LeafSystem):
    """Removes the thermal depth drift using the calibration markers.

    .. pydrake_system::

        name: MarkerDepthCorrection
        input_ports:
        - depth_image
        output_ports:
        - depth_image
        - residuals
        - fit

    ``depth_image`` (input): ImageDepth32F [m], NaN = invalid (the averaged image).
    ``depth_image`` (output): the corrected image (uncorrected when no marker is usable).
    ``residuals``: n-vector, measured - fitted marker depth [m], NaN for unusable markers.
    ``fit``: the MarkerFit (status, bias, scale, per-marker status).

    Args:
        intrinsics: the camera intrinsics.
        X_WC: camera pose in the world.
        p_W_markers: n x 3 marker top centres in the world [m] (LAYOUT.markers).
        config: the measurement and fit parameters.
    """

    def __init__(self, intrinsics: CameraIntrinsics, X_WC: RigidTransform,
                 p_W_markers=LAYOUT.markers, config: MarkerCorrectionConfig | None = None):
        super().__init__()
        if not isinstance(intrinsics, CameraIntrinsics):
            raise KinectTypeError(f"intrinsics must be a CameraIntrinsics, got {intrinsics!r}")
        if not isinstance(X_WC, RigidTransform):
            raise KinectTypeError(f"X_WC must be a RigidTransform, got {type(X_WC).__name__}")
        p = np.asarray(p_W_markers, dtype=float)
        if p.ndim != 2 or p.shape[1] != 3 or p.shape[0] < 1:
            raise KinectValueError(f"p_W_markers must be n x 3 points [m], got shape {p.shape}")
        self._cfg = MarkerCorrectionConfig() if config is None else config
        self._cfg.validate()
        self._intrinsics, self._X_WC, self._p = intrinsics, X_WC, p
        model = depth_model_value(intrinsics.width, intrinsics.height)
        self._input = self.DeclareAbstractInputPort("depth_image", model)
        fit_model = AbstractValue.Make(fit_marker_drift(
            np.full((intrinsics.height, intrinsics.width), np.nan, np.float32), intrinsics,
            X_WC, p, self._cfg))
        self._fit = self.DeclareAbstractOutputPort(
            "fit", lambda: fit_model.Clone(), self._calc_fit,
            prerequisites_of_calc={self.input_port_ticket(self._input.get_index())})
        fit_ticket = {self.input_port_ticket(self._input.get_index())}
        self._output = self.DeclareAbstractOutputPort(
            "depth_image", lambda: model.Clone(), self._calc_image,
            prerequisites_of_calc=fit_ticket)
        self._residuals = self.DeclareVectorOutputPort(
            "residuals", p.shape[0], self._calc_residuals, prerequisites_of_calc=fit_ticket)

    def depth_input_port(self):
        return self._input

    def depth_output_port(self):
        return self._output

    def residuals_output_port(self):
        return self._residuals

    def fit_output_port(self):
        return self._fit

    def _calc_fit(self, context: Context, output: AbstractValue) -> None:
        depth = image_to_array(self._input.Eval(context))
        output.set_value(fit_marker_drift(depth, self._intrinsics, self._X_WC, self._p,
                                          self._cfg))

    def _calc_image(self, context: Context, output: AbstractValue) -> None:
        fit = self._fit.Eval(context)
        write_array(output.get_mutable_value(),
                    fit.correct(image_to_array(self._input.Eval(context))))

    def _calc_residuals(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(self._fit.Eval(context).residuals)
