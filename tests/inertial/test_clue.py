"""grasp_clue_points on synthetic depth images (a pinhole camera looking straight down at
boxes on the bin floor, ray-cast analytically)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix

from models.specs import LAYOUT
from systems.inertial.clue import ClueArgumentError, grasp_clue_points
from systems.planner.types import CameraIntrinsics

K = CameraIntrinsics.kinect()
X_WC = RigidTransform(RotationMatrix.MakeXRotation(math.pi), LAYOUT.p_WC)
FLOOR = LAYOUT.bin_floor_top_z


def render(boxes, intr=K, X=X_WC, floor=FLOOR):
    """Depth [m] of the floor plane and boxes (centre xy, yaw, size x, y, height)."""
    u, v = np.meshgrid(np.arange(intr.width), np.arange(intr.height))
    d_C = np.stack([(u - intr.cx) / intr.fx, (v - intr.cy) / intr.fy, np.ones_like(u, float)])
    R, p = X.rotation().matrix(), X.translation()
    d_W = np.einsum("ij,jhw->ihw", R, d_C)
    depth = (floor - p[2]) / d_W[2]
    for (cx, cy), yaw, (sx, sy, h) in boxes:
        z = (floor + h - p[2]) / d_W[2]
        x, y = p[0] + d_W[0] * z, p[1] + d_W[1] * z
        c, s = math.cos(yaw), math.sin(yaw)
        lx, ly = c * (x - cx) + s * (y - cy), -s * (x - cx) + c * (y - cy)
        inside = (np.abs(lx) < sx / 2) & (np.abs(ly) < sy / 2)
        depth = np.where(inside & (z < depth), z, depth)
    return depth.astype(np.float32)


BOX = ((0.40, 0.02), 0.3, (0.10, 0.03, 0.02))  # a rod-sized box


def _X_WG(xy, yaw_jaws):
    """G looking down (z_G = -z_W) at the box's top, jaw axis at yaw_jaws."""
    R = RotationMatrix.MakeZRotation(yaw_jaws) @ RotationMatrix.MakeXRotation(math.pi)
    return RigidTransform(R, [xy[0], xy[1], FLOOR + 0.02])


def _footprint_in_G(box, X_WG, margin):
    (cx, cy), yaw, (sx, sy, _) = box

    def inside(pts_G):
        p_W = np.column_stack([pts_G, np.zeros(len(pts_G))])
        p_W = (X_WG.GetAsMatrix4() @ np.column_stack([p_W, np.ones(len(p_W))]).T)[:3].T
        c, s = math.cos(yaw), math.sin(yaw)
        lx = c * (p_W[:, 0] - cx) + s * (p_W[:, 1] - cy)
        ly = -s * (p_W[:, 0] - cx) + c * (p_W[:, 1] - cy)
        return (np.abs(lx) <= sx / 2 + margin) & (np.abs(ly) <= sy / 2 + margin)

    return inside


def test_box_pixels_lie_in_its_footprint_in_G():
    depth = render([BOX])
    X_WG = _X_WG((0.43, 0.03), 0.7)  # off the box centre, jaws turned
    pts = grasp_clue_points(depth, K, X_WC, X_WG, max_points=100000)
    assert pts.shape[1] == 2 and len(pts) > 100
    px = (LAYOUT.p_WC[2] - FLOOR) / K.fx  # one pixel on the floor [m]
    assert np.all(_footprint_in_G(BOX, X_WG, 1.5 * px)(pts))
    # they fill it: the extent along the box's long axis in G is its length
    yaw_G = BOX[1] - 0.7  # the box's axis in G: G's x-y is the world's mirrored about x_G
    axis = np.array([math.cos(-yaw_G), math.sin(-yaw_G)])
    extent = pts @ axis
    assert extent.max() - extent.min() == pytest.approx(0.10, abs=3 * px)
    # G x-y coordinates: the box centre is where X_WG^-1 puts it
    centre_G = X_WG.inverse() @ np.array([0.40, 0.02, FLOOR + 0.02])
    np.testing.assert_allclose(pts.mean(axis=0), centre_G[:2], atol=2 * px)


def test_accepts_RigidTransforms_or_4x4_and_Drake_images():
    from pydrake.systems.sensors import ImageDepth32F

    depth = render([BOX])
    img = ImageDepth32F(K.width, K.height)
    img.mutable_data[:, :, 0] = depth
    X_WG = _X_WG((0.40, 0.02), 0.0)
    a = grasp_clue_points(img, K, X_WC, X_WG)
    b = grasp_clue_points(depth, K, X_WC.GetAsMatrix4(), X_WG.GetAsMatrix4())
    np.testing.assert_array_equal(a, b)


