"""The antipodal baseline adapter: our gripper copy in the WSG-50 frame convention, the
point cloud from a depth image, and a valid grasp from the manipulation package."""

import numpy as np
import pytest
from pydrake.math import RigidTransform

from models.specs import GRIPPER, LAYOUT
from systems.planner.antipodal import (
    TIP_Y,
    X_GB,
    build_scene,
    depth_to_cloud,
    first_valid_grasp,
    holds_points,
)
from systems.planner.synthetic import LyingCylinder, render
from tests.planner.helpers import Z_FLOOR

pytest.importorskip("manipulation")


def test_gripper_copy_geometry_in_wsg_frame():
    scene = build_scene()
    plant = scene.plant
    body = plant.GetBodyByName("body")
    inspector = scene.diagram.GetSubsystemByName("scene_graph").model_inspector()
    boxes = {}
    for gid in plant.GetCollisionGeometriesForBody(body):
        shape = inspector.GetShape(gid)
        if shape.__class__.__name__ == "Box":
            boxes[inspector.GetName(gid).split("::")[-1]] = (
                inspector.GetPoseInFrame(gid).translation(), shape.size())
    p_left, size = boxes["jaw_left"]
    # Jaw inner faces at the maximum opening, tips at y = TIP_Y (the finger-region edge).
    assert p_left[0] + size[0] / 2 == pytest.approx(-GRIPPER.opening_max / 2)
    assert p_left[1] + size[1] / 2 == pytest.approx(TIP_Y)
    assert size[1] == pytest.approx(GRIPPER.jaw_size[2]) and size[2] == pytest.approx(
        GRIPPER.jaw_size[1])
    # X_GB maps the jaw tip centre (G origin) to (0, TIP_Y, 0) in B and G_z (approach) to B_y.
    X_BG = X_GB.inverse()
    np.testing.assert_allclose(X_BG.translation(), [0.0, TIP_Y, 0.0], atol=1e-12)
    np.testing.assert_allclose(X_BG.rotation().matrix() @ [0, 0, 1], [0, 1, 0], atol=1e-12)


def test_first_valid_grasp_on_a_lying_cylinder(intrinsics, X_WC):
    # A box seen from above has vertical normals only (no antipodal pair); the cylinder's
    # flanks give horizontal normals.
    depth = render([LyingCylinder(0.0, 0.0, 0.02, 0.08, 0.3, Z_FLOOR - 0.02)], intrinsics,
                   Z_FLOOR)
    x, y = LAYOUT.bin_center_xy
    lo = np.array([x - 0.14, y - 0.11, LAYOUT.bin_floor_top_z + 0.003])
    hi = np.array([x + 0.14, y + 0.11, LAYOUT.bin_floor_top_z + 0.2])
    cloud = depth_to_cloud(depth, intrinsics, X_WC, lo, hi)
    assert cloud.size() > 50 and np.all(cloud.xyzs()[2] > lo[2])
    assert np.allclose(np.linalg.norm(cloud.normals(), axis=0), 1.0, atol=1e-6)
    seconds, samples, cost, X_WB = first_valid_grasp(build_scene(), cloud,
                                                     np.random.default_rng(0), 400, 30.0)
    assert np.isfinite(cost) and samples >= 1 and seconds > 0
    X_WG = X_WB @ X_GB.inverse()
    assert isinstance(X_WG, RigidTransform)
    # Valid = finite cost and box points between the fingers: the jaw tips are at the box.
    assert holds_points(X_WB, cloud)
    p_axis = X_WC.multiply([0.0, 0.0, Z_FLOOR - 0.02])  # cylinder centre
    assert np.linalg.norm(X_WG.translation() - p_axis) < 0.06
