"""Zhang-Suen skeleton and the line fits used for Phi."""

import math

import numpy as np
import pytest

from systems.planner.skeleton import fit_line_lstsq, fit_line_ransac, skeletonize


def test_skeleton_of_bar_is_its_medial_line():
    img = np.zeros((40, 60), bool)
    img[15:24, 5:55] = True  # 9 px thick, medial row 19
    skel = skeletonize(img)
    rows, cols = np.nonzero(skel)
    assert skel.sum() < img.sum() / 5
    assert np.all(np.abs(rows - 19) <= 1)
    assert cols.max() - cols.min() >= 40
    # Thinning keeps a one-pixel line unchanged and removes nothing from an empty image.
    line = np.zeros((10, 10), bool)
    line[5, 1:9] = True
    np.testing.assert_array_equal(skeletonize(line), line)
    assert not skeletonize(np.zeros((5, 5), bool)).any()


def test_skeleton_of_ring_stays_connected_loop():
    yy, xx = np.mgrid[:41, :41]
    r = np.hypot(xx - 20, yy - 20)
    skel = skeletonize((r > 8) & (r < 14))
    rr = r[skel]
    assert np.all((rr > 8) & (rr < 14))
    assert skel.sum() > 2 * math.pi * 9  # a closed loop, not a few points


@pytest.mark.parametrize("angle", [0.0, 0.4, 1.2, -0.7, math.pi / 2])
def test_line_fits_recover_direction(angle):
    rng = np.random.default_rng(7)
    t = np.linspace(-20, 20, 30)
    d = np.array([math.cos(angle), math.sin(angle)])
    pts = t[:, None] * d + rng.normal(scale=0.3, size=(30, 2)) + [30.0, 25.0]
    outliers = rng.uniform(0, 50, size=(8, 2))
    for point, direction in (fit_line_lstsq(pts),
                             fit_line_ransac(np.vstack([pts, outliers]), 7, 64, 1.0)):
        assert abs(float(direction @ d)) == pytest.approx(1.0, abs=1 - math.cos(math.radians(2)))
        rel = point - [30.0, 25.0]
        assert abs(rel[0] * d[1] - rel[1] * d[0]) < 1.0


def test_ransac_is_deterministic_under_a_seed():
    rng_pts = np.random.default_rng(0)
    pts = rng_pts.uniform(0, 30, size=(25, 2))
    a = fit_line_ransac(pts, 5, 32, 1.0)
    b = fit_line_ransac(pts, 5, 32, 1.0)
    np.testing.assert_array_equal(a[1], b[1])


def _zhang_suen_reference(binary: np.ndarray) -> np.ndarray:
    """Zhang and Suen (1984) as written in the paper, pixel by pixel: each iteration's two
    sub-iterations mark the pixels to delete on the image as it was, then delete them."""
    img = np.pad(binary.astype(np.uint8), 1)
    while True:
        changed = False
        for step in (0, 1):
            marked = []
            for r in range(1, img.shape[0] - 1):
                for c in range(1, img.shape[1] - 1):
                    if not img[r, c]:
                        continue
                    p = [img[r - 1, c], img[r - 1, c + 1], img[r, c + 1], img[r + 1, c + 1],
                         img[r + 1, c], img[r + 1, c - 1], img[r, c - 1], img[r - 1, c - 1]]
                    b = sum(p)
                    a = sum(1 for k in range(8) if p[k] == 0 and p[(k + 1) % 8] == 1)
                    p2, p4, p6, p8 = p[0], p[2], p[4], p[6]
                    if step == 0:
                        cond = p2 * p4 * p6 == 0 and p4 * p6 * p8 == 0
                    else:
                        cond = p2 * p4 * p8 == 0 and p2 * p6 * p8 == 0
                    if 2 <= b <= 6 and a == 1 and cond:
                        marked.append((r, c))
            for r, c in marked:
                img[r, c] = 0
            changed |= bool(marked)
        if not changed:
            return img[1:-1, 1:-1] > 0


