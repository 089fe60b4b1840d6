"""Marker depth correction: known answers, statuses, and the injected drift removed."""

from dataclasses import replace

import numpy as np
import pytest
from pydrake.math import RigidTransform

from diagrams.kinect import default_X_WC
from models.specs import LAYOUT
from systems.kinect.averaging import nan_mean_frames
from systems.kinect.camera import CameraIntrinsics
from systems.kinect.errors import KinectTypeError, KinectValueError
from systems.kinect.images import array_to_image
from systems.kinect.marker_correction import (
    FitStatus,
    MarkerCorrectionConfig,
    MarkerDepthCorrection,
    MarkerStatus,
    fit_marker_drift,
    marker_pixels,
)
from systems.kinect.noise_model import KinectNoiseConfig, frame_rng, kinect_frame

K = CameraIntrinsics.from_spec()
X_WC = default_X_WC()
MARKERS = np.array(LAYOUT.markers)
CFG = MarkerCorrectionConfig()


def drifted(ideal, bias, scale):
    return (ideal * (1 + scale) + bias).astype(np.float32)


def test_fit_recovers_an_exact_drift(rendered):
    fit = fit_marker_drift(drifted(rendered.ideal, 0.006, -0.004), K, X_WC, MARKERS, CFG)
    assert fit.status == FitStatus.BIAS_AND_SCALE
    assert fit.bias == pytest.approx(0.006, abs=1e-5)
    assert fit.scale == pytest.approx(-0.004, abs=1e-5)
    assert np.abs(fit.residuals).max() < 1e-5
    assert all(s == MarkerStatus.OK for s in fit.marker_status)
    np.testing.assert_allclose(fit.expected, marker_pixels(K, X_WC, MARKERS)[:, 2])
    np.testing.assert_allclose(fit.correct(drifted(rendered.ideal, 0.006, -0.004)),
                               rendered.ideal, atol=2e-5)


def test_marker_statuses_and_degraded_fits(rendered):
    uvz = marker_pixels(K, X_WC, MARKERS)
    depth = drifted(rendered.ideal, 0.004, 0.0)
    u, v = np.rint(uvz[0, :2]).astype(int)
    depth[v - 3:v + 4, u - 3:u + 4] = np.nan  # marker 1 not seen
    u, v = np.rint(uvz[1, :2]).astype(int)
    depth[v - 3:v + 4, u - 3:u + 4] = 0.6  # marker 2 hidden by something near
    fit = fit_marker_drift(depth, K, X_WC, MARKERS, CFG)
    assert fit.marker_status == (MarkerStatus.TOO_FEW_VALID, MarkerStatus.OCCLUDED,
                                 MarkerStatus.OK)
    assert fit.status == FitStatus.BIAS_ONLY and fit.scale == 0.0
    assert fit.bias == pytest.approx(0.004, abs=1e-5)
    assert np.isnan(fit.residuals[:2]).all()
    outside = np.vstack([MARKERS, [[5.0, 0.0, 0.0]]])
    fit = fit_marker_drift(np.full_like(depth, np.nan), K, X_WC, outside, CFG)
    assert fit.marker_status[-1] == MarkerStatus.OUT_OF_IMAGE
    assert fit.status == FitStatus.NO_MARKERS and fit.bias == 0.0 and fit.scale == 0.0


def test_chain_removes_an_injected_drift(rendered):
    """Noise with every effect and a drift of 6 mm + 0.4 %, 3 frames averaged, corrected:
    < 1 mm left at the markers, < 2 mm mean over the bin floor."""
    bias, scale = 0.006, 0.004
    cfg = KinectNoiseConfig()
    frames = [kinect_frame(rendered.ideal, K, cfg, frame_rng(9, f), bias, scale)
              for f in range(3)]
    mean = nan_mean_frames(frames, 2)
    system = MarkerDepthCorrection(K, X_WC, MARKERS)
    ctx = system.CreateDefaultContext()
    system.depth_input_port().FixValue(ctx, array_to_image(mean))
    fit = system.fit_output_port().Eval(ctx)
    corrected = system.depth_output_port().Eval(ctx).data[:, :, 0]
    residuals = system.residuals_output_port().Eval(ctx)
    assert fit.status == FitStatus.BIAS_AND_SCALE
    assert np.abs(residuals).max() < 1e-3
    measured_after = fit.correct(fit.measured)
    assert np.abs(measured_after - fit.expected).max() < 1e-3
    floor = np.zeros_like(mean, dtype=bool)
    floor[40:140, 20:200] = True  # bin floor left of the cube, away from edges
    floor &= np.abs(rendered.ideal - LAYOUT.camera_height_above_bin) < 1e-4
    assert floor.sum() > 10000
    before = np.nanmean(mean[floor] - rendered.ideal[floor])
    after = np.nanmean(corrected[floor] - rendered.ideal[floor])
    assert before > 0.008  # the drift is there: 6 mm + 0.4 % of 1.09 m
    assert abs(after) < 2e-3
    assert np.nanmedian(np.abs(corrected[floor] - rendered.ideal[floor])) < 2e-3


def test_correction_errors():
    with pytest.raises(KinectTypeError, match="X_WC"):
        MarkerDepthCorrection(K, np.eye(4), MARKERS)
    with pytest.raises(KinectValueError, match="p_W_markers"):
        MarkerDepthCorrection(K, X_WC, np.zeros((3, 2)))
    with pytest.raises(KinectValueError, match="window_half_px"):
        MarkerDepthCorrection(K, X_WC, MARKERS, replace(CFG, window_half_px=-1))
    with pytest.raises(KinectTypeError, match="intrinsics"):
        MarkerDepthCorrection(None, RigidTransform(), MARKERS)
