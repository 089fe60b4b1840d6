"""Synthetic depth images for tests and benchmarks: exact ray casting of simple primitives.

Shapes are given in the camera frame C (x right, y down, z = depth along the view axis) of a
downward-looking pinhole camera; a surface at height h above the bin floor has depth
``z_floor - h``.  Each primitive returns, per pixel, the depth at which the ray enters it
(inf if missed); the image is the minimum over primitives and the floor.  Optional
Kinect-like noise follows ``models.specs.KINECT`` (axial sigma of Nguyen et al., disparity
quantisation, n-frame averaging).  Labelled "synthetic" wherever used.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from models.specs import KINECT
from systems.planner.types import CameraIntrinsics


@dataclass(frozen=True)
class Box:
    """Vertical prism with a rectangular footprint, centre (x, y) [m], yaw about C_z [rad]."""

    x: float
    y: float
    size_x: float
    size_y: float
    yaw: float
    z_top: float  # depth of the top face [m]
    z_bottom: float  # depth of the bottom face [m]


@dataclass(frozen=True)
class Ring:
    """Vertical hollow cylinder (r_in = 0: solid upright cylinder), centre (x, y) [m]."""

    x: float
    y: float
    r_out: float
    r_in: float
    z_top: float
    z_bottom: float


@dataclass(frozen=True)
class LyingCylinder:
    """Horizontal cylinder lying with its axis at angle ``yaw`` in the image plane."""

    x: float
    y: float
    radius: float
    length: float
    yaw: float
    z_axis: float  # depth of the axis [m]


def rays(intrinsics: CameraIntrinsics) -> tuple[np.ndarray, np.ndarray]:
    """Per-pixel ray slopes a = (u - cx) / fx, b = (v - cy) / fy."""
    u = np.arange(intrinsics.width, dtype=float)[None, :]
    v = np.arange(intrinsics.height, dtype=float)[:, None]
    a = np.broadcast_to((u - intrinsics.cx) / intrinsics.fx, (intrinsics.height, intrinsics.width))
    b = np.broadcast_to((v - intrinsics.cy) / intrinsics.fy, (intrinsics.height, intrinsics.width))
    return a, b


def _box_depth(s: Box, a, b):
    c, si = math.cos(s.yaw), math.sin(s.yaw)
    # Ray in the box frame: t * (pa, pb) - (ox, oy), t = depth.
    pa, pb = c * a + si * b, -si * a + c * b
    ox, oy = c * s.x + si * s.y, -si * s.x + c * s.y
    t_in = np.full(a.shape, s.z_top)
    t_out = np.full(a.shape, s.z_bottom)
    for p, o, half in ((pa, ox, s.size_x / 2), (pb, oy, s.size_y / 2)):
        with np.errstate(divide="ignore", invalid="ignore"):
            t1, t2 = (o - half) / p, (o + half) / p
        lo, hi = np.minimum(t1, t2), np.maximum(t1, t2)
        flat = np.abs(p) < 1e-12
        inside = np.abs(o) <= half
        lo = np.where(flat, np.where(inside, -np.inf, np.inf), lo)
        hi = np.where(flat, np.where(inside, np.inf, -np.inf), hi)
        t_in, t_out = np.maximum(t_in, lo), np.minimum(t_out, hi)
    return np.where(t_in <= t_out, t_in, np.inf)


def _circle_roots(a, b, x, y, r):
    # |t (a, b) - (x, y)|^2 = r^2.
    A = a * a + b * b
    B = -2.0 * (a * x + b * y)
    Cc = x * x + y * y - r * r
    disc = B * B - 4 * A * Cc
    sq = np.sqrt(np.maximum(disc, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = np.where(A > 0, (-B - sq) / (2 * A), np.nan)
        t2 = np.where(A > 0, (-B + sq) / (2 * A), np.nan)
    return np.where(disc >= 0, t1, np.nan), np.where(disc >= 0, t2, np.nan)


def _ring_depth(s: Ring, a, b):
    out = np.full(a.shape, np.inf)
    r_top = np.hypot(s.z_top * a - s.x, s.z_top * b - s.y)
    on_top = (r_top <= s.r_out) & (r_top >= s.r_in)
    out[on_top] = s.z_top
    t1, _ = _circle_roots(a, b, s.x, s.y, s.r_out)  # entering the outer wall
    hit = ~on_top & (r_top > s.r_out) & (t1 > s.z_top) & (t1 <= s.z_bottom)
    out[hit] = t1[hit]
    if s.r_in > 0:
        _, t2 = _circle_roots(a, b, s.x, s.y, s.r_in)  # leaving the hole through its wall
        hole = ~on_top & (r_top < s.r_in) & (t2 > s.z_top) & (t2 <= s.z_bottom)
        out[hole] = t2[hole]
    return out


def _lying_cylinder_depth(s: LyingCylinder, a, b):
    c, si = math.cos(s.yaw), math.sin(s.yaw)
    # Axis frame: e1 along the axis (image plane), e2 across it, e3 = depth.
    p1, p2 = c * a + si * b, -si * a + c * b
    o1, o2 = c * s.x + si * s.y, -si * s.x + c * s.y
    # Cross-section: (t p2 - o2)^2 + (t - z_axis)^2 = r^2.
    A = p2 * p2 + 1.0
    B = -2.0 * (p2 * o2 + s.z_axis)
    Cc = o2 * o2 + s.z_axis ** 2 - s.radius ** 2
    disc = B * B - 4 * A * Cc
    t = (-B - np.sqrt(np.maximum(disc, 0.0))) / (2 * A)
    along = np.abs(t * p1 - o1) <= s.length / 2
    return np.where((disc >= 0) & along, t, np.inf)


def render(shapes, intrinsics: CameraIntrinsics, z_floor: float) -> np.ndarray:
    """Noise-free float32 depth image [m]: nearest of the shapes and the floor plane."""
    a, b = rays(intrinsics)
    depth = np.full(a.shape, z_floor)
    for s in shapes:
        if isinstance(s, Box):
            d = _box_depth(s, a, b)
        elif isinstance(s, Ring):
            d = _ring_depth(s, a, b)
        elif isinstance(s, LyingCylinder):
            d = _lying_cylinder_depth(s, a, b)
        else:
            raise TypeError(f"unknown shape {type(s).__name__}")
        depth = np.minimum(depth, d)
    return depth.astype(np.float32)


def kinect_noise(depth: np.ndarray, rng: np.random.Generator, n_average: int = KINECT.n_average,
                 focal_px: float = KINECT.focal_px) -> np.ndarray:
    """Axial noise sigma(z) = 0.0012 + 0.0019 (z - 0.4)^2 and disparity quantisation
    z^2 / (8 f b), averaged over ``n_average`` frames (synthetic stand-in for the Kinect chain)."""
    z = depth.astype(float)
    sigma = 0.0012 + 0.0019 * (z - 0.4) ** 2
    frames = []
    for _ in range(n_average):
        noisy = z + rng.normal(size=z.shape) * sigma
        disparity = KINECT.disparity_subpixel * focal_px * KINECT.baseline / noisy
        frames.append(KINECT.disparity_subpixel * focal_px * KINECT.baseline
                      / np.round(disparity))
    return np.mean(frames, axis=0).astype(np.float32)


def piston_rod(x: float, y: float, yaw: float, z_floor: float, rod) -> list:
    """A piston rod (specs.PISTON_ROD-like ``rod``) lying flat: two rings and the shank."""
    c, s = math.cos(yaw), math.sin(yaw)
    top = z_floor - rod.ring_thickness
    sx, sy = x + rod.center_distance * c, y + rod.center_distance * s
    shank_len = rod.center_distance - rod.big_end_od / 2 - rod.small_end_od / 2 + 0.004
    mid = rod.big_end_od / 2 - 0.002 + shank_len / 2
    shank_top = z_floor - (rod.ring_thickness + rod.shank_thickness) / 2
    return [Ring(x, y, rod.big_end_od / 2, rod.big_end_bore / 2, top, z_floor),
            Ring(sx, sy, rod.small_end_od / 2, rod.small_end_bore / 2, top, z_floor),
            Box(x + mid * c, y + mid * s, shank_len, rod.shank_width, yaw, shank_top, z_floor)]