def test_invalid_pixels_are_no_data():
    depth = render([BOX])
    X_WG = _X_WG((0.40, 0.02), 0.0)
    full = grasp_clue_points(depth, K, X_WC, X_WG, max_points=100000)
    spoilt = depth.copy()
    rows, cols = np.nonzero(depth < depth.max() - 0.01)  # the box's pixels
    n = len(rows)
    spoilt[rows[: n // 3], cols[: n // 3]] = np.nan
    spoilt[rows[n // 3: n // 2], cols[n // 3: n // 2]] = np.inf
    spoilt[rows[n // 2: 2 * n // 3], cols[n // 2: 2 * n // 3]] = 0.0
    spoilt[:40] = -np.inf  # and some floor
    pts = grasp_clue_points(spoilt, K, X_WC, X_WG, max_points=100000)
    assert len(pts) == len(full) - 2 * n // 3
    px = (LAYOUT.p_WC[2] - FLOOR) / K.fx
    assert np.all(_footprint_in_G(BOX, X_WG, 1.5 * px)(pts))
    assert grasp_clue_points(np.full_like(depth, np.nan), K, X_WC, X_WG).shape == (0, 2)


def test_empty_scene_gives_no_points():
    pts = grasp_clue_points(render([]), K, X_WC, _X_WG((0.38, 0.0), 0.2))
    assert pts.shape == (0, 2)


def test_radius_height_floor_and_bin_walls():
    """(segment=False: every object pixel near the grasp, not only the grasped part)"""
    far = ((0.30, -0.07), 0.0, (0.04, 0.04, 0.03))  # 0.13 m from the grasp point
    low = ((0.45, -0.06), 0.0, (0.04, 0.04, 0.003))  # below min_height
    depth = render([BOX, far, low])
    X_WG = _X_WG((0.40, 0.02), 0.0)
    n_near = len(grasp_clue_points(render([BOX]), K, X_WC, X_WG, radius=0.08,
                                   max_points=100000, segment=False))
    assert len(grasp_clue_points(depth, K, X_WC, X_WG, radius=0.08,
                                 max_points=100000, segment=False)) == n_near
    n_all = len(grasp_clue_points(depth, K, X_WC, X_WG, max_points=100000, segment=False))
    assert n_all > n_near + 100  # the far box is within 0.15 m
    # with a lower min_height the thin plate counts too
    assert len(grasp_clue_points(depth, K, X_WC, X_WG, min_height=0.001,
                                 max_points=100000, segment=False)) > n_all + 100
    # a box outside the bin counts only with an explicit floor and no interior bound
    out = ((LAYOUT.bin_center_xy[0] + 0.16, 0.0), 0.0, (0.03, 0.03, 0.03))
    depth = render([out])
    X_WG = _X_WG(out[0], 0.0)
    assert grasp_clue_points(depth, K, X_WC, X_WG).shape == (0, 2)
    assert len(grasp_clue_points(depth, K, X_WC, X_WG, floor_z=FLOOR)) > 50


def test_segmentation_keeps_the_grasped_part_only():
    """A neighbour (apart, or touching but on top: a depth jump) is left out; a part
    at the same height touching the grasped one is one region (cannot be told apart)."""
    X_WG = _X_WG((0.40, 0.02), 0.0)
    alone = grasp_clue_points(render([BOX]), K, X_WC, X_WG, max_points=100000)
    apart = ((0.36, -0.06), 0.0, (0.05, 0.03, 0.02))
    on_top = ((0.44, 0.03), 1.2, (0.08, 0.02, 0.035))  # crosses the box, 15 mm higher
    depth = render([BOX, apart, on_top])
    every = grasp_clue_points(depth, K, X_WC, X_WG, max_points=100000, segment=False)
    seg = grasp_clue_points(depth, K, X_WC, X_WG, max_points=100000)
    assert len(every) > len(alone) + 300
    px = (LAYOUT.p_WC[2] - FLOOR) / K.fx
    assert np.all(_footprint_in_G(BOX, X_WG, 1.5 * px)(seg))
    assert len(seg) > 0.8 * len(alone) - 0.0  # the box minus what the top part hides
    # seeded by the pixels around the grasp point: a grasp on the top part keeps that one
    X_top = _X_WG(on_top[0], 1.2)
    seg_top = grasp_clue_points(depth, K, X_WC, X_top, max_points=100000)
    assert np.all(_footprint_in_G(on_top, X_top, 1.5 * px)(seg_top))
    # nothing near the grasp point: no region is seeded
    X_far = _X_WG((0.30, 0.08), 0.0)
    assert grasp_clue_points(render([BOX]), K, X_WC, X_far).shape == (0, 2)


def test_subsampling_is_deterministic_and_bounded():
    depth = render([BOX])
    X_WG = _X_WG((0.40, 0.02), 0.0)
    a = grasp_clue_points(depth, K, X_WC, X_WG, max_points=50)
    b = grasp_clue_points(depth.copy(), K, X_WC, X_WG, max_points=50)
    assert a.shape == (50, 2)
    np.testing.assert_array_equal(a, b)
    full = grasp_clue_points(depth, K, X_WC, X_WG, max_points=100000)
    assert {tuple(p) for p in a} <= {tuple(p) for p in full}
    # spread over the box, not its first rows
    assert np.ptp(a, axis=0).max() > 0.5 * np.ptp(full, axis=0).max()


def test_bad_arguments_name_themselves():
    depth = render([BOX])
    X_WG = _X_WG((0.40, 0.02), 0.0)
    with pytest.raises(ClueArgumentError, match="depth"):
        grasp_clue_points(depth[:-1], K, X_WC, X_WG)
    with pytest.raises(ClueArgumentError, match="X_WC"):
        grasp_clue_points(depth, K, np.eye(3), X_WG)
    with pytest.raises(ClueArgumentError, match="X_WG"):
        grasp_clue_points(depth, K, X_WC, 2.0 * np.eye(4))
    with pytest.raises(ClueArgumentError, match="intrinsics"):
        grasp_clue_points(depth, (1, 2, 3), X_WC, X_WG)
    with pytest.raises(ClueArgumentError, match="radius"):
        grasp_clue_points(depth, K, X_WC, X_WG, radius=0.0)
    with pytest.raises(ClueArgumentError, match="min_height"):
        grasp_clue_points(depth, K, X_WC, X_WG, min_height=-0.01)
    with pytest.raises(ClueArgumentError, match="max_points"):
        grasp_clue_points(depth, K, X_WC, X_WG, max_points=0)
    with pytest.raises(ClueArgumentError, match="edge_jump"):
        grasp_clue_points(depth, K, X_WC, X_WG, edge_jump=-1.0)
    with pytest.raises(ClueArgumentError, match="interior_xy"):
        grasp_clue_points(depth, K, X_WC, X_WG, interior_xy=((0.5, 0.0), (0.4, 0.1)))


def test_clue_of_a_rendered_rod_picks_its_true_pose():
    """A piston rod lying on the bin floor, grasped in its big bore: the clue from the
    depth image decides the end-to-end flip the gripper geometry is (here, by a forced
    margin) deemed unable to tell."""
    from models.specs import GRIPPER
    from systems.inertial.pose import (
        DisambiguationParams,
        GraspGeometry,
        GraspType,
        ObjectModel,
        PoseStatus,
        estimate_grasp_pose,
    )
    from systems.inertial.reference import rod_mass_properties, rod_solid_points
    from tests.inertial.helpers import rod_phi_S

    rod = rod_mass_properties()
    pts_O = rod_solid_points(spacing=0.002)
    model = ObjectModel.from_inertia(rod.p_OC, rod.I_C_O, pts_O, point_volume=0.002**3)
    X_SG = RigidTransform(GRIPPER.p_SG)
    geo = GraspGeometry(0.036 - 2 * GRIPPER.jaw_size[0], GraspType.INNER,
                        jaw_contact_width=0.010)
    forced = DisambiguationParams(ambiguity_margin=10.0)
    for yaw_rod, yaw_jaws in ((0.3, 0.0), (2.5, 1.0), (-1.2, -0.4)):
        # the rod flat on the floor (bore axis up), the big bore at the bin centre
        X_WO = RigidTransform(RotationMatrix.MakeZRotation(yaw_rod),
                              [LAYOUT.bin_center_xy[0] - 0.03, LAYOUT.bin_center_xy[1], 0.0])
        dense = rod_solid_points(spacing=0.001)  # denser than the pixels: no see-through
        p_W = (X_WO @ dense.T).T
        p_W[:, 2] += FLOOR - p_W[:, 2].min()
        X_WG = _X_WG(X_WO.translation()[:2], yaw_jaws)
        X_WG = RigidTransform(X_WG.rotation(), [*X_WO.translation()[:2], p_W[:, 2].max()])
        # z-buffer the solid's points into the image over the floor
        depth = render([])
        p_C = (X_WC.inverse() @ p_W.T).T
        u = np.round(K.fx * p_C[:, 0] / p_C[:, 2] + K.cx).astype(int)
        v = np.round(K.fy * p_C[:, 1] / p_C[:, 2] + K.cy).astype(int)
        np.minimum.at(depth, (v, u), p_C[:, 2].astype(np.float32))
        clue = grasp_clue_points(depth, K, X_WC, X_WG)
        assert 100 < len(clue) <= 400
        # the true grasp: the rod's pose in G, its O origin in the bore axis
        X_GO = X_WG.inverse() @ RigidTransform(X_WO.rotation(), [*X_WO.translation()[:2],
                                                                  p_W[:, 2].mean()])
        phi = rod_phi_S(X_SG @ X_GO)
        assert estimate_grasp_pose(phi, model, geo, X_SG, params=forced).status \
            == PoseStatus.AMBIGUOUS
        res = estimate_grasp_pose(phi, model, geo, X_SG, clue_points_G=clue, params=forced)
        assert res.status == PoseStatus.RESOLVED_BY_IMAGE
        # the chosen rod points the way it lies: its big bore (O) where the pixels say
        # (the hypotheses share the COM and differ by half turns about it)
        bore_true = X_GO.translation()[:2]
        assert np.linalg.norm(res.X_GO.translation()[:2] - bore_true) < 0.005, yaw_rod
        wrong = estimate_grasp_pose(phi, model, geo, X_SG, clue_points_G=-clue, params=forced)
        assert np.linalg.norm(wrong.X_GO.translation()[:2] - bore_true) > 0.02
