"""Consistency of the hardware numbers that several components rely on."""

import math

from models.specs import GRIPPER, KINECT, LAYOUT, PISTON_ROD


def test_closed_jaws_fit_the_big_end_bore_for_the_inner_grasp():
    half_x = GRIPPER.opening_min / 2 + GRIPPER.jaw_size[0]
    half_y = GRIPPER.jaw_size[1] / 2
    corner = math.hypot(half_x, half_y)
    assert corner < PISTON_ROD.big_end_bore / 2 - 0.001  # >= 1 mm radial clearance


def test_open_jaws_span_the_big_end_bore():
    # the inner faces open to opening_max; the outer faces must reach the bore wall
    assert GRIPPER.opening_max + 2 * GRIPPER.jaw_size[0] > PISTON_ROD.big_end_bore


def test_kinect_sees_the_bin_and_markers_within_its_range():
    depth_floor = LAYOUT.camera_height_above_bin
    assert KINECT.z_min < depth_floor - 0.2 and depth_floor < KINECT.z_max
    half_w = depth_floor * KINECT.width / 2 / KINECT.focal_px
    half_h = depth_floor * KINECT.height / 2 / KINECT.focal_px
    cx, cy = LAYOUT.bin_center_xy
    for x, y, _ in LAYOUT.markers:
        assert abs(x - cx) < half_w and abs(y - cy) < half_h
