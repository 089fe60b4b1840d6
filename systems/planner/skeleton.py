"""Topological skeleton (Zhang-Suen thinning) and line fits for the orientation Phi.

``cv2.ximgproc`` is not in opencv-python-headless, so the thinning is implemented here:
each sub-iteration computes every pixel's 8-neighbour code with one ``cv2.filter2D`` and
looks the deletion decision up in a 256-entry table (vectorised, fast on small patches).
"""

from __future__ import annotations

import math

import cv2
import numpy as np

# Neighbour weights: P2 (N) = 1, P3 (NE) = 2, P4 (E) = 4, P5 (SE) = 8, P6 (S) = 16,
# P7 (SW) = 32, P8 (W) = 64, P9 (NW) = 128 (filter2D correlates: K[dy + 1, dx + 1]).
_CODE_KERNEL = np.array([[128, 1, 2], [64, 0, 4], [32, 16, 8]], dtype=np.float32)


def _zhang_suen_tables() -> tuple[np.ndarray, np.ndarray]:
    first = np.zeros(256, dtype=bool)
    second = np.zeros(256, dtype=bool)
    for code in range(256):
        p = [(code >> k) & 1 for k in range(8)]  # p[0] = P2 ... p[7] = P9
        b = sum(p)
        a = sum(1 for k in range(8) if p[k] == 0 and p[(k + 1) % 8] == 1)
        p2, p4, p6, p8 = p[0], p[2], p[4], p[6]
        base = 2 <= b <= 6 and a == 1
        first[code] = base and p2 * p4 * p6 == 0 and p4 * p6 * p8 == 0
        second[code] = base and p2 * p4 * p8 == 0 and p2 * p6 * p8 == 0
    return first, second


_DELETE_FIRST, _DELETE_SECOND = _zhang_suen_tables()
_KEEP = tuple((~t).astype(np.uint8) for t in (_DELETE_FIRST, _DELETE_SECOND))  # 1 = keep


def skeletonize(binary: np.ndarray, max_iterations: int = 100) -> np.ndarray:
    """Zhang-Suen thinning of a 2-D binary image; returns a bool array of the same shape.

    Per sub-iteration: the neighbour code (at most 255, exact in uint8) by one
    ``cv2.filter2D``, the table of pixels to keep looked up by ``cv2.LUT`` and ANDed with the
    image (an entry that fires on a background pixel is harmless: 0 AND anything is 0), so
    the image itself is not needed to mask the table; changes are detected from the
    foreground count; a sub-iteration after one that deleted nothing reuses its codes.
    (numpy's AND and count on these small uint8 images cost half of
    OpenCV's subtract and countNonZero.)  Thinning has converged once two consecutive
    sub-iterations deleted nothing (the next one sees the image its twin saw), which is the
    same image as running whole iterations until one deletes nothing.
    """
    img = np.zeros((binary.shape[0] + 2, binary.shape[1] + 2), dtype=np.uint8)
    img[1:-1, 1:-1] = binary  # bool -> 0/1
    count = np.count_nonzero(img)
    codes, keep, thinned = np.empty_like(img), np.empty_like(img), np.empty_like(img)
    idle = 0  # consecutive sub-iterations without a deletion
    for _ in range(max_iterations):
        for table in _KEEP:
            if not idle:  # (after an idle sub-iteration the image and so its codes are
                # unchanged: the next sub-iteration looks its own table up in them)
                cv2.filter2D(img, -1, _CODE_KERNEL, dst=codes, borderType=cv2.BORDER_CONSTANT)
            cv2.LUT(codes, table, dst=keep)
            np.bitwise_and(img, keep, out=thinned)
            n = np.count_nonzero(thinned)
            if n < count:
                img, thinned, count, idle = thinned, img, n, 0
            else:
                idle += 1
                if idle == 2:
                    return img[1:-1, 1:-1] > 0
    return img[1:-1, 1:-1] > 0


def fit_line_lstsq(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Total least squares line through (N, 2) points: (point, unit direction).

    Closed form: the principal axis of the 2x2 scatter matrix."""
    centre = np.ones(len(points)) @ points / len(points)  # the mean (pixel sums are exact)
    d = points - centre
    m = d.T @ d
    sxx, syy, sxy = float(m[0, 0]), float(m[1, 1]), float(m[0, 1])
    theta = 0.5 * math.atan2(2.0 * sxy, sxx - syy)
    return centre, np.array([math.cos(theta), math.sin(theta)])


def fit_line_ransac(points: np.ndarray, rng: np.random.Generator, iterations: int,
                    inlier_distance: float, max_points: int = 200) -> tuple[np.ndarray, np.ndarray]:
    """RANSAC line (Fischler and Bolles) through (N, 2) points, refined by total least
    squares on the inliers of the best sample: (point, unit direction).  More than
    ``max_points`` points are subsampled (seeded) first."""
    n = len(points)
    if n < 3:
        return fit_line_lstsq(points)
    if n > max_points:
        points = points[rng.choice(n, max_points, replace=False)]
        n = max_points
    ij = rng.integers(0, n, size=(iterations, 2))
    ij = ij[ij[:, 0] != ij[:, 1]]
    if len(ij) == 0:
        return fit_line_lstsq(points)
    p_i = points[ij[:, 0]]
    d = points[ij[:, 1]] - p_i
    # Distance of every point to every sample line (times its length) as one product:
    # (p - p_i) x d = p . (d_y, -d_x) - (p_i x d).  Pixel coordinates are multiples of 1/2,
    # so every term is exact in float64 and the test equals the one on differences.
    normal = np.empty((2, len(ij)))
    normal[0], normal[1] = d[:, 1], -d[:, 0]
    distance = points @ normal  # (points, samples)
    distance += p_i[:, 1] * d[:, 0] - p_i[:, 0] * d[:, 1]
    np.abs(distance, out=distance)
    inliers = distance <= inlier_distance * np.hypot(d[:, 0], d[:, 1])
    chosen = points[inliers[:, int(inliers.view(np.uint8).sum(axis=0, dtype=np.intp).argmax())]]
    if len(chosen) < 2:
        return fit_line_lstsq(points)
    return fit_line_lstsq(chosen)
