"""Kinect v1 depth noise as pure numpy / OpenCV functions (SPEC section 7).

One noisy frame from an ideal depth image ``z`` (H x W, metres, NaN = invalid), in order:
  1. range limits: outside [z_min, z_max] -> NaN;
  2. IR shadows, computed geometrically: the projector sits ``baseline`` along image +x,
     so a pixel is dark when a nearer surface hides it from the projector (scan of each
     row in projector coordinates ``u_p = u - f b / z``);
  3. lateral noise: pixels in a band of ``edge_band_px`` around depth discontinuities
     (second difference of the depth above ``edge_jump``, so steep planes are not edges)
     take the depth of a neighbour displaced by N(0, sigma_l) px in u and v;
  4. thermal drift: ``z (1 + scale) + bias``;
  5. axial noise (Nguyen, Izadi, Lovell 2012): sigma_z(z, theta) = 0.0012 +
     0.0019 (z - 0.4)^2 + 0.0001 / sqrt(z) theta^2 / (pi/2 - theta)^2 with theta the angle
     between the surface normal (central differences of the ideal depth, not at
     discontinuities) and the view ray.  The measured sigma of Nguyen et al.
     includes the quantisation, so the Gaussian part is sqrt(sigma_z^2 - step^2 / 12);
  6. disparity quantisation to 1/8 px: step = z^2 / (8 f b);
  7. dropouts (NaN): grazing surfaces (probability ramping with theta) and speckle in the
     band around depth edges.
The random numbers come from the ``numpy.random.Generator`` passed in (it also seeds
OpenCV's Gaussian image generator, 3x faster than numpy's), drawn in a fixed order, so a
Generator seeded with ``(random_seed, frame)`` reproduces a frame exactly.
"""

import math

import cv2
import numpy as np

from systems.kinect.camera import CameraIntrinsics
from systems.kinect.errors import KinectValueError
from systems.kinect.noise_config import DEG, KinectNoiseConfig, ThermalDriftConfig

GRAZING_NEGLIGIBLE = 45.0 * DEG  # below this angle the grazing term is neglected [rad]


def sanitize_depth(z: np.ndarray, z_min: float, z_max: float) -> np.ndarray:
    """float32 copy with NaN wherever z is not finite or outside [z_min, z_max]."""
    out = np.array(z, dtype=np.float32, copy=True)
    with np.errstate(invalid="ignore"):
        out[~((out >= z_min) & (out <= z_max))] = np.nan
    return out


def _nan_to(z: np.ndarray, value: float) -> np.ndarray:
    out = np.array(z, dtype=np.float32, copy=True)
    cv2.patchNaNs(out, value)
    return out


def axial_sigma(z, theta, cfg: KinectNoiseConfig):
    """Axial standard deviation sigma_z(z, theta) [m] (Nguyen et al. 2012)."""
    z = np.asarray(z, dtype=np.float32)
    theta = np.minimum(np.asarray(theta, dtype=np.float32), np.float32(89.0 * DEG))
    graze = theta * theta / (np.float32(math.pi / 2) - theta) ** 2
    return (np.float32(cfg.sigma_z0) + np.float32(cfg.sigma_z2) * (z - np.float32(
        cfg.sigma_z_ref)) ** 2 + np.float32(cfg.sigma_grazing) / np.sqrt(z) * graze)


def quantization_step(z, focal_px: float, cfg: KinectNoiseConfig):
    """Depth step of one disparity step, z^2 / (subpixel f b) [m]."""
    return np.asarray(z) ** 2 / (cfg.disparity_subpixel * focal_px * cfg.baseline)


def quantize_depth(z: np.ndarray, focal_px: float, cfg: KinectNoiseConfig) -> np.ndarray:
    """Rounds depth to the nearest 1/subpixel disparity step (disparity d = f b / z [px])."""
    fb = np.float32(focal_px * cfg.baseline)
    k = np.float32(cfg.disparity_subpixel)
    with np.errstate(divide="ignore", invalid="ignore"):
        return fb * k / np.rint(fb * k / z)


def incidence_cosine(z: np.ndarray, intrinsics: CameraIntrinsics) -> np.ndarray:
    """cos of the angle between the surface normal (from the depth image) and the view ray.

    With r = ((u - cx) / fx, (v - cy) / fy, 1), P = z r, a = fx dz/du, b = fy dz/dv
    (central differences), the normal is n = (-a, -b, a r_x + b r_y + z) and n . r = z.
    """
    z = np.asarray(z, dtype=np.float32)
    xn, yn = intrinsics.pixel_grid()
    a = np.zeros_like(z)
    b = np.zeros_like(z)
    np.subtract(z[:, 2:], z[:, :-2], out=a[:, 1:-1])
    np.subtract(z[2:], z[:-2], out=b[1:-1])
    a *= np.float32(0.5 * intrinsics.fx)
    b *= np.float32(0.5 * intrinsics.fy)
    n2 = a * xn
    n2 += b * yn
    n2 += z
    n2 *= n2
    a *= a
    b *= b
    n2 += a
    n2 += b
    with np.errstate(invalid="ignore", divide="ignore"):
        np.sqrt(n2, out=n2)
        c = z * intrinsics.inverse_ray_norm
        c /= n2
    return c


