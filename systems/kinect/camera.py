"""Pinhole intrinsics of the Kinect IR (depth) camera and the pixel <-> point maps.

Pixel convention: the centre of the pixel in row ``v`` and column ``u`` has image
coordinates ``(u, v)`` (Drake's ``CameraInfo`` convention), so the image centre of a
640 x 480 image is ``(319.5, 239.5)``.  ``RenderEngineVtk`` samples pixel ``(u, v)`` at
``(u + 0.5, v + 0.5)`` of the ``CameraInfo`` it is given (measured, see
tests/kinect/test_camera.py), so :meth:`CameraIntrinsics.render_camera_info` shifts the
principal point by half a pixel to make the rendered image obey this convention.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from pydrake.math import RigidTransform
from pydrake.systems.sensors import CameraInfo

from models.specs import KINECT, KinectSpec
from systems.kinect.errors import KinectValueError, require_int_at_least, require_positive

RENDER_PIXEL_OFFSET = 0.5  # where RenderEngineVtk samples a pixel, relative to CameraInfo [px]


@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole intrinsics: focal lengths and principal point [px], image size [px]."""

    fx: float
    fy: float
    cx: float
    cy: float
    width: int
    height: int

    def __post_init__(self) -> None:
        require_positive("fx", self.fx, "px")
        require_positive("fy", self.fy, "px")
        require_int_at_least("width", self.width, 1)
        require_int_at_least("height", self.height, 1)
        for name, c, size in (("cx", self.cx, self.width), ("cy", self.cy, self.height)):
            if not -0.5 <= float(c) <= size - 0.5:
                raise KinectValueError(f"{name} must lie in the image [-0.5, {size - 0.5}] px, "
                                       f"got {c!r}")

    @classmethod
    def from_spec(cls, spec: KinectSpec = KINECT) -> CameraIntrinsics:
        """The Kinect IR camera: focal length from the spec, principal point at the centre."""
        return cls(fx=spec.focal_px, fy=spec.focal_px, cx=(spec.width - 1) / 2.0,
                   cy=(spec.height - 1) / 2.0, width=spec.width, height=spec.height)

    @property
    def K(self) -> np.ndarray:
        """The 3 x 3 camera matrix."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    def camera_info(self) -> CameraInfo:
        """Drake CameraInfo in Drake's documented convention (for users of the image)."""
        return CameraInfo(self.width, self.height, self.fx, self.fy, self.cx, self.cy)

    def render_camera_info(self) -> CameraInfo:
        """CameraInfo for RenderEngineVtk so that rendered pixels follow this convention."""
        return CameraInfo(self.width, self.height, self.fx, self.fy,
                          self.cx + RENDER_PIXEL_OFFSET, self.cy + RENDER_PIXEL_OFFSET)

    def project(self, p_CQ: np.ndarray) -> np.ndarray:
        """Points (N x 3, camera frame) -> (N x 3) of (u [px], v [px], depth z [m])."""
        p = np.atleast_2d(np.asarray(p_CQ, dtype=float))
        if p.shape[1] != 3:
            raise KinectValueError(f"p_CQ must be N x 3 points [m], got shape {p.shape}")
        z = p[:, 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            u = self.fx * p[:, 0] / z + self.cx
            v = self.fy * p[:, 1] / z + self.cy
        return np.column_stack([u, v, z])

    def project_world(self, X_WC: RigidTransform, p_WQ: np.ndarray) -> np.ndarray:
        """World points (N x 3) -> (N x 3) of (u, v, z) through the camera pose X_WC."""
        p = np.atleast_2d(np.asarray(p_WQ, dtype=float))
        return self.project((X_WC.inverse().multiply(p.T)).T)

    def pixel_grid(self) -> tuple[np.ndarray, np.ndarray]:
        """Normalised ray coordinates ((u - cx) / fx, (v - cy) / fy), each height x width."""
        return self._grid[0], self._grid[1]

    @cached_property
    def _grid(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        xn = ((np.arange(self.width, dtype=np.float32) - self.cx) / self.fx)[None, :]
        yn = ((np.arange(self.height, dtype=np.float32) - self.cy) / self.fy)[:, None]
        shape = (self.height, self.width)
        xg, yg = np.ascontiguousarray(np.broadcast_to(xn, shape)), np.ascontiguousarray(
            np.broadcast_to(yn, shape))
        inv_ray_norm = (1.0 / np.sqrt(xg * xg + yg * yg + 1.0)).astype(np.float32)
        for a in (xg, yg, inv_ray_norm):
            a.flags.writeable = False
        return xg, yg, inv_ray_norm

    @property
    def inverse_ray_norm(self) -> np.ndarray:
        """1 / |((u - cx) / fx, (v - cy) / fy, 1)| per pixel (height x width)."""
        return self._grid[2]

    def backproject(self, depth: np.ndarray) -> np.ndarray:
        """Depth image (H x W, [m]) -> points in the camera frame (H x W x 3) [m]."""
        z = np.asarray(depth)
        if z.shape != (self.height, self.width):
            raise KinectValueError(f"depth must be {self.height} x {self.width}, got {z.shape}")
        xn, yn = self.pixel_grid()
        return np.stack([xn * z, yn * z, z], axis=-1)
