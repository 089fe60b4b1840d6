"""Algorithm 1 of the paper: gripper pose estimation by matched filtering of the depth image.

``plan(depth, intrinsics, X_WC, gripper, params)`` returns a ``PlanResult`` whose status is
FOUND (ranked valid poses), NO_CANDIDATE or INVALID_INPUT; it never raises on bad image data.

Steps (paper Sec. II-B/C): global minimum M_d of I_D -> pixel size s = M_d / f (intercept
theorem) -> kernel K'_G from the gripper geometry -> C = correlation of the height -I_D with
K'_G -> extrema of C (maxima for outer grasps, minima for inner grasps) in the region of
interest, best first -> for each: z, patch -> binary -> skeleton -> line -> Phi, d_a from the
jaw footprints, palm check; accept or delete the local area of C and continue -> pixel to world.

Speed: C is computed at 1/k resolution (``params.correlation_downsample``) and only where
extrema can be proposed: the ROI plus the non-maximum-suppression radius (``_correlate``:
``cv2.matchTemplate`` on that window of the image, continued by replicating the working
crop's border, i.e. the values ``cv2.filter2D(..., BORDER_REPLICATE)`` gives there).  Every
hypothesis is then evaluated at full resolution, so the downsampling only affects which
extrema are proposed, not the pose accuracy.  ``python -m benchmarks.planner_ab`` checks
that a change computes the same poses as a git revision and compares their latencies.
"""

from __future__ import annotations

import functools
import math
import time

import cv2
import numpy as np
from pydrake.math import RigidTransform, RotationMatrix

from models.specs import GRIPPER, GripperSpec
from systems.planner.evaluate import Container, Scene, evaluate
from systems.planner.kernel import kernel_radii, make_kernel
from systems.planner.types import (
    CameraIntrinsics,
    GraspMode,
    GraspPose,
    Hypothesis,
    PlanDebug,
    PlannerParams,
    PlanResult,
    PlanStatus,
    Verdict,
)


def as_depth_array(depth) -> tuple[np.ndarray | None, str]:
    """Validate a depth image: (H, W) or (H, W, 1) floating array [m] -> float32 (H, W)."""
    if hasattr(depth, "data") and not isinstance(depth, np.ndarray):
        depth = depth.data  # a Drake ImageDepth32F
    if not isinstance(depth, np.ndarray):
        return None, f"depth must be a numpy array or ImageDepth32F, got {type(depth).__name__}"
    if depth.ndim == 3 and depth.shape[2] == 1:
        depth = depth[:, :, 0]
    if depth.ndim != 2 or depth.shape[0] < 3 or depth.shape[1] < 3:
        return None, f"depth must have shape (H, W) or (H, W, 1), got {depth.shape}"
    if not np.issubdtype(depth.dtype, np.floating):
        return None, (f"depth must be floating point in metres, got dtype {depth.dtype} "
                      "(convert 16-bit millimetre images first)")
    return np.ascontiguousarray(depth, dtype=np.float32), ""


def _roi_bounds(params: PlannerParams, w: int, h: int) -> tuple[int, int, int, int]:
    if params.roi is None:
        return 0, 0, w, h
    u0, v0, u1, v1 = params.roi
    return max(u0, 0), max(v0, 0), min(u1, w), min(v1, h)


def _pose(ev, intrinsics, X_WC, score) -> GraspPose:
    R_CG = RotationMatrix.MakeZRotation(ev.phi)
    X_CG = RigidTransform(R_CG, ev.p_CG)
    X_WG = X_WG_grasp = None
    if X_WC is not None:
        X_WG = X_WC @ X_CG
        X_WG_grasp = X_WG @ RigidTransform([0.0, 0.0, ev.approach_depth])
    return GraspPose(u=ev.u, v=ev.v, phi=ev.phi, z=float(ev.p_CG[2]), d_a=ev.d_a,
                     approach_depth=ev.approach_depth, score=score, width=ev.width,
                     p_CG=ev.p_CG, X_WG=X_WG, X_WG_grasp=X_WG_grasp, clearance=ev.clearance,
                     lever=ev.lever)