def incidence_angle(z: np.ndarray, intrinsics: CameraIntrinsics) -> np.ndarray:
    """Angle between the surface normal and the view ray [rad] (NaN where invalid)."""
    return np.arccos(np.clip(incidence_cosine(z, intrinsics), 0.0, 1.0))


def depth_edges(z: np.ndarray, jump: float, band_px: int = 0) -> np.ndarray:
    """Pixels within ``band_px`` of a depth discontinuity: a second difference of the depth
    along u or v above ``jump`` [m] (a step of height h gives h at the pixels on both sides
    of it; a plane, however steep, gives ~0), or a valid pixel next to an invalid one."""
    zb = _nan_to(z, np.float32(1e3))
    k = np.array([[1.0, -2.0, 1.0]], dtype=np.float32)
    d2u = cv2.filter2D(zb, cv2.CV_32F, k, borderType=cv2.BORDER_REPLICATE)
    d2v = cv2.filter2D(zb, cv2.CV_32F, k.T, borderType=cv2.BORDER_REPLICATE)
    edge = (np.maximum(np.abs(d2u), np.abs(d2v)) > np.float32(jump)).view(np.uint8)
    if band_px > 0:
        size = 2 * int(band_px) + 1
        edge = cv2.dilate(edge, np.ones((size, size), np.uint8))
    return edge.view(bool)


