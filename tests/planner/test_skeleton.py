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
                             fit_line_ransac(np.vstack([pts, outliers]), rng, 64, 1.0)):
        assert abs(float(direction @ d)) == pytest.approx(1.0, abs=1 - math.cos(math.radians(2)))
        rel = point - [30.0, 25.0]
        assert abs(rel[0] * d[1] - rel[1] * d[0]) < 1.0


def test_ransac_is_deterministic_under_a_seed():
    rng_pts = np.random.default_rng(0)
    pts = rng_pts.uniform(0, 30, size=(25, 2))
    a = fit_line_ransac(pts, np.random.default_rng(5), 32, 1.0)
    b = fit_line_ransac(pts, np.random.default_rng(5), 32, 1.0)
    np.testing.assert_array_equal(a[1], b[1])
