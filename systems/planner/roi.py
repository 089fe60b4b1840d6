"""Region of interest from the scenario: the bin's interior projected into the depth image."""

from __future__ import annotations

import math

import numpy as np
from pydrake.math import RigidTransform

from systems.planner.types import CameraIntrinsics, PlannerInputError


def project(p_WP: np.ndarray, X_WC: RigidTransform, intrinsics: CameraIntrinsics) -> np.ndarray:
    """Pixel (u, v) of world points (N, 3) [m] -> (N, 2) [px]; points must be in front."""
    p_CP = X_WC.inverse().multiply(np.atleast_2d(p_WP).T).T
    if np.any(p_CP[:, 2] <= 0):
        raise PlannerInputError("points to project must lie in front of the camera (z_C > 0)")
    u = intrinsics.fx * p_CP[:, 0] / p_CP[:, 2] + intrinsics.cx
    v = intrinsics.fy * p_CP[:, 1] / p_CP[:, 2] + intrinsics.cy
    return np.stack([u, v], axis=1)


def roi_from_box(lo_W: np.ndarray, hi_W: np.ndarray, X_WC: RigidTransform,
                 intrinsics: CameraIntrinsics, margin: float = 0.0) -> tuple[int, int, int, int]:
    """Pixels (u0, v0, u1, v1), half-open, whose rays stay inside the axis-aligned box
    [lo_W, hi_W] (e.g. the bin interior, ``models.bins.bin_interior_bounds``) at both its
    bottom and its top face, shrunk by ``margin`` [m] on every side.

    The box's bottom and top rectangles are projected; the roi is the intersection of
    their pixel bounding boxes (for a camera looking down into the bin).
    """
    lo_W, hi_W = np.asarray(lo_W, float), np.asarray(hi_W, float)
    if lo_W.shape != (3,) or hi_W.shape != (3,) or np.any(hi_W - lo_W <= 2 * margin):
        raise PlannerInputError(f"box corners must be (3,) with hi > lo + 2 margin [m], "
                                f"got lo={lo_W}, hi={hi_W}, margin={margin}")
    x0, y0 = lo_W[0] + margin, lo_W[1] + margin
    x1, y1 = hi_W[0] - margin, hi_W[1] - margin
    bounds = []
    for z in (lo_W[2], hi_W[2]):
        uv = project(np.array([[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z]]),
                     X_WC, intrinsics)
        bounds.append((uv.min(axis=0), uv.max(axis=0)))
    lo_uv = np.maximum(bounds[0][0], bounds[1][0])
    hi_uv = np.minimum(bounds[0][1], bounds[1][1])
    u0 = max(0, math.ceil(lo_uv[0]))
    v0 = max(0, math.ceil(lo_uv[1]))
    u1 = min(intrinsics.width, math.floor(hi_uv[0]) + 1)
    v1 = min(intrinsics.height, math.floor(hi_uv[1]) + 1)
    if u1 <= u0 or v1 <= v0:
        raise PlannerInputError("the box does not project into the image")
    return u0, v0, u1, v1


def bin_roi(X_WC: RigidTransform, intrinsics: CameraIntrinsics,
            margin: float = 0.0) -> tuple[int, int, int, int]:
    """Roi of the cell's bin interior (``models.bins.bin_interior_bounds()``)."""
    from models.bins import bin_interior_bounds

    lo, hi = bin_interior_bounds()
    return roi_from_box(lo, hi, X_WC, intrinsics, margin)


def kinect_X_WC() -> RigidTransform:
    """The cell's Kinect pose: at ``LAYOUT.p_WC``, looking straight down, R_WC = RotX(pi)."""
    from pydrake.math import RotationMatrix

    from models.specs import LAYOUT

    return RigidTransform(RotationMatrix.MakeXRotation(math.pi), LAYOUT.p_WC)
