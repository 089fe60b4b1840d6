"""Intrinsics, projection, and the rendered image's pixel convention."""

import math

import numpy as np
import pytest
from pydrake.math import RigidTransform

from models.specs import KINECT, LAYOUT
from systems.kinect.camera import CameraIntrinsics
from systems.kinect.errors import KinectTypeError, KinectValueError


def test_intrinsics_from_spec_centre_and_fov():
    k = CameraIntrinsics.from_spec()
    assert (k.width, k.height, k.fx, k.fy) == (640, 480, KINECT.focal_px, KINECT.focal_px)
    assert (k.cx, k.cy) == (319.5, 239.5)
    fov = 2 * math.degrees(math.atan(k.width / 2 / k.fx))
    assert 57.0 <= fov <= 58.5  # SPEC section 7


def test_project_backproject_round_trip():
    k = CameraIntrinsics.from_spec()
    rng = np.random.default_rng(3)
    u = rng.integers(0, k.width, 50)
    v = rng.integers(0, k.height, 50)
    depth = np.full((k.height, k.width), np.nan)
    depth[v, u] = rng.uniform(0.8, 4.0, 50)
    p = k.backproject(depth)[v, u]
    uvz = k.project(p)
    np.testing.assert_allclose(uvz[:, 0], u, atol=1e-4)  # float32 ray grid
    np.testing.assert_allclose(uvz[:, 1], v, atol=1e-4)  # float32 ray grid
    np.testing.assert_allclose(uvz[:, 2], depth[v, u])


def test_rendered_cube_follows_the_pixel_convention(rendered):
    """The cube (0.1 m, top at 0.11 m) covers exactly the pixels whose centres project
    inside it: symmetric about the image centre, no half-pixel shift."""
    k = rendered.chain.intrinsics
    z_top = LAYOUT.p_WC[2] - (LAYOUT.bin_floor_top_z + 0.1)
    half = 0.05 * k.fx / z_top
    cols = np.nonzero(np.abs(rendered.ideal[240] - z_top) < 1e-4)[0]
    rows = np.nonzero(np.abs(rendered.ideal[:, 320] - z_top) < 1e-4)[0]
    assert cols.min() == math.ceil(k.cx - half) and cols.max() == math.floor(k.cx + half)
    assert rows.min() == math.ceil(k.cy - half) and rows.max() == math.floor(k.cy + half)


def test_markers_project_onto_their_rendered_tops(rendered):
    k = rendered.chain.intrinsics
    uvz = k.project_world(rendered.chain.X_WC_value, np.array(LAYOUT.markers))
    for u, v, z in uvz:
        assert rendered.ideal[round(v), round(u)] == pytest.approx(z, abs=1e-4)
    # image x runs along world +x, image y along world -y (specs frame conventions)
    assert uvz[1, 0] > uvz[0, 0] and uvz[2, 1] > uvz[1, 1]


def test_world_projection_uses_the_pose():
    k = CameraIntrinsics.from_spec()
    X_WC = RigidTransform([1.0, 2.0, 3.0])
    np.testing.assert_allclose(k.project_world(X_WC, [[1.0, 2.0, 4.0]])[0], [k.cx, k.cy, 1.0])


@pytest.mark.parametrize("kwargs, error", [
    (dict(fx=-1.0), KinectValueError), (dict(fy="a"), KinectTypeError),
    (dict(width=0), KinectValueError), (dict(height=2.5), KinectTypeError),
    (dict(cx=700.0), KinectValueError)])
def test_intrinsics_errors(kwargs, error):
    base = dict(fx=580.0, fy=580.0, cx=319.5, cy=239.5, width=640, height=480)
    with pytest.raises(error):
        CameraIntrinsics(**{**base, **kwargs})
    with pytest.raises(KinectValueError):
        CameraIntrinsics.from_spec().project(np.zeros((2, 2)))