def checked_depth(depth, intrinsics: CameraIntrinsics):
    """(the depth image as an H x W float array, None), or (None, an INVALID_INPUT result
    saying what is wrong with it)."""
    D, msg = as_depth_array(depth)
    if D is None:
        return None, PlanResult(PlanStatus.INVALID_INPUT, message=msg)
    h, w = D.shape
    if (w, h) != (intrinsics.width, intrinsics.height):
        return None, PlanResult(PlanStatus.INVALID_INPUT, message=(
            f"depth is {w}x{h} px but the intrinsics say {intrinsics.width}x{intrinsics.height}"))
    return D, None


def plan(depth, intrinsics: CameraIntrinsics, X_WC: RigidTransform | None = None,
         gripper: GripperSpec = GRIPPER, params: PlannerParams | None = None) -> PlanResult:
    """Algorithm 1 on one depth image [m]; see the module docstring."""
    t_start, c_start = time.perf_counter(), time.thread_time()
    params = params or PlannerParams()
    D, invalid = checked_depth(depth, intrinsics)
    if invalid is not None:
        return invalid
    h, w = D.shape
    u0, v0, u1, v1 = _roi_bounds(params, w, h)
    if u1 <= u0 or v1 <= v0:
        return PlanResult(PlanStatus.INVALID_INPUT, message="roi lies outside the image")
    if params.container is not None and X_WC is None:
        return PlanResult(PlanStatus.INVALID_INPUT, message=(
            "params.container (the bin interior in W) needs the camera pose X_WC"))
    radii = kernel_radii(gripper, params.mode)
    roi_raw = np.ascontiguousarray(D[v0:v1:2, u0:u1:2])  # every 2nd pixel: only bounds
    roi_valid = _valid_255(roi_raw)  # the working crop
    if not cv2.countNonZero(roi_valid):
        return PlanResult(PlanStatus.INVALID_INPUT, message="no valid depth pixel in the roi",
                          total_s=time.perf_counter() - t_start)
    # Working crop: the roi plus every pixel a footprint or the kernel can reach (bounded
    # with the raw depth range, before despiking); all later steps run on this crop.
    z_lo, z_hi = (float(z) for z in cv2.minMaxLoc(roi_raw, roi_valid)[:2])
    growth = max(z_hi / z_lo - 1.0, 0.0)
    off_u = max(abs(u0 - intrinsics.cx), abs(u1 - intrinsics.cx))
    off_v = max(abs(v0 - intrinsics.cy), abs(v1 - intrinsics.cy))
    # Twice the support: the grasp centre may move by up to a window half-width from its
    # hypothesis, and the palm's footprint reaches the support radius beyond it.
    margin_u = math.ceil(2.0 * radii.support * intrinsics.fx / z_lo + off_u * growth) + 2
    margin_v = math.ceil(2.0 * radii.support * intrinsics.fy / z_lo + off_v * growth) + 2
    wu0, wv0 = max(u0 - margin_u, 0), max(v0 - margin_v, 0)
    wu1, wv1 = min(u1 + margin_u, w), min(v1 + margin_v, h)
    Dw = D[wv0:wv1, wu0:wu1]
    valid_255 = _valid_255(Dw)
    valid_u8 = np.bitwise_and(valid_255, 1)  # 0/1
    valid = valid_u8.view(bool)
    if not cv2.countNonZero(valid_u8):
        return PlanResult(PlanStatus.INVALID_INPUT, message="no valid depth pixel in the roi",
                          total_s=time.perf_counter() - t_start)
    z_far = float(cv2.minMaxLoc(Dw, valid_u8)[1])  # masked: NaN/inf pixels are never read
    filled = np.full(Dw.shape, z_far, np.float32)
    cv2.copyTo(Dw, valid_u8, filled)
    filled = cv2.medianBlur(filled, 3)  # removes single-pixel spikes before M_d and C
    z_near = float(cv2.minMaxLoc(filled, valid_u8)[0])  # nearest valid surface of the crop
    if params.mode is GraspMode.INNER:
        # Inner grasps: an invalid pixel takes the nearest surface within _FILL_PX px (an
        # unknown pixel in a bore's ring is wall, not hole).  Otherwise a shadowed or
        # invalid rim point opens the basin (the bore is not proposed, or is rejected as an
        # open hole) and the jaws' footprints ignore what may be wall.
        box = _rect(2 * _FILL_PX + 1)
        near = cv2.erode(filled, box)
        valid_255 = cv2.dilate(valid_255, box)  # known: data within _FILL_PX px
        known_u8 = np.bitwise_and(valid_255, 1)
        np.copyto(filled, near, where=known_u8.view(bool) & ~valid)
        valid_u8 = known_u8
        valid = valid_u8.view(bool)
    ru0, rv0, ru1, rv1 = u0 - wu0, v0 - wv0, u1 - wu0, v1 - wv0  # roi in the crop
    M_d = float(cv2.minMaxLoc(filled[rv0:rv1, ru0:ru1],
                              np.ascontiguousarray(valid_u8[rv0:rv1, ru0:ru1]))[0])  # global min
    crop = _crop_intrinsics(intrinsics, wu0, wv0, wu1, wv1)

    # Correlation at 1/k resolution; s = M_d / f by the intercept theorem (M_d rounded to
    # 1 % bins, i.e. the kernel to a third of a pixel, so that kernels can be cached).
    k = params.correlation_downsample
    hk, wk = max(1, (wv1 - wv0) // k), max(1, (wu1 - wu0) // k)
    small = filled[:hk * k, :wk * k]
    if k > 1:
        small = cv2.resize(small, (wk, hk), interpolation=cv2.INTER_AREA)
    M_q = math.exp(round(math.log(max(M_d, 1e-3)) / _SCALE_BIN) * _SCALE_BIN)
    px_x, px_y = M_q * k / intrinsics.fx, M_q * k / intrinsics.fy
    kernel = _kernel(gripper, params.mode, px_x, px_y)
    r_nms = max(1, int(round(params.suppression_radius / px_x)))
    # C is needed only where extrema may lie (the roi) and where the non-maximum
    # suppression looks (r_nms around it): region [sr0, sr1) x [sc0, sc1) of the 1/k image.
    qr0, qr1 = rv0 // k, min(-(-rv1 // k), hk)  # the roi at 1/k
    qc0, qc1 = ru0 // k, min(-(-ru1 // k), wk)
    sr0, sr1 = max(qr0 - r_nms, 0), min(qr1 + r_nms, hk)
    sc0, sc1 = max(qc0 - r_nms, 0), min(qc1 + r_nms, wk)
    # C = K'_G correlated with the height -I_D.
    C = -_correlate(small, kernel, sr0, sr1, sc0, sc1)
    S = -C if params.mode is GraspMode.INNER else C  # inner grasps: the minima of C
    # Hypotheses: centre in the roi and valid, local maximum of S, S > min_score.
    mask = np.zeros(S.shape, dtype=np.uint8)
    mask[qr0 - sr0:qr1 - sr0, qc0 - sc0:qc1 - sc0] = 1
    valid_small = valid_u8[sr0 * k:sr1 * k, sc0 * k:sc1 * k]
    if k == 2:  # more than half of each 2 x 2 block valid: the block mean of 0/255 is
        # rounded (255 n + 2) / 4, >= 191 for n >= 3 of 4 valid, <= 128 for n <= 2
        valid_small = cv2.resize(valid_255[sr0 * k:sr1 * k, sc0 * k:sc1 * k],
                                 (sc1 - sc0, sr1 - sr0), interpolation=cv2.INTER_AREA) > 160
    elif k > 1:
        valid_small = cv2.resize(valid_small.astype(np.float32), (sc1 - sc0, sr1 - sr0),
                                 interpolation=cv2.INTER_AREA) > 0.5
    mask &= valid_small
    basin = None
    if params.mode is GraspMode.INNER:  # only enclosed holes (bores), not gaps between parts:
        # tested per hypothesis in the loop below (is_enclosed: one flood fill each).
        # A basin enclosed within the window (the kernel's support around the hypothesis;
        # the roi's border counts as open) is enclosed within the roi; a wider one would
        # be rejected as an open hole by the evaluation, whose window is that size.
        basin = small[qr0:qr1, qc0:qc1]
        r_basin = math.ceil(radii.support * intrinsics.fx / (M_d * k))
    rows, cols = _local_maxima(S, r_nms, params.min_score, mask.view(bool))
    order = np.argsort(-S[rows, cols], kind="stable")
    rows, cols = rows[order], cols[order]
    t_corr, c_corr = time.perf_counter(), time.thread_time()

    container = None
    if params.container is not None:
        container = Container(X_WC.rotation().matrix(), X_WC.translation().copy(),
                              np.asarray(params.container[0]), np.asarray(params.container[1]))
    scene = Scene(filled, valid, crop, gripper, params, radii, M_d, z_far, z_near, container)
    debug = None
    if params.keep_debug:
        debug = PlanDebug(C, (wu0 + sc0 * k, wv0 + sr0 * k), k, kernel, M_d, (u0, v0, u1, v1))
    result = PlanResult(PlanStatus.NO_CANDIDATE, debug=debug)
    taken: list[tuple[int, int]] = []
    r2 = r_nms * r_nms
    for rr, cc in zip(rows.tolist(), cols.tolist()):
        if len(result.hypotheses) >= params.max_hypotheses:
            break
        if any((rr - a) ** 2 + (cc - b) ** 2 <= r2 for a, b in taken):
            continue  # inside a deleted local area of C
        if basin is not None:  # inner: enclosed within the hypothesis' evaluation window
            br, bc = rr + sr0 - qr0, cc + sc0 - qc0
            b0, b1 = max(br - r_basin, 0), br + r_basin + 1
            c0, c1 = max(bc - r_basin, 0), bc + r_basin + 1
            if not is_enclosed(np.ascontiguousarray(basin[b0:b1, c0:c1]), br - b0, bc - c0,
                               params.min_score):
                continue  # not an extremum of an enclosed hole: no hypothesis
        taken.append((rr, cc))
        du, dv = _subpixel(S, rr, cc)
        u = (cc + sc0 + du + 0.5) * k - 0.5  # crop pixel coordinates
        v = (rr + sr0 + dv + 0.5) * k - 0.5
        score = float(S[rr, cc])
        ev = evaluate(scene, u, v, want_patch=params.keep_debug)
        if ev.verdict is Verdict.OFF_CENTRE and params.recentre:
            ev = _recentred(scene, ev, params.keep_debug)
        if ev.verdict is Verdict.ACCEPTED and not (ru0 <= ev.u < ru1 and rv0 <= ev.v < rv1):
            ev.verdict = Verdict.OUTSIDE_ROI
        if ev.patch is not None and debug is not None:
            ev.patch.origin = (ev.patch.origin[0] + wu0, ev.patch.origin[1] + wv0)
            ev.patch.index = len(result.hypotheses)
            debug.patches.append(ev.patch)
        result.hypotheses.append(Hypothesis(u + wu0, v + wv0, score, ev.verdict, ev.phi,
                                            ev.d_a))
        if ev.verdict is Verdict.ACCEPTED:
            ev.u, ev.v = ev.u + wu0, ev.v + wv0
            result.poses.append(_pose(ev, intrinsics, X_WC, score))
            if len(result.poses) >= params.max_poses:
                break
    t_end, c_end = time.perf_counter(), time.thread_time()
    if result.poses:
        result.status = PlanStatus.FOUND
    else:
        result.message = (f"no valid pose among {len(result.hypotheses)} hypotheses"
                          if result.hypotheses else "no extremum of C above min_score in the roi")
    result.correlation_s = t_corr - t_start
    result.evaluation_s = t_end - t_corr
    result.total_s = t_end - t_start
    result.correlation_cpu_s = c_corr - c_start
    result.evaluation_cpu_s = c_end - c_corr
    return result


def _recentred(scene: Scene, ev, want_patch: bool):
    """An OFF_CENTRE evaluation tried again nearer the object's centroid: at the points a
    share ``_RECENTRE`` of its lever along G_y away (the centroid first); the first
    accepted evaluation there, else ``ev``.  Each is a full evaluation of its own (centre,
    Phi, footprints and lever recomputed at that point)."""
    x, y, z = (float(c) for c in ev.p_CG)
    crop = scene.intrinsics
    gy = (-math.sin(ev.phi), math.cos(ev.phi))  # G_y in C
    for share in _RECENTRE:
        xs, ys = x + share * ev.lever * gy[0], y + share * ev.lever * gy[1]
        again = evaluate(scene, xs * crop.fx / z + crop.cx, ys * crop.fy / z + crop.cy,
                         want_patch=want_patch)
        if again.verdict is Verdict.ACCEPTED:
            return again
    return ev


_RECENTRE = (1.0, 0.5)  # (assumed) shares of the lever an OFF_CENTRE grasp is moved by
_SCALE_BIN = 0.01  # relative bin of M_d for the kernel cache
_FILL_PX = 1  # (assumed) inner grasps: invalid pixels within this many px of data are filled


_TINY = float(np.finfo(np.float32).tiny)
_FLT_MAX = float(np.finfo(np.float32).max)


def _valid_255(depth: np.ndarray) -> np.ndarray:
    """255 where a depth pixel is a surface (finite and > 0; NaN compares false), else 0:
    ``cv2.inRange(depth, tiny, FLT_MAX)`` as two ``cv2.compare`` and an AND, which cost
    0.6 of it on the working crop (same mask; depths below 1e-38 m count as 0)."""
    valid = cv2.compare(depth, _TINY, cv2.CMP_GE)
    return np.bitwise_and(valid, cv2.compare(depth, _FLT_MAX, cv2.CMP_LE), out=valid)


@functools.lru_cache(maxsize=4)
def _rect(size: int) -> np.ndarray:
    return cv2.getStructuringElement(cv2.MORPH_RECT, (size, size))


def _correlate(image: np.ndarray, kernel: np.ndarray, r0: int, r1: int, c0: int,
               c1: int) -> np.ndarray:
    """Rows [r0, r1) x columns [c0, c1) of the correlation of ``image`` with the odd square
    ``kernel``, the image continued by replicating its border (= ``cv2.filter2D(image,
    CV_32F, kernel, borderType=BORDER_REPLICATE)[r0:r1, c0:c1]``, computed on that
    window only)."""
    h, w = image.shape
    half = kernel.shape[0] // 2
    a0, a1 = max(r0 - half, 0), min(r1 + half, h)
    b0, b1 = max(c0 - half, 0), min(c1 + half, w)
    window = cv2.copyMakeBorder(image[a0:a1, b0:b1], a0 - (r0 - half), (r1 + half) - a1,
                                b0 - (c0 - half), (c1 + half) - b1, cv2.BORDER_REPLICATE)
    return cv2.matchTemplate(window, kernel, cv2.TM_CCORR)


@functools.lru_cache(maxsize=64)
def _crop_intrinsics(intrinsics: CameraIntrinsics, u0: int, v0: int, u1: int,
                     v1: int) -> CameraIntrinsics:
    """The intrinsics of the crop [u0, u1) x [v0, v1) (cached: a few crops per camera)."""
    return CameraIntrinsics(intrinsics.fx, intrinsics.fy, intrinsics.cx - u0,
                            intrinsics.cy - v0, u1 - u0, v1 - v0)


@functools.lru_cache(maxsize=16)
def _disc(radius: int) -> np.ndarray:
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * radius + 1, 2 * radius + 1))


