"""The depth-image clue for the grasp-pose disambiguation (paper Sec. III-B).

Where the gripper geometry leaves two hypothesis classes of the object's pose in the
gripper (e.g. a rod held at one end: which way does it point?), the depth image the grasp
was planned on tells: the object's pixels around the grasp point, projected into the
gripper's x-y plane, lie where the true hypothesis puts the object's model points
(``systems.inertial.pose.estimate_grasp_pose``'s ``clue_points_G``, chamfer distance).

``grasp_clue_points`` back-projects the valid depth pixels (pinhole model, Drake camera
frame C: x right, y down, z the view axis), keeps those whose surface is at least
``min_height`` above the floor under the parts (the bin floor) and whose G x-y position is
within ``radius`` of the grasp point and (by default) belong to the grasped part's region
(split from its neighbours at depth jumps), and returns their G x-y coordinates.
"""

from __future__ import annotations

import numpy as np
from pydrake.math import RigidTransform

from models.specs import LAYOUT
from systems.planner.types import CameraIntrinsics


class ClueArgumentError(ValueError):
    """An argument of ``grasp_clue_points`` has the wrong form or is out of range."""


def _as_matrix(X, name: str) -> np.ndarray:
    if isinstance(X, RigidTransform):
        return X.GetAsMatrix4()
    M = np.asarray(X, dtype=float) if X is not None else np.zeros(0)
    if M.shape != (4, 4) or not np.all(np.isfinite(M)):
        raise ClueArgumentError(f"{name} must be a RigidTransform or a finite 4x4 homogeneous "
                                f"transform [m], got shape {M.shape}")
    R = M[:3, :3]
    if not np.allclose(R.T @ R, np.eye(3), atol=1e-6) or np.linalg.det(R) < 0.0 \
            or not np.allclose(M[3], [0.0, 0.0, 0.0, 1.0]):
        raise ClueArgumentError(f"{name} must be a rigid transform (rotation block "
                                "orthonormal, det +1, last row 0 0 0 1)")
    return M


def _depth_array(depth, intrinsics: CameraIntrinsics) -> np.ndarray:
    data = getattr(depth, "data", depth)  # a Drake ImageDepth32F or an array
    D = np.asarray(data, dtype=float)
    if D.ndim == 3 and D.shape[2] == 1:
        D = D[:, :, 0]
    if D.shape != (intrinsics.height, intrinsics.width):
        raise ClueArgumentError(
            f"depth must be a (height, width) = ({intrinsics.height}, {intrinsics.width}) "
            f"image [m] (or (h, w, 1)), got shape {np.shape(data)}")
    return D


def _default_interior() -> tuple[np.ndarray, np.ndarray]:
    from models.bins import bin_interior_bounds

    lo, hi = bin_interior_bounds(LAYOUT)
    return np.asarray(lo, dtype=float)[:2], np.asarray(hi, dtype=float)[:2]


