"""Helpers of the planner tests."""

import math

from models.specs import LAYOUT
from systems.planner.synthetic import Box

Z_FLOOR = LAYOUT.camera_height_above_bin  # depth of the bin floor below the Kinect [m]


def angle_error(a: float, b: float) -> float:
    """|a - b| modulo pi (a parallel gripper is symmetric under phi -> phi + pi) [rad]."""
    return abs(math.remainder(a - b, math.pi))


def bin_walls(z_floor: float = Z_FLOOR) -> list[Box]:
    """The bin's four walls in the camera frame (camera above the interior centre)."""
    ix, iy = LAYOUT.bin_inner_size
    t, h = LAYOUT.bin_wall_thickness, LAYOUT.bin_wall_height
    top = z_floor - h
    return [Box(0.0, (iy + t) / 2, ix + 2 * t, t, 0.0, top, z_floor),
            Box(0.0, -(iy + t) / 2, ix + 2 * t, t, 0.0, top, z_floor),
            Box((ix + t) / 2, 0.0, t, iy, 0.0, top, z_floor),
            Box(-(ix + t) / 2, 0.0, t, iy, 0.0, top, z_floor)]
