"""Placing parts into a bin: the "fits the bin" check and seeded, non-overlapping drop poses.

Drop poses are sampled on a height map of the bin interior: each part gets a random
orientation and a random position whose axis-aligned footprint lies inside the interior;
it is lifted ``drop_height`` above everything already placed under its footprint, so the
initial axis-aligned boxes of the parts never overlap.  Half of the samples are uniformly
random orientations, half lie on the part's largest face with a random yaw; of
``candidates`` samples the one with the lowest top is kept, which keeps the stack (and
the impact speeds) low: 20 piston rods otherwise start up to 1 m high and one was thrown
out of the pile at 140 m/s.
"""

from __future__ import annotations

import numpy as np
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RigidTransform, RotationMatrix

WALL_MARGIN = 0.002  # clearance kept between a dropped part and the walls [m] (assumed)


class BinFitError(ValueError):
    """A part cannot fit the bin interior in any orientation."""


def _sorted_extents(spec) -> np.ndarray:
    lo, hi = spec.aabb_O
    return np.sort(hi - lo)


def part_fits_bin(spec, bounds: tuple[np.ndarray, np.ndarray]) -> bool:
    """True if the part's object-frame bounding box fits the interior lying on a face."""
    lo, hi = bounds
    a, b, c = _sorted_extents(spec)
    y_in, x_in = np.sort(hi[:2] - lo[:2] - 2 * WALL_MARGIN)
    return bool(c <= x_in and b <= y_in and a <= hi[2] - lo[2])


def check_part_fits_bin(spec, bounds: tuple[np.ndarray, np.ndarray]) -> None:
    if not part_fits_bin(spec, bounds):
        lo, hi = bounds
        raise BinFitError(
            f"part {spec.name!r} ({spec.sdf}) cannot fit the bin: its extents "
            f"{np.round(_sorted_extents(spec), 4).tolist()} m must fit within the interior "
            f"{np.round(hi - lo, 4).tolist()} m (less {WALL_MARGIN} m per wall)"
        )


def random_rotation(rng: np.random.Generator) -> RotationMatrix:
    """A rotation uniformly distributed over SO(3)."""
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    return RotationMatrix(Quaternion(q))


def _lying_rotation(spec) -> RotationMatrix:
    """Longest object-frame extent along W x, the middle along W y, shortest along z."""
    lo, hi = spec.aabb_O
    order = np.argsort(hi - lo)[::-1]
    R_OW = np.eye(3)[:, order]  # column j = the O axis that goes to W axis j
    if np.linalg.det(R_OW) < 0:
        R_OW[:, 2] *= -1
    return RotationMatrix(R_OW.T)


def drop_poses(
    specs: list,
    bounds: tuple[np.ndarray, np.ndarray],
    drop_height: float,
    rng: np.random.Generator,
    cell: float = 0.005,
    candidates: int = 12,
    max_tries: int = 60,
    occupied: list[tuple[np.ndarray, np.ndarray]] = (),
) -> list[RigidTransform]:
    """Seeded initial poses X_WO above the bin (see the module docstring).

    Args:
        bounds: the bin interior (lo, hi) [m]; drop_height: gap under each part [m];
        cell: height-map resolution [m]; candidates: samples kept per part;
        occupied: world AABBs (lo, hi) of parts already in the bin [m].
    """
    lo, hi = bounds
    nx = max(1, int(np.ceil((hi[0] - lo[0]) / cell)))
    ny = max(1, int(np.ceil((hi[1] - lo[1]) / cell)))
    height = np.full((nx, ny), lo[2])
    for b_lo, b_hi in occupied:
        i0, j0 = (np.floor((b_lo[:2] - lo[:2]) / cell).astype(int)).clip(0, [nx - 1, ny - 1])
        i1, j1 = (np.ceil((b_hi[:2] - lo[:2]) / cell).astype(int)).clip(1, [nx, ny])
        height[i0:i1, j0:j1] = np.maximum(height[i0:i1, j0:j1], b_hi[2])
    m = WALL_MARGIN
    poses = []
    for spec in specs:
        check_part_fits_bin(spec, bounds)
        hull = spec.hull_points_O - spec.p_OBcm
        best = None
        tries = 0
        while tries < max_tries and (best is None or tries < candidates):
            tries += 1
            if tries % 2:  # a uniformly random orientation
                R = random_rotation(rng)
            else:  # lying on its largest face, random yaw, either side up
                flip = RotationMatrix.MakeXRotation(np.pi * rng.integers(2))
                yaw = RotationMatrix.MakeZRotation(rng.uniform(-np.pi, np.pi))
                R = yaw @ flip @ _lying_rotation(spec)
            sample = _sample(hull, R, lo, hi, m, rng, height, cell)
            if sample is not None and (best is None or sample[0] < best[0]):
                best = sample
        if best is None:  # nothing fitted: lay it flat along the bin's long side
            R = RotationMatrix.MakeZRotation(np.pi * rng.integers(2)) @ _lying_rotation(spec)
            best = _sample(hull, R, lo, hi, m, rng, height, cell)
        _, z_base, R, p_xy, ext_lo, ext_hi, (i0, i1, j0, j1) = best
        p_Wcm = np.array([p_xy[0], p_xy[1], z_base + drop_height - ext_lo[2]])
        height[i0:i1, j0:j1] = p_Wcm[2] + ext_hi[2]
        poses.append(RigidTransform(R, p_Wcm - R.multiply(spec.p_OBcm)))
    return poses


def _sample(hull, R, lo, hi, m, rng, height, cell):
    pts = hull @ R.matrix().T
    ext_lo, ext_hi = pts.min(axis=0), pts.max(axis=0)
    x_min, x_max = lo[0] + m - ext_lo[0], hi[0] - m - ext_hi[0]
    y_min, y_max = lo[1] + m - ext_lo[1], hi[1] - m - ext_hi[1]
    if x_min > x_max or y_min > y_max:
        return None
    p_xy = np.array([rng.uniform(x_min, x_max), rng.uniform(y_min, y_max)])
    i0 = int(np.floor((p_xy[0] + ext_lo[0] - lo[0]) / cell))
    i1 = int(np.ceil((p_xy[0] + ext_hi[0] - lo[0]) / cell))
    j0 = int(np.floor((p_xy[1] + ext_lo[1] - lo[1]) / cell))
    j1 = int(np.ceil((p_xy[1] + ext_hi[1] - lo[1]) / cell))
    i0, j0 = max(i0, 0), max(j0, 0)
    z_base = float(height[i0:i1, j0:j1].max())
    z_top = z_base + ext_hi[2] - ext_lo[2]
    return z_top, z_base, R, p_xy, ext_lo, ext_hi, (i0, i1, j0, j1)