def grasp_clue_points(depth, intrinsics: CameraIntrinsics, X_WC, X_WG, radius: float = 0.15,
                      min_height: float = 0.005, floor_z: float | None = None,
                      max_points: int = 400, interior_xy=None, segment: bool = True,
                      edge_jump: float = 0.008, seed_radius: float = 0.03) -> np.ndarray:
    """(K, 2) x-y coordinates in G [m] of the object pixels near the grasp.

    Args:
        depth: (height, width) or (height, width, 1) depth image [m] along C_z (or a Drake
            ImageDepth32F); NaN, +-inf and 0 (or negative) are no data.
        intrinsics: the camera's pinhole intrinsics.
        X_WC: the camera pose in W (RigidTransform or 4x4).
        X_WG: the planned gripper pose at the grasp in W (RigidTransform or 4x4).
        radius: keep pixels whose G x-y position is within this of G's origin [m].
        min_height: keep surfaces at least this far above the floor [m].
        floor_z: the floor's height in W [m]; None: the bin floor (LAYOUT.bin_floor_top_z).
        max_points: subsample (evenly, in image order: deterministic) to at most this many.
        interior_xy: ((x0, y0), (x1, y1)) in W [m]: keep only points inside (the bin walls
            are not objects); None: the bin interior when ``floor_z`` is None, else no bound.
        segment: keep only the grasped part's pixels: the object pixels split into regions
            at depth jumps above ``edge_jump`` [m] between neighbouring pixels, and the
            region with the most pixels within ``seed_radius`` [m] of the grasp point (in
            G x-y: the rim around the jaws) is kept.  Neighbouring parts in a pile would
            otherwise pull the chamfer towards the hypothesis that covers them.
    """
    if not isinstance(intrinsics, CameraIntrinsics):
        raise ClueArgumentError(f"intrinsics must be a CameraIntrinsics, got "
                                f"{type(intrinsics).__name__}")
    for name, value, lowest in (("radius", radius, "> 0"), ("min_height", min_height, ">= 0")):
        ok = isinstance(value, int | float) and np.isfinite(value) and \
            (value > 0.0 if name == "radius" else value >= 0.0)
        if not ok:
            raise ClueArgumentError(f"{name} must be a finite number {lowest} [m], "
                                    f"got {value!r}")
    if not isinstance(max_points, int | np.integer) or isinstance(max_points, bool) \
            or max_points < 1:
        raise ClueArgumentError(f"max_points must be an int >= 1, got {max_points!r}")
    if floor_z is not None and not (isinstance(floor_z, int | float) and np.isfinite(floor_z)):
        raise ClueArgumentError(f"floor_z must be a finite number [m] or None, got {floor_z!r}")
    D = _depth_array(depth, intrinsics)
    T_WC = _as_matrix(X_WC, "X_WC")
    T_WG = _as_matrix(X_WG, "X_WG")
    if interior_xy is None and floor_z is None:
        interior_xy = _default_interior()
    if interior_xy is not None:
        lo, hi = (np.asarray(b, dtype=float).reshape(-1) for b in interior_xy)
        if lo.shape != (2,) or hi.shape != (2,) or np.any(hi <= lo):
            raise ClueArgumentError("interior_xy must be ((x0, y0), (x1, y1)) [m] with "
                                    f"x1 > x0 and y1 > y0, got {interior_xy!r}")
    z_floor = LAYOUT.bin_floor_top_z if floor_z is None else float(floor_z)

    with np.errstate(invalid="ignore"):
        valid = np.isfinite(D) & (D > 0.0)
    v, u = np.nonzero(valid)
    if len(u) == 0:
        return np.zeros((0, 2))
    z = D[v, u]
    p_C = np.stack([(u - intrinsics.cx) / intrinsics.fx * z,
                    (v - intrinsics.cy) / intrinsics.fy * z, z])
    p_W = T_WC[:3, :3] @ p_C + T_WC[:3, 3:4]
    keep = p_W[2] >= z_floor + min_height
    if interior_xy is not None:
        keep &= np.all((p_W[:2] > lo[:, None]) & (p_W[:2] < hi[:, None]), axis=0)
    R_GW = T_WG[:3, :3].T
    p_G = R_GW @ (p_W - T_WG[:3, 3:4])
    r = np.hypot(p_G[0], p_G[1])
    keep &= r <= radius
    if segment and np.any(keep):
        keep &= _grasped_region(D, v, u, keep, r <= seed_radius, edge_jump)
    pts = p_G[:2, keep].T
    if len(pts) > max_points:
        idx = np.linspace(0, len(pts) - 1, max_points).round().astype(int)
        pts = pts[idx]
    return np.ascontiguousarray(pts, dtype=float)


def _grasped_region(D, v, u, keep, seed, edge_jump: float) -> np.ndarray:
    """Which of the pixels (v, u) belong to the region of ``keep`` pixels, split at depth
    jumps > edge_jump, that holds the most ``seed`` pixels (all False if none does)."""
    from scipy import ndimage

    if not isinstance(edge_jump, int | float) or not np.isfinite(edge_jump) or edge_jump <= 0:
        raise ClueArgumentError(f"edge_jump must be a finite number > 0 [m], got {edge_jump!r}")
    mask = np.zeros(D.shape, dtype=bool)
    mask[v[keep], u[keep]] = True
    Z = np.where(mask, D, np.nan)
    # a pixel at a jump to a neighbour (or next to no data / the floor) is an edge pixel
    edge = np.zeros_like(mask)
    with np.errstate(invalid="ignore"):
        dv = np.abs(np.diff(Z, axis=0)) > edge_jump
        du = np.abs(np.diff(Z, axis=1)) > edge_jump
    edge[:-1] |= dv
    edge[1:] |= dv
    edge[:, :-1] |= du
    edge[:, 1:] |= du
    labels, n = ndimage.label(mask & ~edge)
    if n == 0:
        return np.zeros(len(v), dtype=bool)
    seeded = labels[v[keep & seed], u[keep & seed]]
    seeded = seeded[seeded > 0]
    if len(seeded) == 0:
        return np.zeros(len(v), dtype=bool)
    best = np.bincount(seeded).argmax()
    region = labels == best
    # give the region back its own edge pixels (those next to it without a jump to it)
    grown = ndimage.binary_dilation(region) & mask
    with np.errstate(invalid="ignore"):
        near = np.abs(Z - ndimage.grey_dilation(np.where(region, D, -np.inf), size=3)) \
            <= edge_jump
    region |= grown & near & edge
    return region[v, u]
