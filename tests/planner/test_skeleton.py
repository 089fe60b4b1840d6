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