def ir_shadow_mask(z: np.ndarray, intrinsics: CameraIntrinsics, baseline: float) -> np.ndarray:
    """Pixels the projector (at +baseline along image x) cannot light: hidden by a nearer
    surface on their +x side.  In projector coordinates u_p = u - f b / z a lit row is
    increasing; a pixel is shadowed when some pixel to its right maps to u_p at or left of it.
    Occluders lie within the largest disparity difference of the image, so the minimum over
    the pixels to the right is a one-sided erosion of that width.
    """
    fb = np.float32(intrinsics.fx * baseline)
    if not np.isfinite(z).any():
        return np.zeros(z.shape, dtype=bool)
    width = int(math.ceil(fb * (1.0 / np.nanmin(z) - 1.0 / np.nanmax(z)))) + 1
    u = np.arange(z.shape[1], dtype=np.float32)[None, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        u_p = _nan_to(u - fb / z, float("inf"))
    kernel = np.ones((1, min(width, z.shape[1])), np.uint8)
    right_min = cv2.erode(u_p, kernel, anchor=(0, 0), borderType=cv2.BORDER_CONSTANT,
                          borderValue=float("inf"))
    m = np.full(z.shape, np.inf, dtype=np.float32)
    m[:, :-1] = right_min[:, 1:]
    return u_p >= m


def lateral_jitter(z: np.ndarray, band: np.ndarray, sigma_px: float,
                   rng: np.random.Generator) -> np.ndarray:
    """Pixels in ``band`` (a mask or its ``np.nonzero`` indices) take the depth at a
    neighbour displaced by N(0, sigma_px) px."""
    out = z.copy()
    v, u = band if isinstance(band, tuple) else np.nonzero(band)
    if v.size == 0 or sigma_px <= 0:
        return out
    d = np.rint(rng.standard_normal((2, v.size), dtype=np.float32) * sigma_px).astype(np.intp)
    src_u = np.clip(u + d[0], 0, z.shape[1] - 1)
    src_v = np.clip(v + d[1], 0, z.shape[0] - 1)
    out[v, u] = z[src_v, src_u]
    return out


def standard_normal_image(rng: np.random.Generator, shape: tuple[int, int]) -> np.ndarray:
    """float32 N(0, 1) image: OpenCV's generator (3x faster than numpy's) seeded from rng."""
    out = np.empty(shape, dtype=np.float32)
    cv2.setRNGSeed(int(rng.integers(1, 2**31 - 1)))
    cv2.randn(out, 0.0, 1.0)
    return out


def kinect_frame(z_ideal: np.ndarray, intrinsics: CameraIntrinsics, cfg: KinectNoiseConfig,
                 rng: np.random.Generator, bias: float = 0.0, scale: float = 0.0) -> np.ndarray:
    """One noisy Kinect frame (H x W float32 [m], NaN = invalid) from an ideal depth image."""
    z = sanitize_depth(z_ideal, cfg.z_min, cfg.z_max)
    if z.shape != (intrinsics.height, intrinsics.width):
        raise KinectValueError(f"depth must be {intrinsics.height} x {intrinsics.width} px, "
                               f"got {z.shape}")
    gauss = standard_normal_image(rng, z.shape)
    edges = depth_edges(z, cfg.edge_jump)
    size = 2 * cfg.edge_band_px + 1
    band = np.nonzero(cv2.dilate(edges.view(np.uint8), np.ones((size, size), np.uint8)))
    out = z.copy()
    if cfg.shadows:
        out[ir_shadow_mask(z, intrinsics, cfg.baseline)] = np.nan
    if cfg.lateral:
        out = lateral_jitter(out, band, cfg.lateral_sigma_px, rng)
    if bias != 0.0 or scale != 0.0:
        out *= np.float32(1.0 + scale)
        out += np.float32(bias)
    steep = theta = None
    if cfg.axial or cfg.dropouts:
        # Only steep pixels need the angle: below GRAZING_NEGLIGIBLE the grazing term of
        # sigma_z is < 0.1 mm and no dropout occurs.  At a discontinuity the normal from
        # central differences is meaningless: edge pixels are not steep surfaces.
        c = incidence_cosine(z, intrinsics)
        steep = np.nonzero((c < np.float32(math.cos(min(GRAZING_NEGLIGIBLE,
                                                         cfg.grazing_angle_start)))) & ~edges)
        theta = np.arccos(np.clip(c[steep], 0.0, 1.0))
    if cfg.axial:
        out += _gaussian_sigma(out, steep, theta, intrinsics.fx, cfg) * gauss
    if cfg.quantization:
        out = quantize_depth(out, intrinsics.fx, cfg)
    if cfg.dropouts:
        _drop(out, steep, theta, band, cfg, rng)
    with np.errstate(invalid="ignore"):
        out[~((out >= cfg.z_min) & (out <= cfg.z_max))] = np.nan
    return out


def _gaussian_sigma(z: np.ndarray, steep, theta: np.ndarray, focal_px: float,
                    cfg: KinectNoiseConfig) -> np.ndarray:
    """Per-pixel sigma of the Gaussian part: sigma_z(z, theta), less the quantisation's
    share step^2 / 12 when quantisation is on [m]."""
    sigma = z - np.float32(cfg.sigma_z_ref)
    sigma *= sigma
    sigma *= np.float32(cfg.sigma_z2)
    sigma += np.float32(cfg.sigma_z0)
    sigma[steep] = axial_sigma(z[steep], theta, cfg)
    if cfg.quantization:
        c_q = np.float32(1.0 / (12.0 * (cfg.disparity_subpixel * focal_px * cfg.baseline) ** 2))
        q = z * z
        q *= q
        q *= c_q
        sigma *= sigma
        sigma -= q
        np.maximum(sigma, 0.0, out=sigma)
        np.sqrt(sigma, out=sigma)
    return sigma


def _drop(out: np.ndarray, steep, theta: np.ndarray, band: np.ndarray,
          cfg: KinectNoiseConfig, rng: np.random.Generator) -> None:
    """Grazing-surface and edge-speckle dropouts, in place (NaN)."""
    p = np.zeros(out.shape, dtype=np.float32)
    span = np.float32(cfg.grazing_angle_full - cfg.grazing_angle_start)
    p[band] = np.float32(cfg.edge_dropout_probability)  # band: np.nonzero indices
    p[steep] = np.maximum(p[steep], np.clip(
        (theta - np.float32(cfg.grazing_angle_start)) / span, 0.0, 1.0))
    cand = np.nonzero(p > 0)
    drop = rng.random(cand[0].size, dtype=np.float32) < p[cand]
    out[cand[0][drop], cand[1][drop]] = np.nan


def drift_step(bias: float, scale: float, dt: float, cfg: ThermalDriftConfig,
               rng: np.random.Generator) -> tuple[float, float]:
    """Advances the thermal drift (bias [m], scale [-]) by ``dt`` [s]."""
    if not cfg.enabled:
        return 0.0, 0.0
    a = math.exp(-dt / cfg.time_constant)
    xi = rng.standard_normal(2)
    bias = cfg.bias_end + (bias - cfg.bias_end) * a + cfg.bias_walk * math.sqrt(dt) * xi[0]
    scale = cfg.scale_end + (scale - cfg.scale_end) * a + cfg.scale_walk * math.sqrt(dt) * xi[1]
    return float(bias), float(scale)


def frame_rng(random_seed: int, frame: int, stream: int = 0) -> np.random.Generator:
    """The Generator of one frame: PCG64 seeded with (random_seed, frame, stream)."""
    return np.random.Generator(np.random.PCG64([int(random_seed), int(frame), int(stream)]))