def test_skeleton_equals_the_pixelwise_definition_on_random_patches():
    """The table-driven thinning (with its reuse of the neighbour codes after a sub-iteration
    that deleted nothing) gives the textbook algorithm's image on random blobs."""
    import cv2

    rng = np.random.default_rng(11)
    for i in range(40):
        h, w = (int(x) for x in rng.integers(3, 28, 2))
        img = rng.random((h, w)) < rng.uniform(0.2, 0.8)
        if i % 2:
            img = cv2.dilate(img.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)
        np.testing.assert_array_equal(skeletonize(img), _zhang_suen_reference(img))


def _tls_reference(points: np.ndarray):
    """Total least squares by the eigenvectors of the centred scatter matrix (numpy)."""
    centre = points.mean(axis=0)
    w, v = np.linalg.eigh(np.cov((points - centre).T))
    return centre, v[:, int(np.argmax(w))]


@pytest.mark.parametrize("seed", range(6))
def test_lstsq_line_is_the_principal_axis(seed):
    """fit_line_lstsq (cv2.fitLine) = the scatter matrix's principal axis through the
    centroid, on half-pixel coordinates such as the skeleton's (its direction is returned
    in float32: within 0.03 deg even for these near-isotropic clouds)."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 80))
    pts = rng.integers(0, 120, size=(n, 2)) * 0.5 + rng.integers(0, 2) * 0.25
    point, direction = fit_line_lstsq(pts)
    centre, axis = _tls_reference(pts)
    np.testing.assert_allclose(point, centre, atol=1e-4)
    assert abs(float(direction @ axis)) == pytest.approx(1.0, abs=1e-7)
    assert float(np.hypot(*direction)) == pytest.approx(1.0, abs=1e-6)
    # A single point: itself, some unit direction (no exception).
    p1, d1 = fit_line_lstsq(pts[:1])
    np.testing.assert_array_equal(p1, pts[0])
    assert float(np.hypot(*d1)) == pytest.approx(1.0)


@pytest.mark.parametrize("seed", range(6))
def test_ransac_consensus_is_the_best_sample_by_brute_force(seed):
    """The vectorised RANSAC picks the first sample with the most inliers (distance to the
    line through its two points <= inlier_distance) and fits its inliers, as a plain loop
    over the same draws does."""
    from systems.planner.skeleton import ransac_samples

    rng = np.random.default_rng(100 + seed)
    n = int(rng.integers(8, 150))
    pts = rng.integers(0, 60, size=(n, 2)).astype(float)
    t = rng.uniform(-15, 15, n // 2)
    pts[:n // 2] = np.round(np.column_stack([30 + t, 30 + 0.4 * t]))  # a line, half the points
    best, best_count = None, -1
    for i, j in ransac_samples(3, n, 48):
        d = pts[j] - pts[i]
        dist = np.abs(d[1] * (pts[:, 0] - pts[i, 0]) - d[0] * (pts[:, 1] - pts[i, 1]))
        inliers = dist <= 1.5 * np.hypot(*d)
        if inliers.sum() > best_count:
            best, best_count = inliers, int(inliers.sum())
    expected = fit_line_lstsq(pts[best])
    point, direction = fit_line_ransac(pts, 3, 48, 1.5)
    np.testing.assert_allclose(point, expected[0], atol=1e-9)
    np.testing.assert_allclose(direction, expected[1], atol=1e-9)


@pytest.mark.parametrize("seed", range(4))
def test_depth_edges_by_morphology_equal_the_pairwise_test(seed):
    """_no_depth_edge: no 4-neighbour more than the jump nearer or farther, pixel by pixel."""
    from systems.planner.evaluate import _no_depth_edge

    rng = np.random.default_rng(seed)
    D = (1.0 + 0.004 * rng.integers(0, 4, size=(23, 31))).astype(np.float32)
    jump = 0.008
    expected = np.ones(D.shape, bool)
    for dr, dc in ((0, 1), (0, -1), (1, 0), (-1, 0)):
        for r in range(D.shape[0]):
            for c in range(D.shape[1]):
                rr, cc = r + dr, c + dc
                if 0 <= rr < D.shape[0] and 0 <= cc < D.shape[1]:
                    if abs(float(D[rr, cc]) - float(D[r, c])) > jump:
                        expected[r, c] = False
    np.testing.assert_array_equal(_no_depth_edge(D, jump), expected)
    assert not expected.all() and expected.any()
