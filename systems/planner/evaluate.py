"""Evaluation of one hypothesis (inner loop of Algorithm 1): Phi, d_a, palm check.

Footprints are tested exactly, in metric camera coordinates: every pixel of a window around
the hypothesis is back-projected with its own depth, (X, Y) = ((u - cx) Z / fx,
(v - cy) Z / fy), and expressed in the gripper frame at angle phi.  Because the gripper
approaches along C_z, a pixel lies under a footprint if its (X, Y) does, whatever its depth
(no perspective error for off-axis hypotheses).  Invalid pixels are ignored (not surfaces).

The palm check covers the whole rotated palm footprint at the final grasp centre (its own
window of the working crop, which reaches beyond the hypothesis' evaluation window), and a
palm footprint with too few valid pixels is rejected (NO_DATA) rather than trusted.  With a
known container (``params.container``) the palm's and the jaws' rectangles are also
checked exactly against its interior: the bin's rim is a thin, partly invalid line in the
depth image and its inner faces are seen at a grazing angle, so the depth check alone can
miss the walls.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import cv2
import numpy as np

from diagrams.plant_config import PART_CONTACT, combined_friction
from models.specs import GripperSpec
from systems.planner.kernel import KernelRadii
from systems.planner.skeleton import fit_line_lstsq, fit_line_ransac, skeletonize
from systems.planner.types import (
    CameraIntrinsics,
    GraspMode,
    PatchDebug,
    PlannerParams,
    Verdict,
)


@dataclass(frozen=True)
class Container:
    """A container's interior (axis-aligned box [lo, hi] in W) seen from the camera: points of
    the gripper may go below its wall tops (hi[2]) only inside the interior."""

    R_WC: np.ndarray  # (3, 3)
    p_WC: np.ndarray  # (3,)
    lo: np.ndarray  # (3,) interior's low corner in W [m]
    hi: np.ndarray  # (3,) interior's high corner in W, hi[2] = wall tops [m]

    def max_travel(self, xy_C: np.ndarray, z0: float, d_cap: float, clearance: float) -> float:
        """Largest travel d [m] such that the gripper points at camera (x, y) = ``xy_C``
        (N, 2) and depth z0 + d stay inside the interior or ``clearance`` above the wall
        tops; +inf if none is outside (tested at d = 0 and d = ``d_cap``)."""
        R, p = self.R_WC, self.p_WC
        base = xy_C @ R[:, :2].T + (R[:, 2] * z0 + p)  # (N, 3) at d = 0
        slope = R[:, 2]  # d p_W / d d

        def outside(points):
            return (np.any(points[:, :2] < self.lo[:2], axis=1)
                    | np.any(points[:, :2] > self.hi[:2], axis=1))

        out = outside(base) | outside(base + slope * d_cap)
        if not out.any():
            return math.inf
        z_top = self.hi[2] + clearance
        if slope[2] >= 0.0:  # travelling does not lower the gripper (camera not looking down)
            return math.inf if float(base[out, 2].min()) >= z_top else -math.inf
        return float((base[out, 2] - z_top).min()) / -float(slope[2])


@dataclass
class Scene:
    """Per-frame data shared by all hypotheses."""

    depth: np.ndarray  # despiked depth, invalid pixels filled with the far level [m]
    valid: np.ndarray  # bool mask of valid pixels
    intrinsics: CameraIntrinsics
    gripper: GripperSpec
    params: PlannerParams
    radii: KernelRadii
    M_d: float  # global minimum depth [m]
    z_far: float  # maximum valid depth [m]
    z_near: float = 0.0  # minimum valid depth of the working crop [m] (0: use M_d)
    container: Container | None = None

    def __post_init__(self) -> None:
        # (u - cx) and (v - cy) of every column and row [px], float32 as the back-projection
        # (u - cx) Z / fx computes them: sliced by every window instead of recomputed.
        h, w = self.depth.shape
        self.u_offset = np.arange(w, dtype=np.float32)[None, :] - self.intrinsics.cx
        self.v_offset = np.arange(h, dtype=np.float32)[:, None] - self.intrinsics.cy
        self._smooth = None  # _no_depth_edge of the whole depth, on first use (lever)

    def smooth(self) -> np.ndarray:
        """``_no_depth_edge(depth, params.edge_jump)`` of the whole image (computed once)."""
        if self._smooth is None:
            self._smooth = _no_depth_edge(self.depth, self.params.edge_jump)
        return self._smooth


@dataclass
class Evaluation:
    verdict: Verdict
    phi: float = float("nan")
    d_a: float = float("nan")
    approach_depth: float = float("nan")
    width: float = float("nan")
    p_CG: np.ndarray | None = None  # reference point in C [m]
    u: float = float("nan")  # refined centre [px]
    v: float = float("nan")
    patch: PatchDebug | None = None
    clearance: float = float("nan")  # inner grasps: closed jaws to the hole's wall [m]
    lever: float = float("nan")  # outer grasps: G to the object's centroid along G_y [m]


def _lever(scene: Scene, r: int, c: int, lo: float, hi: float, xc: float, yc: float,
           cphi: float, sphi: float, half_strip: float) -> float:
    """Outer grasps: the offset along G_y [m] from the grasp centre (xc, yc) to the
    centroid of the object's visible top surface: the connected region, over the whole
    image, of valid pixels with lo < depth < hi (the grasped level, the window's
    ``structure``) not cut by a depth jump, seeded at crop pixel (r, c), within
    ``half_strip`` of G along G_x (between the open jaws: a neighbour touching the
    object at its level, which the depth cannot separate from it, counts only where it
    crosses that strip).  Each pixel is back-projected at its depth and weighted by its
    area (depth squared).  NaN if the seed has no such pixel near it."""
    D = scene.depth
    mask = scene.valid & (D > lo) & (D < hi) & scene.smooth()
    found = _component_and_box(mask, r, c)
    if found is None:
        return float("nan")
    comp, (bx, by, bw, bh) = found
    rows, cols = np.nonzero(comp[by:by + bh, bx:bx + bw])
    z = D[rows + by, cols + bx].astype(np.float64)
    w = z * z
    X = scene.u_offset[0, cols + bx] * z / scene.intrinsics.fx
    Y = scene.v_offset[rows + by, 0] * z / scene.intrinsics.fy
    X -= xc
    Y -= yc
    inside = np.abs(cphi * X + sphi * Y) <= half_strip
    if not inside.any():
        return float("nan")
    w = w[inside]
    return float(np.dot(w, -sphi * X[inside] + cphi * Y[inside]) / w.sum())


def _component_at(mask: np.ndarray, r: int, c: int) -> np.ndarray | None:
    """The 8-connected component of ``mask`` containing (r, c), or one within 2 px."""
    comp = _component_and_box(mask, r, c)
    return None if comp is None else comp[0]


def _component_and_box(mask: np.ndarray, r: int, c: int):
    """(component, (x, y, w, h) bounding box) of ``_component_at``, by flood fill from the
    seed (its cost grows with the component, not with the window); None if no seed."""
    if not mask[r, c]:
        r0, r1, c0, c1 = max(r - 2, 0), r + 3, max(c - 2, 0), c + 3
        rr, cc = np.nonzero(mask[r0:r1, c0:c1])
        if len(rr) == 0:
            return None
        k = int(np.argmin((rr + r0 - r) ** 2 + (cc + c0 - c) ** 2))
        r, c = int(rr[k] + r0), int(cc[k] + c0)
    # Fill the mask image only (the 0/1 view of ``mask`` is read, never written): the
    # component is the fill mask's interior, no copy of ``mask`` and no comparison.
    fill = np.zeros((mask.shape[0] + 2, mask.shape[1] + 2), np.uint8)
    _, _, _, box = cv2.floodFill(mask.view(np.uint8), fill, (c, r), 0, 0, 0, _FILL_FLAGS)
    return fill[1:-1, 1:-1].view(bool), box


_FILL_FLAGS = 8 | cv2.FLOODFILL_MASK_ONLY | (1 << 8)  # 8-connected, mask value 1


def _inscribed_centre(mask: np.ndarray) -> tuple[float, float]:
    """(column, row) of the centre of the largest circle inscribed in ``mask`` [px]: the
    centroid of the pixels whose Euclidean distance to the nearest pixel outside lies within
    30 % (at least 1 px) of its maximum R (for a round hole a disc of radius 0.3 R about the
    centre, so the centroid is sub-pixel accurate; for any hole it stays near the point
    farthest from its walls)."""
    dist = cv2.distanceTransform(mask.view(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    top = float(dist.max())
    rows, cols = np.nonzero(dist >= top - max(1.0, 0.3 * top))
    return float(cols.mean()), float(rows.mean())


def _no_depth_edge(D: np.ndarray, jump: float) -> np.ndarray:
    """Pixels without a 4-neighbour more than ``jump`` [m] nearer or farther: the largest
    and the smallest value of the pixel's 4-neighbourhood (a cross-shaped dilation and
    erosion; the image's border adds nothing) within ``jump`` of it.  (Float subtraction
    is monotonic, so this is exactly the pairwise test.)"""
    smooth = cv2.dilate(D, _CROSS) - D <= jump
    smooth &= D - cv2.erode(D, _CROSS) <= jump
    return smooth


_CROSS = cv2.getStructuringElement(cv2.MORPH_CROSS, (3, 3))


def _extent(values: np.ndarray) -> tuple[float, float]:
    """(min, max) of a non-empty array as floats."""
    return float(values.min()), float(values.max())


def _quantile(values: np.ndarray, q: float) -> float:
    """The q-quantile (0..1) by selection: cheaper than np.percentile on small arrays."""
    i = min(int(q * (len(values) - 1) + 0.5), len(values) - 1)
    return float(np.partition(values, i)[i])


def _refine_direction(patch: np.ndarray, cu: int, cv: int, radius: int,
                      direction: np.ndarray) -> np.ndarray:
    """Principal axis of the structure inside the disc of ``radius`` around (cu, cv), if it
    is elongated (eigenvalue ratio > 2) and within 20 deg of the skeleton line: removes the
    pixel quantisation of short skeleton segments.  A centred strip clipped by a disc keeps
    its axes as principal axes, so this is unbiased for straight parts.  ``patch``: the
    structure (bool image); its pixels in the disc give the central second moments."""
    h, w = patch.shape
    r0, r1, c0, c1 = max(cv - radius, 0), min(cv + radius + 1, h), max(cu - radius, 0), \
        min(cu + radius + 1, w)
    if r1 <= r0 or c1 <= c0:
        return direction
    disc = _disc_mask(radius)[r0 - cv + radius:r1 - cv + radius, c0 - cu + radius:c1 - cu + radius]
    inside = cv2.bitwise_and(patch[r0:r1, c0:c1].view(np.uint8), disc)
    m = cv2.moments(inside, binaryImage=True)
    if m["m00"] < 6:
        return direction
    sxx, syy, sxy = m["mu20"], m["mu02"], m["mu11"]
    half_diff = 0.5 * (sxx - syy)
    root = math.hypot(half_diff, sxy)
    mean = 0.5 * (sxx + syy)
    if mean + root < 2.0 * max(mean - root, 1e-9):  # eigenvalue ratio < 2: not elongated
        return direction
    theta = 0.5 * math.atan2(2.0 * sxy, sxx - syy)  # major principal axis
    axis = np.array([math.cos(theta), math.sin(theta)])
    if abs(float(axis @ direction)) < math.cos(math.radians(20.0)):
        return direction
    return axis


@functools.lru_cache(maxsize=16)
def _disc_mask(radius: int) -> np.ndarray:
    """uint8 (2 radius + 1)^2 image, 1 where dx^2 + dy^2 <= radius^2 (integer offsets)."""
    d = np.arange(-radius, radius + 1)
    disc = (d[:, None] ** 2 + d[None, :] ** 2 <= radius * radius).astype(np.uint8)
    disc.setflags(write=False)
    return disc


def _wrap_phi(phi: float) -> float:
    phi = math.remainder(phi, math.pi)  # in [-pi/2, pi/2]
    return math.pi / 2 if phi <= -math.pi / 2 else phi


def _footprint_min(depth: np.ndarray, valid: np.ndarray, footprint: np.ndarray,
                   min_fraction: float) -> float | None:
    """Minimum valid depth under a footprint, None if it has too few valid pixels."""
    n = np.count_nonzero(footprint)
    if n == 0:
        return None
    inside = footprint & valid
    if np.count_nonzero(inside) < max(1, min_fraction * n):
        return None
    return float(depth[inside].min())


def _two_parts(D: np.ndarray, valid: np.ndarray, xg: np.ndarray, strip: np.ndarray,
               span: float, px: float, valley: float) -> bool:
    """True if the jaw strip between the contacts (at x_G = +-span / 2) holds two surfaces
    rather than one object: its height profile along G_x (per pixel-wide bin the highest
    surface across the jaw's width) dips more than ``valley`` [m] below the lower of the
    highest surfaces on the dip's two sides, and those two surfaces are not connected within
    the window by pixels less than ``valley`` deeper than the lower one (a ring's bore or
    an arch's notch is bridged around it; the gap between two touching parts is not)."""
    half = 0.5 * span
    sel = valid & strip & (np.abs(xg) <= half + 0.5 * px)
    x = xg[sel]
    if x.size < 3:
        return False
    n = int(span / px) + 1  # bins of one pixel, centred at -half + i px
    idx = np.clip(np.rint((x + half) / px).astype(np.intp), 0, n - 1)
    prof = np.full(n, np.inf)
    np.minimum.at(prof, idx, D[sel])
    have = np.isfinite(prof)
    h = np.where(have, -prof, -np.inf)  # height profile [m], -inf where no pixel
    left = np.maximum.accumulate(h)  # highest surface at or left of each bin
    right = np.maximum.accumulate(h[::-1])[::-1]
    dip = np.where(have, np.minimum(left, right) - h, -np.inf)
    i = int(np.argmax(dip))
    if not dip[i] > valley:
        return False
    x_dip = -half + i * px
    sides = []
    for side in (sel & (xg < x_dip - 0.5 * px), sel & (xg > x_dip + 0.5 * px)):
        k = int(np.argmin(np.where(side, D, np.inf)))
        sides.append(np.unravel_index(k, D.shape))
    level = max(float(D[sides[0]]), float(D[sides[1]])) + valley
    comp = _component_at(valid & (D < level), int(sides[0][0]), int(sides[0][1]))
    return comp is None or not comp[sides[1]]


def _contact_obliquity(D: np.ndarray, valid: np.ndarray, xg: np.ndarray, strip: np.ndarray,
                       cphi: float, sphi: float, span: float, px: float,
                       intr: CameraIntrinsics, min_step: float, inward: float) -> float:
    """Largest over the two jaws of the angle [rad] between the closing axis and the
    object's outline under the jaw: the depth gradient's direction at the outline's pixels
    (in the jaw strip from ``inward`` [m] inside the contact line x_G = +-span / 2 to
    ``_CONTACT_BAND_PX`` px outside it, the depth rising outward by more than ``min_step``
    [m] across the pixel), the median of its absolute angle (a corner's tip, where Sobel
    mixes the two faces' directions, does not pull it down).  ``inward`` =
    half the pad's width: a face at angle theta to the pad spans 2 x that x tan(theta)
    along G_x within the strip, so a corner's faces (45 deg) are seen whole.  A jaw with no
    such pixel adds nothing (0 if neither has one)."""
    off = np.abs(xg) - 0.5 * span  # > 0 outside the contact line
    band = valid & strip & (off <= _CONTACT_BAND_PX * px) & (off >= -inward)
    rows, cols = np.nonzero(band)
    if not rows.size:
        return 0.0
    # The gradient only where it is read: the band's bounding box and a 1 px margin (the
    # 3 x 3 Sobel's support; at the window's border the same reflected border as on all D)
    h, w = D.shape
    r0, r1 = max(int(rows.min()) - 1, 0), min(int(rows.max()) + 2, h)
    c0, c1 = max(int(cols.min()) - 1, 0), min(int(cols.max()) + 2, w)
    Dc = np.ascontiguousarray(D[r0:r1, c0:c1])
    gu = cv2.Sobel(Dc, cv2.CV_32F, 1, 0, ksize=3)  # 8 x dD/du for a ramp, 4 x a step's
    gv = cv2.Sobel(Dc, cv2.CV_32F, 0, 1, ksize=3)  # height at the step's pixels
    gX, gY = gu * intr.fx, gv * intr.fy  # the metric gradient's direction (x 1/z)
    gx = cphi * gX + sphi * gY  # along G_x and G_y
    gy = cphi * gY - sphi * gX
    step = np.hypot(gu, gv) / _SOBEL_STEP_GAIN  # depth change across the pixel [m]
    xb = xg[r0:r1, c0:c1]
    edge = band[r0:r1, c0:c1] & (step > min_step)
    worst = 0.0
    for outward in (edge & (xb > 0) & (gx > 0), edge & (xb < 0) & (gx < 0)):
        if not outward.any():
            continue
        angle = np.arctan2(np.abs(gy[outward]), np.abs(gx[outward]))
        worst = max(worst, float(np.median(angle)))
    return worst


_SOBEL_STEP_GAIN = 4.0  # 3 x 3 Sobel response to a depth step of height H: 4 H
_CONTACT_BAND_PX = 1.5  # (assumed) outline pixels within this of the contact line [px]


def _rectangle(half_x: float, half_y: float, offset_x: float = 0.0) -> np.ndarray:
    """Corners (4, 2) of the rectangle |x - offset_x| <= half_x, |y| <= half_y [m]."""
    return np.array([[offset_x - half_x, -half_y], [offset_x + half_x, -half_y],
                     [offset_x + half_x, half_y], [offset_x - half_x, half_y]])


def _palm_min(scene: Scene, xc: float, yc: float, cphi: float, sphi: float, z_lim: float):
    """(minimum valid depth under the palm footprint or None, valid fraction) over the whole
    rotated palm rectangle centred at camera (xc, yc) [m]: every crop pixel that can lie
    under it at a depth up to ``z_lim`` is tested with its own depth."""
    g = scene.gripper
    hx, hy = g.palm_size[0] / 2.0, g.palm_size[1] / 2.0
    return _rects_min(scene, xc, yc, cphi, sphi, ((-hx, hx, hy),), z_lim)


def _jaws_min(scene: Scene, xc: float, yc: float, cphi: float, sphi: float, lo: float,
              hi: float, z_lim: float) -> float | None:
    """The minimum valid depth under the two jaw rectangles lo <= |x_G| <= hi,
    |y_G| <= jaw_y / 2 about the grasp centre (xc, yc), over the whole crop (as the palm's):
    the hypothesis' window (the kernel's support around it) cuts off the outer jaw's far
    part when the centring moved the grasp far from the hypothesis."""
    hy = scene.gripper.jaw_size[1] / 2.0
    return _rects_min(scene, xc, yc, cphi, sphi, ((lo, hi, hy), (-hi, -lo, hy)), z_lim)[0]


def _rects_min(scene: Scene, xc: float, yc: float, cphi: float, sphi: float,
               rects: tuple, z_lim: float):
    """(minimum valid depth under the union of rectangles (x0, x1, hy): x0 <= x_G <= x1,
    |y_G| <= hy about camera (xc, yc) [m], or None; valid fraction)."""
    intr = scene.intrinsics
    # The rectangles' corners projected at the nearest and the farthest depth: in Python
    # floats (the same IEEE operations as numpy's, without a dozen calls on 4-element
    # arrays).
    z_near = scene.z_near if scene.z_near > 0 else scene.M_d
    inv = (1.0 / z_near, 1.0 / max(z_lim, z_near))
    us, vs = [], []
    for x0, x1, hy in rects:
        for x, y in ((x0, -hy), (x1, -hy), (x1, hy), (x0, hy)):
            cx_m = xc + cphi * x - sphi * y
            cy_m = yc + sphi * x + cphi * y
            us += [cx_m * i * intr.fx + intr.cx for i in inv]
            vs += [cy_m * i * intr.fy + intr.cy for i in inv]
    h_img, w_img = scene.depth.shape
    u0, u1 = max(math.floor(min(us)), 0), min(math.ceil(max(us)) + 1, w_img)
    v0, v1 = max(math.floor(min(vs)), 0), min(math.ceil(max(vs)) + 1, h_img)
    if u1 <= u0 or v1 <= v0:
        return None, 0.0
    D = scene.depth[v0:v1, u0:u1]
    valid = scene.valid[v0:v1, u0:u1]
    dX = scene.u_offset[:, u0:u1] * D / intr.fx - xc
    dY = scene.v_offset[v0:v1] * D / intr.fy - yc
    xg, yg = cphi * dX + sphi * dY, np.abs(-sphi * dX + cphi * dY)
    inside = np.zeros(D.shape, dtype=bool)
    for x0, x1, hy in rects:
        inside |= (xg >= x0) & (xg <= x1) & (yg <= hy)
    n = np.count_nonzero(inside)
    inside &= valid
    n_valid = np.count_nonzero(inside)
    if n == 0 or n_valid == 0:
        return None, 0.0
    return float(D[inside].min()), n_valid / n


def _rim_depth(D: np.ndarray, valid: np.ndarray, xg: np.ndarray, strip: np.ndarray,
               z_tips: float, hi: float, reach: float) -> float | None:
    """Inner grasps: the depth of the top of the wall beside the closed jaws, on the side
    where it lies lower (the jaw that enters the wall less): per side, the highest wall
    pixel (above the tips, depth < ``z_tips``) in the jaws' strip between their outer face
    |x_G| = ``hi`` and ``reach``; None if a side has none (the tips stay above it)."""
    wall = valid & strip & (D < z_tips)
    tops = []
    for side in (wall & (xg > hi) & (xg <= reach), wall & (xg < -hi) & (xg >= -reach)):
        if not side.any():
            return None
        tops.append(float(D[side].min()))
    return max(tops)


def _inner_phi(phi0: float, dX: np.ndarray, dY: np.ndarray, D: np.ndarray, valid: np.ndarray,
               g: GripperSpec, p: PlannerParams, z_ref: float, px: float) -> float:
    """Inner grasps: the jaw angle, of ``p.inner_phi_candidates`` angles phi0 + i pi / n
    (phi0 = the skeleton's normal).  Of the angles that pass the checks ``evaluate`` makes
    next on the closed jaws (footprint free to d_a > epsilon_p; the hole at least as wide
    as the jaws along G_x, with its half-pixel edge margin) and reach as deep as the
    deepest of them (within depth_tolerance), the one whose jaws keep the most clearance
    to the wall pixels (then the deepest, then the first); if none passes, the deepest.
    A bore is round, so its skeleton says little about Phi, while the closed jaws
    (29 x 14 mm in the rod's 36 mm bore: ~1 px clearance at the Kinect's ~2 mm/px) fit
    only where their corners stay off the wall: a tilted rod's bore is an ellipse whose
    inner wall rises under the footprint unless G_x lies along its major axis.
    ``dX, dY``: the window pixels' metric offsets from the hole's centre.

    Only pixels near the footprint decide: its own pixels are deeper than z_ref + d_a, so
    the wall pixels ``evaluate`` measures the width between lie beyond |G_x| = hi, and the
    width passes unless the nearest ones on the two sides lie less than px beyond the jaws
    together; the clearance is counted up to px (pixels beyond the disc are farther from
    the jaws' rectangle than that).  The reach check is left to ``evaluate``."""
    lo = g.opening_min / 2.0
    jaw_x, hy = g.jaw_size[0], g.jaw_size[1] / 2.0
    hi = lo + jaw_x
    radius = math.hypot(hi, hy) + px
    near = dX * dX + dY * dY <= radius * radius
    x, y, z, ok = dX[near], dY[near], D[near], valid[near]
    n = p.inner_phi_candidates
    angles = phi0 + np.arange(n) * (math.pi / n)
    c = np.cos(angles).astype(np.float32)[:, None]  # float32 like the pixels: a selection
    s = np.sin(angles).astype(np.float32)[:, None]  # only, evaluate() recomputes the checks
    xg = c * x + s * y
    ax, ay = np.abs(xg), np.abs(c * y - s * x)
    strip = ay <= hy
    fp = strip & (ax >= lo) & (ax <= hi)
    inside = fp & ok
    n_fp, n_in = np.count_nonzero(fp, axis=1), np.count_nonzero(inside, axis=1)
    d_a = np.where(inside, z, np.inf).min(axis=1, initial=np.inf) - z_ref
    d_a[(n_in == 0) | (n_in < p.min_valid_fraction * n_fp)] = -np.inf  # as _footprint_min
    d = np.minimum(d_a, g.jaw_size[2] - p.palm_clearance) + (z_ref - p.depth_tolerance)
    wall = (z < d.astype(np.float32)[:, None]) & ok
    np.subtract(ax, hi, out=ax)  # |x_G| - hi: > 0 beyond the jaws' outer faces
    side = wall & strip & (ax > 0.0)
    right = np.where(side & (xg > 0), ax, px).min(axis=1)  # gap to the nearest wall pixel
    left = np.where(side & (xg < 0), ax, px).min(axis=1)  # on each side, capped at px
    # The hole's width b - a - px along G_x at least the jaws' 2 hi: the gaps sum to px.
    passes = (d_a > p.epsilon_p) & (right + left >= px)
    if not passes.any():
        return _wrap_phi(float(angles[int(np.argmax(d_a))]))
    deepest = np.where(passes, d_a, -np.inf)
    near_best = deepest >= deepest.max() - p.depth_tolerance  # as deep, within the noise
    np.subtract(ay, hy, out=ay)
    clear = np.where(wall, np.hypot(np.maximum(ax, 0.0), np.maximum(ay, 0.0)), px).min(
        axis=1, initial=px)
    order = np.lexsort((-np.arange(n), d_a, np.where(near_best, clear, -np.inf)))
    return _wrap_phi(float(angles[int(order[-1])]))


def evaluate(scene: Scene, u: float, v: float, want_patch: bool) -> Evaluation:
    """One hypothesis at crop pixel (u, v).  Its result depends on the scene and (u, v)
    only, not on which hypotheses were evaluated before (the line fit's draws come from
    ``params.random_seed`` and the number of points alone)."""
    g, p, k, intr = scene.gripper, scene.params, scene.radii, scene.intrinsics
    h_img, w_img = scene.depth.shape
    ui = min(max(int(round(u)), 0), w_img - 1)
    vi = min(max(int(round(v)), 0), h_img - 1)
    c3 = scene.depth[max(vi - 1, 0):vi + 2, max(ui - 1, 0):ui + 2]
    m3 = scene.valid[max(vi - 1, 0):vi + 2, max(ui - 1, 0):ui + 2]
    centre = sorted(c3[m3].tolist())  # (at most 9 values: a Python sort beats np.partition)
    if not centre:
        return Evaluation(Verdict.NO_DATA)
    z0 = centre[len(centre) // 2]  # = _quantile(c3[m3], 0.5)

    # Window covering every pixel whose back-projection may lie within the kernel support.
    growth = max(z0 / scene.M_d - 1.0, 1.0 - z0 / scene.z_far, 0.0)
    hu = math.ceil(k.support * intr.fx / scene.M_d + abs(u - intr.cx) * growth) + 1
    hv = math.ceil(k.support * intr.fy / scene.M_d + abs(v - intr.cy) * growth) + 1
    u0, u1 = max(ui - hu, 0), min(ui + hu + 1, w_img)
    v0, v1 = max(vi - hv, 0), min(vi + hv + 1, h_img)
    D = scene.depth[v0:v1, u0:u1]
    valid = scene.valid[v0:v1, u0:u1]
    X = scene.u_offset[:, u0:u1] * D / intr.fx
    Y = scene.v_offset[v0:v1] * D / intr.fy
    xc, yc = (u - intr.cx) * z0 / intr.fx, (v - intr.cy) * z0 / intr.fy
    dX, dY = X - xc, Y - yc  # relative to the hypothesis (xc, yc: moved by the centring)
    r2 = dX * dX + dY * dY  # squared distance to the hypothesis [m^2] (np.hypot costs 8x)
    ring = valid & (r2 >= k.annulus_in ** 2) & (r2 < k.annulus_out ** 2)
    if np.count_nonzero(ring) < 3:
        return Evaluation(Verdict.NO_DATA)
    outer = p.mode is GraspMode.OUTER
    if outer:
        z_s = _quantile(D[ring], 0.5)
        z_ref = z0
        step = z_s - z0
    else:
        z_s = _quantile(D[ring], 0.25)
        z_ref = z_s
        step = z0 - z_s
    if step <= p.depth_tolerance:
        return Evaluation(Verdict.FLAT)
    thr = 0.5 * (z0 + z_s)
    if outer:  # the object's level: +- half the step (excludes taller neighbours), cut
        # at depth jumps so that touching parts at other heights are not merged with it
        structure = valid & (D < thr) & (D > z0 - 0.5 * step) & _no_depth_edge(D, p.edge_jump)
    else:
        structure = D > thr
    found = _component_and_box(structure, vi - v0, ui - u0)
    if found is None:
        return Evaluation(Verdict.FLAT)
    comp, (bx, by, bw, bh) = found
    touches = bx == 0 or by == 0 or bx + bw == comp.shape[1] or by + bh == comp.shape[0]
    if not outer and touches:
        return Evaluation(Verdict.OPEN_HOLE)  # a gap between parts, not a bore
    if not outer:  # centre on the hole in both axes: its largest inscribed circle
        # The hole's outline is the rim's edge (depth z_s) near the optical axis but the
        # wall at the threshold's depth on the far side: outline the hole just below the
        # rim so that both sides are seen at about the rim's depth.
        rim_hole = _component_and_box(D > z_s + p.depth_tolerance, vi - v0, ui - u0)
        hole = comp
        if rim_hole is not None:
            rx, ry, rw, rh = rim_hole[1]
            if rx > 0 and ry > 0 and rx + rw < comp.shape[1] and ry + rh < comp.shape[0]:
                hole = rim_hole[0]
        cu, cv = _inscribed_centre(hole)
        xc = (u0 + cu - intr.cx) * z_s / intr.fx  # the outline is the rim's edge (depth z_s)
        yc = (v0 + cv - intr.cy) * z_s / intr.fy
        dX, dY = X - xc, Y - yc

    # Orientation: skeleton of the kernel-sized patch, line fit, Phi = its normal.
    hp_u = math.ceil(k.support * intr.fx / z0)
    hp_v = math.ceil(k.support * intr.fy / z0)
    pu0, pv0 = max(ui - hp_u - u0, 0), max(vi - hp_v - v0, 0)
    patch = comp[pv0:vi - v0 + hp_v + 1, pu0:ui - u0 + hp_u + 1]
    # The skeleton is computed at 1/q resolution (q = params.skeleton_downsample; the paper's
    # 20-30 skeleton pixels) and mapped back to full-resolution patch pixels.
    q = p.skeleton_downsample
    rows = cols = None
    if (by >= pv0 and bx >= pu0 and by + bh <= pv0 + patch.shape[0]
            and bx + bw <= pu0 + patch.shape[1]):  # the component lies inside the patch:
        r0, c0 = by - pv0, bx - pu0  # its flood fill's bounding box is the patch's
        r1, c1 = r0 + bh, c0 + bw
    else:
        rows, cols = np.nonzero(patch)
        r0, r1, c0, c1 = int(rows.min()), int(rows.max()) + 1, int(cols.min()), \
            int(cols.max()) + 1
    box = patch[r0:r1, c0:c1]
    if q > 1:
        hq, wq = max(1, -(-box.shape[0] // q)), max(1, -(-box.shape[1] // q))
        padded = np.zeros((hq * q, wq * q), np.float32)
        padded[:box.shape[0], :box.shape[1]] = box
        small = cv2.resize(padded, (wq, hq), interpolation=cv2.INTER_AREA) >= 0.5
    else:
        small = box
    skel_small = skeletonize(small, max_iterations=max(hp_u, hp_v))
    s_rows, s_cols = np.nonzero(skel_small)
    if len(s_rows) >= 6:  # (u, v) of the skeleton pixels in the patch
        pts = np.empty((len(s_rows), 2))
        pts[:, 0] = s_cols * float(q) + (0.5 * (q - 1) + c0)
        pts[:, 1] = s_rows * float(q) + (0.5 * (q - 1) + r0)
    else:  # a degenerate skeleton (blob-like part): fit the region itself
        if rows is None:
            rows, cols = np.nonzero(patch)
        pts = np.empty((len(rows), 2))
        pts[:, 0], pts[:, 1] = cols, rows
    skel = None
    if want_patch:
        skel = np.zeros_like(patch)
        iu = np.clip(np.round(pts[:, 0]).astype(int), 0, patch.shape[1] - 1)
        iv = np.clip(np.round(pts[:, 1]).astype(int), 0, patch.shape[0] - 1)
        skel[iv, iu] = True
    inlier_px = p.ransac_inlier_px * q
    if p.line_fit == "ransac":
        point, direction = fit_line_ransac(pts, p.random_seed, p.ransac_iterations,
                                           inlier_px)
    else:
        point, direction = fit_line_lstsq(pts)
    if p.refine_phi:
        direction = _refine_direction(patch, ui - u0 - pu0, vi - v0 - pv0, min(hp_u, hp_v),
                                      direction)
    theta = math.atan2(direction[1] / intr.fy, direction[0] / intr.fx)  # metric direction
    phi = _wrap_phi(theta + math.pi / 2.0)
    if not outer and p.inner_phi_candidates > 1:
        phi = _inner_phi(phi, dX, dY, D, valid, g, p, z_ref, z_ref * 2.0 / (intr.fx + intr.fy))
    patch_dbg = None
    if want_patch:
        patch_dbg = PatchDebug((u0 + pu0, v0 + pv0), D[pv0:pv0 + patch.shape[0],
                               pu0:pu0 + patch.shape[1]].copy(), patch.copy(), skel,
                               point, direction)

    cphi, sphi = math.cos(phi), math.sin(phi)
    xg = cphi * dX + sphi * dY
    yg = -sphi * dX + cphi * dY
    px = z_ref * 2.0 / (intr.fx + intr.fy)
    jaw_x, jaw_z = g.jaw_size[0], g.jaw_size[2]
    d_max = jaw_z - p.palm_clearance

    def shift(delta: float) -> None:
        nonlocal xc, yc, xg
        xc, yc = xc + cphi * delta, yc + sphi * delta
        xg = xg - delta

    # Along the line (G_y): centre on the structure if it lies wholly inside the window
    # (inner grasps: centred on the inscribed circle already).
    if outer and not touches:
        lo_y, hi_y = _extent(yg[comp])
        delta = 0.5 * (lo_y + hi_y)
        xc, yc = xc - sphi * delta, yc + cphi * delta
        yg = yg - delta
    strip = np.abs(yg) <= g.jaw_size[1] / 2.0  # (once, at the centre along G_y)
    xs = xg[comp & strip]
    if not xs.size:
        return Evaluation(patch=patch_dbg, verdict=Verdict.FLAT, phi=phi)
    a, b = _extent(xs)
    if outer and b - a + px > g.opening_max:
        return Evaluation(patch=patch_dbg, verdict=Verdict.TOO_WIDE, phi=phi)
    if outer:
        shift(0.5 * (a + b))  # provisional centring on the structure (along G_x)

    if outer:
        lo, hi = g.opening_max / 2.0, g.opening_max / 2.0 + jaw_x  # open jaws
    else:
        lo, hi = g.opening_min / 2.0, g.opening_min / 2.0 + jaw_x  # closed jaws

    ax = None  # |x_G| of the window's pixels at the current centre

    def approach() -> float | None:
        nonlocal ax
        ax = np.abs(xg)
        fp = strip & (ax >= lo) & (ax <= hi)
        m = _footprint_min(D, valid, fp, p.min_valid_fraction)
        return None if m is None else m - z_ref

    d_a = approach()
    if d_a is None:
        return Evaluation(patch=patch_dbg, verdict=Verdict.NO_DATA, phi=phi)
    if d_a <= p.epsilon_p:
        return Evaluation(patch=patch_dbg, verdict=Verdict.APPROACH_TOO_SHALLOW, phi=phi, d_a=d_a)
    d = min(d_a, d_max)
    above = valid & (D < z_ref + d - p.depth_tolerance)  # what the jaw tips would hit
    if outer:
        band = above & strip & (ax < lo)  # (ax: of xg, unchanged since approach())
        xs = xg[band]
        if not xs.size:
            return Evaluation(patch=patch_dbg, verdict=Verdict.FLAT, phi=phi, d_a=d_a)
        a, b = _extent(xs)
        conn = _component_at(above, vi - v0, ui - u0)
        xs = xs if conn is None else xg[band & conn]
        if not xs.size or xs.min() > a + px or xs.max() < b - px:
            return Evaluation(patch=patch_dbg, verdict=Verdict.SWEEP_BLOCKED, phi=phi, d_a=d_a)
        width = b - a + px
        if width < g.opening_min:
            return Evaluation(patch=patch_dbg, verdict=Verdict.TOO_NARROW, phi=phi, d_a=d_a)
        if p.thin_wall_width is not None and width < p.thin_wall_width and \
                z_ref + d - float(D[band].min()) > p.thin_wall_aspect * width:
            return Evaluation(patch=patch_dbg, verdict=Verdict.THIN_WALL, phi=phi, d_a=d_a,
                              width=width)
        if width + p.width_clearance_px * px > g.opening_max:  # the band is cut at the
            # open jaws' inner faces: what reaches them at the tips' depth is at least as
            # wide as the opening; the true edges lie up to a pixel beyond b and a
            return Evaluation(patch=patch_dbg, verdict=Verdict.TOO_WIDE, phi=phi, d_a=d_a,
                              width=width)
    else:
        reach = g.opening_max / 2.0 + jaw_x
        right = above & strip & (xg > lo) & (xg <= reach)
        left = above & strip & (xg < -lo) & (xg >= -reach)
        if not right.any() or not left.any():
            return Evaluation(patch=patch_dbg, verdict=Verdict.TOO_WIDE, phi=phi, d_a=d_a)
        a, b = float(xg[left].max()), float(xg[right].min())
        width = b - a - px
        if width < g.opening_min + 2.0 * jaw_x:
            return Evaluation(patch=patch_dbg, verdict=Verdict.TOO_NARROW, phi=phi, d_a=d_a,
                              width=width)
    if outer:  # centre between the contacts: both jaws touch together (inner grasps: the
        shift(0.5 * (a + b))  # inscribed circle's centre, free of the contacts' pixel steps)
    d_a = approach()
    if d_a is None:
        return Evaluation(patch=patch_dbg, verdict=Verdict.NO_DATA, phi=phi)
    if p.full_jaw_footprints:  # the jaws' whole footprints, beyond the window too
        jaws = _jaws_min(scene, xc, yc, cphi, sphi, lo, hi, z_ref + d_max)
        if jaws is not None:
            d_a = min(d_a, jaws - z_ref)
    if d_a <= p.epsilon_p:
        return Evaluation(patch=patch_dbg, verdict=Verdict.APPROACH_TOO_SHALLOW, phi=phi, d_a=d_a)
    d = min(d, d_a)
    if outer and p.strip_valley is not None and _two_parts(D, valid, xg, strip, b - a, px,
                                                           p.strip_valley):
        return Evaluation(patch=patch_dbg, verdict=Verdict.TWO_PARTS, phi=phi, d_a=d_a)
    if outer and p.contact_obliquity and _contact_obliquity(
            D, valid, xg, strip, cphi, sphi, b - a, px, intr, p.depth_tolerance,
            g.jaw_size[1] / 2.0) > math.atan(combined_friction(g.friction,
                                                               PART_CONTACT.mu_static)):
        return Evaluation(patch=patch_dbg, verdict=Verdict.OBLIQUE_CONTACT, phi=phi, d_a=d_a)

    # Palm: its bottom is jaw_z above the tips; keep palm_clearance above every obstacle
    # under its whole footprint (which may reach beyond this hypothesis' window).
    palm_min, palm_valid = _palm_min(scene, xc, yc, cphi, sphi,
                                     z_ref + d - jaw_z + p.palm_clearance)
    if palm_min is None or palm_valid < p.min_valid_fraction:
        return Evaluation(patch=patch_dbg, verdict=Verdict.NO_DATA, phi=phi, d_a=d_a)
    d_palm = palm_min - p.palm_clearance - z_ref + jaw_z
    if d_palm < d:
        if d_palm <= p.epsilon_p:
            return Evaluation(patch=patch_dbg, verdict=Verdict.PALM_COLLISION, phi=phi, d_a=d_a)
        d = d_palm
    if scene.container is not None:  # the bin's walls: palm and jaw rectangles, exactly
        open_half = (g.opening_max if outer else g.opening_min) / 2.0 + jaw_x / 2.0
        rects = [(_rectangle(g.palm_size[0] / 2.0, g.palm_size[1] / 2.0), -jaw_z),
                 (np.vstack([_rectangle(jaw_x / 2.0, g.jaw_size[1] / 2.0, open_half),
                             _rectangle(jaw_x / 2.0, g.jaw_size[1] / 2.0, -open_half)]), 0.0)]
        for corners, dz in rects:
            xy = np.column_stack([xc + cphi * corners[:, 0] - sphi * corners[:, 1],
                                  yc + sphi * corners[:, 0] + cphi * corners[:, 1]])
            d_wall = scene.container.max_travel(xy, z_ref + dz, d, p.palm_clearance)
            if d_wall < d:
                if d_wall <= p.epsilon_p:
                    return Evaluation(patch=patch_dbg, verdict=Verdict.WALL_COLLISION,
                                      phi=phi, d_a=d_a)
                d = d_wall
    if not outer and p.inner_rim_depth:  # the tips epsilon_p into the wall on both sides
        d_rim = _rim_depth(D, valid, xg, strip, z_ref + d - p.depth_tolerance,
                           g.opening_min / 2.0 + jaw_x, g.opening_max / 2.0 + jaw_x)
        if d_rim is None or z_ref + d - d_rim <= p.epsilon_p:
            return Evaluation(patch=patch_dbg, verdict=Verdict.APPROACH_TOO_SHALLOW, phi=phi,
                              d_a=d_a)
    clearance = float("nan")
    if not outer:  # closed jaws' rectangle to the nearest wall pixel (edge: half a pixel out)
        wall = valid & (D < z_ref + d - p.depth_tolerance)
        if wall.any():
            ex = np.maximum(np.abs(xg[wall]) - (g.opening_min / 2.0 + jaw_x), 0.0)
            ey = np.maximum(np.abs(yg[wall]) - g.jaw_size[1] / 2.0, 0.0)
            clearance = float(np.sqrt(ex * ex + ey * ey).min()) - 0.5 * px
    lever = float("nan")
    if outer:  # the object's level, as ``structure`` above
        lever = _lever(scene, vi, ui, z0 - 0.5 * step, thr, xc, yc, cphi, sphi,
                       0.5 * g.opening_max)
        if p.max_lever is not None and abs(lever) > p.max_lever:
            return Evaluation(patch=patch_dbg, verdict=Verdict.OFF_CENTRE, phi=phi, d_a=d_a,
                              width=width, p_CG=np.array([xc, yc, z_ref]), lever=lever)
    u_ref = xc * intr.fx / z_ref + intr.cx
    v_ref = yc * intr.fy / z_ref + intr.cy
    return Evaluation(patch=patch_dbg, verdict=Verdict.ACCEPTED, phi=phi, d_a=d_a,
                      approach_depth=d, width=width, p_CG=np.array([xc, yc, z_ref]),
                      u=u_ref, v=v_ref, clearance=clearance, lever=lever)
