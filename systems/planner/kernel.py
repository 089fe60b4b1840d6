"""The rotationally symmetric gripper kernel K_G and its perspective scaling (paper Sec. II-B).

The kernel is generated from the gripper's jaw and palm boxes (``models.specs.GripperSpec``):
each jaw is a rectangle ``jaw_size[0]`` (along the jaw axis x) by ``jaw_size[1]`` (along y);
swept through all rotations about the approach axis it covers an annulus.

Outer grasp (jaws close from outside onto a high object):
  * centre disc r < opening_max / 2: the region enclosed by the open jaws, where the object
    is; weighted by a cone (1 - r / r_centre) so that the maximum of C sits at the centre
    of an object instead of on a plateau;
  * annulus [opening_max / 2, hypot(opening_max / 2 + jaw_x, jaw_y / 2)]: the open jaws
    swept over all orientations, where free (low) space is needed;
Inner grasp (closed jaws enter a hole and open against its wall):
  * centre disc r < hypot(opening_min / 2 + jaw_x, jaw_y / 2): the closed jaws swept over
    all orientations, where the hole is;
  * annulus one jaw thickness wide beyond it: the wall the jaws open against.
The support reaches the palm's circumscribed radius (zero weight beyond the jaws' annulus),
so a patch "sized like the filter kernel" covers the palm footprint.

Weights: centre normalised to +1, annulus to -1.  Applied to the height -I_D, the
correlation C is the cone-weighted mean height of the centre minus the mean height of the
annulus [m]: high for "high region with low surroundings" (outer), low for holes (inner).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from models.specs import GripperSpec
from systems.planner.types import GraspMode, PlannerInputError

_SUPERSAMPLE = 4  # sub-samples per pixel and axis when rasterising the kernel


@dataclass(frozen=True)
class KernelRadii:
    centre: float  # outer radius of the centre disc [m]
    annulus_in: float  # [m]
    annulus_out: float  # [m]
    support: float  # kernel support radius (palm's circumscribed radius) [m]


@functools.lru_cache(maxsize=16)
def kernel_radii(gripper: GripperSpec, mode: GraspMode) -> KernelRadii:
    """Radii of K_G's zones, from the jaw and palm geometry [m]."""
    jaw_x, jaw_y = gripper.jaw_size[0], gripper.jaw_size[1]
    palm_r = math.hypot(gripper.palm_size[0] / 2.0, gripper.palm_size[1] / 2.0)
    if mode is GraspMode.OUTER:
        r_c = gripper.opening_max / 2.0
        r_out = math.hypot(gripper.opening_max / 2.0 + jaw_x, jaw_y / 2.0)
        return KernelRadii(r_c, r_c, r_out, max(palm_r, r_out))
    r_c = math.hypot(gripper.opening_min / 2.0 + jaw_x, jaw_y / 2.0)
    r_out = r_c + jaw_x
    return KernelRadii(r_c, r_c, r_out, max(palm_r, r_out))


def pixel_size(depth: float, fx: float, fy: float) -> tuple[float, float]:
    """Metric size of one pixel at ``depth`` by the intercept theorem: (depth/fx, depth/fy) [m]."""
    if not (np.isfinite(depth) and depth > 0):
        raise PlannerInputError(f"depth for the pixel size must be finite and > 0 [m], "
                                f"got {depth}")
    return depth / fx, depth / fy


def make_kernel(gripper: GripperSpec, mode: GraspMode, pixel_x: float,
                pixel_y: float) -> np.ndarray:
    """K'_G rasterised at pixel size (pixel_x, pixel_y) [m]: odd square float32 array.

    Centre weights sum to +1, annulus weights to -1 (zero mean: flat surfaces give C = 0).
    """
    if not (pixel_x > 0 and pixel_y > 0):
        raise PlannerInputError(f"pixel size must be > 0 [m], got {pixel_x}, {pixel_y}")
    radii = kernel_radii(gripper, mode)
    half_u = max(1, math.ceil(radii.support / pixel_x))
    half_v = max(1, math.ceil(radii.support / pixel_y))
    half = max(half_u, half_v)
    offsets = (np.arange(_SUPERSAMPLE) + 0.5) / _SUPERSAMPLE - 0.5
    grid = np.arange(-half, half + 1)
    xs = (grid[:, None] + offsets[None, :]).ravel() * pixel_x  # (n * S,)
    ys = (grid[:, None] + offsets[None, :]).ravel() * pixel_y
    r = np.hypot(xs[None, :], ys[:, None])  # rows = y, cols = x
    pos = np.where(r < radii.centre, 1.0 - r / radii.centre, 0.0)
    neg = ((r >= radii.annulus_in) & (r < radii.annulus_out)).astype(float)
    n = 2 * half + 1
    shape = (n, _SUPERSAMPLE, n, _SUPERSAMPLE)
    pos = pos.reshape(shape).mean(axis=(1, 3))
    neg = neg.reshape(shape).mean(axis=(1, 3))
    if pos.sum() <= 0 or neg.sum() <= 0:
        raise PlannerInputError(f"pixel size {pixel_x, pixel_y} m is too coarse for the "
                                f"gripper kernel")
    return (pos / pos.sum() - neg / neg.sum()).astype(np.float32)


def kernel_radius_px(kernel: np.ndarray) -> float:
    """Outer radius of the annulus (the outermost non-zero weight) [px]: for tests/figures."""
    half = kernel.shape[0] // 2
    ys, xs = np.nonzero(np.abs(kernel) > 1e-9)
    return float(np.max(np.hypot(xs - half, ys - half)))
