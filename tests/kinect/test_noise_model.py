"""Each Kinect noise effect against its number (SPEC section 7, Nguyen et al. 2012)."""

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.stats import norm

from models.specs import KINECT, LAYOUT
from systems.kinect.camera import CameraIntrinsics
from systems.kinect.errors import KinectValueError
from systems.kinect.noise_model import (
    DEG,
    KinectNoiseConfig,
    ThermalDriftConfig,
    axial_sigma,
    frame_rng,
    incidence_angle,
    kinect_frame,
    quantization_step,
)

K = CameraIntrinsics.from_spec()
Z_FLOOR = LAYOUT.camera_height_above_bin  # the bin floor's depth [m]
OFF = KinectNoiseConfig(axial=False, quantization=False, lateral=False, shadows=False,
                        dropouts=False, drift=ThermalDriftConfig(enabled=False))


def plane(z: float) -> np.ndarray:
    return np.full((K.height, K.width), z, dtype=np.float32)


def test_sigma_formula_numbers():
    cfg = KinectNoiseConfig()
    assert axial_sigma(1.09, 0.0, cfg) == pytest.approx(0.0012 + 0.0019 * 0.69**2, rel=1e-5)
    assert 0.0020 < axial_sigma(1.09, 0.0, cfg) < 0.0022  # "about 2.1 mm at 1.09 m"
    assert quantization_step(1.09, KINECT.focal_px, cfg) == pytest.approx(0.0034, abs=1e-4)
    assert axial_sigma(1.09, 80 * DEG, cfg) > 2 * axial_sigma(1.09, 30 * DEG, cfg)


@pytest.mark.parametrize("z", [Z_FLOOR, 0.9, 2.0])
def test_axial_sigma_of_a_flat_surface(z):
    """The std of a flat surface (axial noise and quantisation on) is sigma_z(z) +- 20 %."""
    cfg = replace(OFF, axial=True, quantization=True)
    frame = kinect_frame(plane(z), K, cfg, frame_rng(7, 0))
    assert np.isfinite(frame).all()
    sigma = axial_sigma(z, 0.0, cfg)
    assert np.std(frame) == pytest.approx(sigma, rel=0.2)
    assert abs(np.mean(frame) - z) < 0.1 * sigma  # the dithered quantisation is unbiased


@pytest.mark.parametrize("z", [Z_FLOOR, 2.0])
def test_disparity_quantisation_step(z):
    cfg = replace(OFF, axial=True, quantization=True)
    levels = np.unique(kinect_frame(plane(z), K, cfg, frame_rng(7, 1)))
    near = levels[np.abs(levels - z) < 4 * axial_sigma(z, 0.0, cfg)]
    steps = np.diff(near)
    step = z**2 / (KINECT.disparity_subpixel * KINECT.focal_px * KINECT.baseline)
    assert len(steps) >= 2
    np.testing.assert_allclose(steps, step, rtol=0.1)


def test_quantisation_alone_snaps_to_disparity_levels():
    cfg = replace(OFF, quantization=True)
    out = kinect_frame(plane(1.0913), K, cfg, frame_rng(0, 0))
    fb8 = KINECT.focal_px * KINECT.baseline * KINECT.disparity_subpixel
    k = fb8 / out
    np.testing.assert_allclose(k, np.rint(k), atol=1e-3)
    assert abs(out[0, 0] - 1.0913) <= quantization_step(1.0913, K.fx, cfg) / 2


def test_shadow_lies_away_from_the_projector_with_its_geometric_width(rendered):
    """Projector at +baseline along image x: the floor just left (-u) of the cube is dark
    for f b (1/z_top - 1/z_floor) px; the right side is lit."""
    cfg = replace(OFF, shadows=True)
    out = kinect_frame(rendered.ideal, K, cfg, frame_rng(0, 0))
    z_top = Z_FLOOR - 0.1
    width = K.fx * KINECT.baseline * (1 / z_top - 1 / Z_FLOOR)
    cube_cols = np.nonzero(np.abs(rendered.ideal[240] - z_top) < 1e-4)[0]
    for row in (220, 240, 260):
        dark = np.nonzero(np.isnan(out[row]) & np.isfinite(rendered.ideal[row]))[0]
        assert dark.size > 0
        assert dark.max() < cube_cols.min() and dark.min() > cube_cols.min() - width - 1.5
        assert abs(dark.size - width) <= 1.0
        assert np.isfinite(out[row, cube_cols.max() + 1:cube_cols.max() + 10]).all()


def test_lateral_edge_noise_has_sigma_0_8_px(rendered):
    """On the cube's left edge column a pixel takes floor depth when its jitter is <= -1 px
    after rounding: P = Phi(-0.5 / sigma_l) = 0.27 for sigma_l = 0.8 px."""
    cfg = replace(OFF, lateral=True)
    z_top = Z_FLOOR - 0.1
    col = np.nonzero(np.abs(rendered.ideal[240] - z_top) < 1e-4)[0].min()
    rows = np.arange(225, 256)  # away from the cube's corners
    hits = [np.abs(kinect_frame(rendered.ideal, K, cfg, frame_rng(3, f))[rows, col] - z_top)
            > 0.05 for f in range(20)]
    expected = norm.cdf(-0.5 / KINECT.lateral_edge_noise_px)
    assert np.mean(hits) == pytest.approx(expected, abs=0.05)
    far = kinect_frame(rendered.ideal, K, cfg, frame_rng(3, 0))
    np.testing.assert_array_equal(far[20:120, 20:200], rendered.ideal[20:120, 20:200])