@functools.lru_cache(maxsize=16)
def _disc_parts(radius: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The disc's central 3 x 3 part (a structuring element) and the (row, column) offsets
    of all its pixels (read-only)."""
    disc = _disc(radius)
    centre = np.ascontiguousarray(disc[radius - 1:radius + 2, radius - 1:radius + 2])
    dr, dc = np.nonzero(disc)
    parts = (centre, (dr - radius)[None, :], (dc - radius)[None, :])
    for a in parts:
        a.setflags(write=False)
    return parts


def _local_maxima(S: np.ndarray, radius: int, min_score: float,
                  mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rows and columns (row-major order) of the pixels of ``mask`` (bool) with S > min_score
    and S at least every value of S in the disc of ``radius`` around them (the disc clipped
    to the image): ``np.nonzero((S >= cv2.dilate(S, _disc(radius))) & (S > min_score) &
    mask)``.  Computed as that test with the disc's central 3 x 3 part (a necessary
    condition: a cheap dilation), then the whole disc on the few pixels that pass it, by
    one gather from S padded with -inf (S is finite: a correlation of finite depths)."""
    centre, dr, dc = _disc_parts(radius)
    candidate = S >= cv2.dilate(S, centre)
    candidate &= S > min_score
    candidate &= mask
    rows, cols = np.nonzero(candidate)
    if len(rows) == 0 or radius <= 1:  # radius 1: the central part is the whole disc
        return rows, cols
    padded = cv2.copyMakeBorder(S, radius, radius, radius, radius, cv2.BORDER_CONSTANT,
                                value=-math.inf)
    around = padded[rows[:, None] + (dr + radius), cols[:, None] + (dc + radius)]
    keep = S[rows, cols] >= around.max(axis=1)
    return rows[keep], cols[keep]


def enclosed_depth(depth: np.ndarray) -> np.ndarray:
    """How far each pixel lies below the rim of an enclosed basin [m] (morphological hole
    filling: reconstruction by erosion of the height from the region's border).  A bore
    enclosed by its ring fills up to the ring's lowest rim point; a gap open to the border
    of the region (floor between parts) does not fill."""
    H = -depth.astype(np.float32)
    marker = np.full_like(H, H.max())
    marker[0, :], marker[-1, :], marker[:, 0], marker[:, -1] = H[0, :], H[-1, :], H[:, 0], H[:, -1]
    cross = cv2.getStructuringElement(cv2.MORPH_CROSS, (3, 3))
    for i in range(2 * sum(H.shape)):
        new = np.maximum(cv2.erode(marker, cross), H)
        if i % 8 == 7 and np.array_equal(new, marker):
            break
        marker = new
    return marker - H


def is_enclosed(depth: np.ndarray, r: int, c: int, depth_min: float) -> bool:
    """``enclosed_depth(depth)[r, c] > depth_min`` for one pixel, by one flood fill: the pixel
    lies more than depth_min below the rim of an enclosed basin iff the 4-connected region
    of pixels at most depth_min nearer than it (every path out of the basin that stays
    below its rim) does not reach the border of ``depth`` (C-contiguous float32)."""
    h, w = depth.shape
    mask = np.zeros((h + 2, w + 2), np.uint8)
    flags = 4 | cv2.FLOODFILL_FIXED_RANGE | cv2.FLOODFILL_MASK_ONLY | (1 << 8)
    x, y, bw, bh = cv2.floodFill(depth, mask, (c, r), 0, depth_min, _FAR, flags)[3]
    return x > 0 and y > 0 and x + bw < w and y + bh < h


_FAR = 1e9  # [m] no bound on how much farther a pixel of the flood-filled basin may be


@functools.lru_cache(maxsize=64)
def _kernel(gripper: GripperSpec, mode: GraspMode, px_x: float, px_y: float) -> np.ndarray:
    kernel = make_kernel(gripper, mode, px_x, px_y)
    kernel.setflags(write=False)
    return kernel


def _subpixel(S: np.ndarray, r: int, c: int) -> tuple[float, float]:
    """Quadratic interpolation of the extremum's position in S [px of S]."""
    h, w = S.shape
    b = float(S[r, c])
    out = []
    for n, i, lo, hi in ((w, c, (r, c - 1), (r, c + 1)), (h, r, (r - 1, c), (r + 1, c))):
        if 0 < i < n - 1:
            a, e = float(S[lo]), float(S[hi])
            den = a - 2.0 * b + e
            out.append(0.0 if den >= 0 else min(max(0.5 * (a - e) / den, -0.5), 0.5))
        else:
            out.append(0.0)
    return out[0], out[1]