def test_incidence_angle_of_a_tilted_plane():
    """Plane z = z0 + tan(a) X: its normal makes angle a with the optical axis."""
    xn, _ = K.pixel_grid()
    for a in (20 * DEG, 60 * DEG, 80 * DEG):
        z = (Z_FLOOR / (1 - math.tan(a) * xn)).astype(np.float32)
        theta = incidence_angle(z, K)
        assert theta[240, 320] == pytest.approx(a, abs=0.5 * DEG)


def test_grazing_dropout_fraction():
    """At 80 deg the dropout probability ramps (80 - 70) / (85 - 70) = 2/3."""
    a = 80 * DEG
    xn, _ = K.pixel_grid()
    z = (Z_FLOOR / (1 - math.tan(a) * xn)).astype(np.float32)
    cfg = replace(OFF, dropouts=True, edge_jump=1.0)
    out = kinect_frame(z, K, cfg, frame_rng(5, 0))
    theta = incidence_angle(z, K)
    region = (np.abs(theta - a) < 1 * DEG) & np.isfinite(z) & (z < KINECT.z_max)
    region[:, :3] = region[:, -3:] = False
    assert region.sum() > 1000
    assert np.isnan(out[region]).mean() == pytest.approx(2 / 3, abs=0.05)
    flat = kinect_frame(plane(Z_FLOOR), K, cfg, frame_rng(5, 0))
    assert np.isfinite(flat).all()


def test_invalid_pixels_are_nan_never_zero_or_inf(rendered):
    z = rendered.ideal.copy()
    z[:10] = 0.0  # Drake: closer than the range
    z[10:20] = np.inf  # Drake: beyond the range
    z[20:30] = 0.5
    z[30:40] = 4.5
    out = kinect_frame(z, K, KinectNoiseConfig(), frame_rng(1, 2))
    assert np.isnan(out[:36]).all()  # rows 36..39 border valid pixels: lateral jitter
    finite = out[np.isfinite(out)]
    assert finite.min() >= KINECT.z_min and finite.max() <= KINECT.z_max
    assert not np.isinf(out).any() and not (out == 0).any()
    assert out.dtype == np.float32


def test_same_seed_same_frame_reproduces(rendered):
    cfg = KinectNoiseConfig()
    a = kinect_frame(rendered.ideal, K, cfg, frame_rng(11, 4), bias=0.002, scale=0.001)
    b = kinect_frame(rendered.ideal, K, cfg, frame_rng(11, 4), bias=0.002, scale=0.001)
    c = kinect_frame(rendered.ideal, K, cfg, frame_rng(11, 5), bias=0.002, scale=0.001)
    d = kinect_frame(rendered.ideal, K, cfg, frame_rng(12, 4), bias=0.002, scale=0.001)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c, equal_nan=True)
    assert not np.array_equal(a, d, equal_nan=True)


def test_drift_is_bias_and_scale():
    out = kinect_frame(plane(1.0), K, OFF, frame_rng(0, 0), bias=0.003, scale=0.002)
    np.testing.assert_allclose(out, 1.0 * 1.002 + 0.003, rtol=1e-6)


@pytest.mark.parametrize("field, value", [
    ("z_min", 5.0), ("baseline", 0.0), ("edge_band_px", -1), ("edge_dropout_probability", 2.0),
    ("grazing_angle_start", 1.6), ("lateral_sigma_px", -0.1)])
def test_noise_config_errors(field, value):
    with pytest.raises(KinectValueError, match=field.split("_")[0]):
        replace(KinectNoiseConfig(), **{field: value}).validate()
    with pytest.raises(KinectValueError):
        kinect_frame(np.ones((10, 10)), K, OFF, frame_rng(0, 0))


def test_sigma_on_the_rendered_bin_floor_with_every_effect(rendered):
    """Every effect but the drift on: the floor noise is still sigma_z(1.09 m) +- 20 %."""
    cfg = replace(KinectNoiseConfig(), drift=ThermalDriftConfig(enabled=False))
    frame = kinect_frame(rendered.ideal, K, cfg, frame_rng(21, 0))
    floor = np.zeros(frame.shape, dtype=bool)
    floor[150:230, 20:220] = True  # floor left of the cube, away from every edge
    floor &= np.abs(rendered.ideal - Z_FLOOR) < 1e-4
    error = frame[floor] - rendered.ideal[floor]
    assert np.isfinite(error).all()
    assert np.std(error) == pytest.approx(axial_sigma(Z_FLOOR, 0.0, cfg), rel=0.2)


def test_speckle_dropouts_only_near_edges(rendered):
    """Within edge_band_px of a depth edge a pixel drops with edge_dropout_probability;
    a flat surface away from edges keeps every pixel."""
    from systems.kinect.noise_model import depth_edges

    cfg = replace(OFF, dropouts=True)
    edges = depth_edges(rendered.ideal, cfg.edge_jump)
    band = depth_edges(rendered.ideal, cfg.edge_jump, cfg.edge_band_px)
    steep = incidence_angle(rendered.ideal, K) > cfg.grazing_angle_start  # real grazing
    band &= np.isfinite(rendered.ideal) & (edges | ~steep)
    drops = np.mean([np.isnan(kinect_frame(rendered.ideal, K, cfg, frame_rng(8, f))[band])
                     .mean() for f in range(5)])
    assert drops == pytest.approx(cfg.edge_dropout_probability, abs=0.03)
    out = kinect_frame(rendered.ideal, K, cfg, frame_rng(8, 0))
    assert np.isfinite(out[~band & ~steep & np.isfinite(rendered.ideal)]).all()
