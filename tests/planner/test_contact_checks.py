"""Outer grasps: the jaw strip must hold one object met squarely (issue #7).

Two parts touching side by side look like one blob wider than either; the jaws planned
around both close on two parts, which slipped in the lift (results/u4: 67#1, 91#1).  Jaws
meeting a part's outline obliquely (corners, 10-42 deg off the face normal in u4's slips)
hold it only while the friction cone allows: a contact more oblique than atan(mu) slides.
Synthetic depth images (systems/planner/synthetic.py); "old" = both checks off.
"""

import math

import numpy as np
import pytest

from diagrams.plant_config import PART_CONTACT, combined_friction
from models.specs import GRIPPER
from systems.planner import PlannerParams, PlanStatus, Verdict, plan
from systems.planner.synthetic import Box, LyingCylinder, kinect_noise, render
from systems.planner.types import PlannerInputError, PlannerTypeError
from tests.planner.helpers import Z_FLOOR, angle_error

OLD = dict(strip_valley=None, contact_obliquity=False)
VALLEY = dict(strip_valley=0.006)  # the default valley, whatever the obliquity default
OBLIQUE = dict(strip_valley=None, contact_obliquity=True)
# the pads (0.8) on the parts (0.5): mu 0.615, 31.6 deg
FRICTION_ANGLE = math.atan(combined_friction(GRIPPER.friction, PART_CONTACT.mu_static))


def _depth(shapes, intrinsics, noise_seed):
    depth = render(shapes, intrinsics, Z_FLOOR)
    if noise_seed is not None:
        depth = kinect_noise(depth, np.random.default_rng(noise_seed))
    return depth


def _pair(radius):
    """Two cylinders of ``radius`` lying side by side along C_x, touching at y = 0."""
    return [LyingCylinder(0.0, y, radius, 0.08, 0.0, Z_FLOOR - radius)
            for y in (-radius, radius)]


@pytest.mark.parametrize("noise_seed", [None, 0, 1])
@pytest.mark.parametrize("radius", [0.012, 0.015])
def test_two_touching_cylinders_are_not_one_object(intrinsics, radius, noise_seed):
    depth = _depth(_pair(radius), intrinsics, noise_seed)
    old = plan(depth, intrinsics, params=PlannerParams(max_poses=5, **OLD))
    # The old planner closes the jaws around both (its width: the pair's 4 r).
    assert old.status is PlanStatus.FOUND
    assert old.best.width == pytest.approx(4 * radius, abs=0.003)
    new = plan(depth, intrinsics, params=PlannerParams(max_poses=5, **VALLEY))
    # No pose spans both cylinders: every accepted width is at most one cylinder's 2 r
    # (plus a pixel and the noise margin), and the pair's poses are rejected as two parts.
    px = Z_FLOOR / intrinsics.fx
    assert all(p.width <= 2 * radius + px + PlannerParams().depth_tolerance
               for p in new.poses)
    assert any(h.verdict is Verdict.TWO_PARTS for h in new.hypotheses)


@pytest.mark.parametrize("noise_seed", [None, 0])
def test_one_cylinder_as_wide_as_the_pair_is_kept(intrinsics, noise_seed):
    # One 48 mm cylinder: the width of the 12 mm pair, no valley between the jaws.
    depth = _depth([LyingCylinder(0.0, 0.0, 0.024, 0.08, 0.0, Z_FLOOR - 0.024)], intrinsics,
                   noise_seed)
    old = plan(depth, intrinsics, params=PlannerParams(**OLD))
    new = plan(depth, intrinsics, params=PlannerParams(contact_obliquity=True, **VALLEY))
    assert old.status is PlanStatus.FOUND and new.status is PlanStatus.FOUND
    assert new.best.width == pytest.approx(old.best.width, abs=1e-9)
    assert new.best.phi == pytest.approx(old.best.phi, abs=1e-9)


def _square(yaw, x=0.0, y=0.0):
    return [Box(x, y, 0.04, 0.04, yaw, Z_FLOOR - 0.03, Z_FLOOR)]


@pytest.mark.parametrize("noise_seed", [None, 0])
@pytest.mark.parametrize("yaw_deg, x, y", [(45.0, 0.0, 0.0), (40.0, 0.0, 0.0),
                                           (45.0, 0.1, 0.05)])
def test_jaws_on_a_square_s_corners_are_rejected(intrinsics, yaw_deg, x, y, noise_seed):
    # A 40 mm square turned 40-45 deg: the skeleton's normal puts the jaws corner to corner
    # (55 mm apart), each jaw on two faces 40-45 deg off the closing axis > atan(mu).
    yaw = math.radians(yaw_deg)
    depth = _depth(_square(yaw, x, y), intrinsics, noise_seed)

    def off_face(phi):  # angle of the jaw axis to the nearest face normal (yaw, yaw + 90 deg)
        return min(angle_error(phi, yaw), angle_error(phi, yaw + math.pi / 2))

    old = plan(depth, intrinsics, params=PlannerParams(**OLD))
    assert old.status is PlanStatus.FOUND and off_face(old.best.phi) > FRICTION_ANGLE
    new = plan(depth, intrinsics, params=PlannerParams(max_poses=5, **OBLIQUE))
    assert all(off_face(p.phi) <= FRICTION_ANGLE for p in new.poses)
    assert any(h.verdict is Verdict.OBLIQUE_CONTACT for h in new.hypotheses)


@pytest.mark.parametrize("noise_seed", [None, 0])
def test_a_contact_within_the_friction_angle_is_kept(intrinsics, noise_seed):
    # The square turned 30 deg (< atan(0.8) = 38.7 deg) and a box turned 17 deg: unchanged.
    for shapes in (_square(math.radians(30.0)),
                   [Box(0.0, 0.0, 0.03, 0.06, 0.3, Z_FLOOR - 0.03, Z_FLOOR)]):
        depth = _depth(shapes, intrinsics, noise_seed)
        old = plan(depth, intrinsics, params=PlannerParams(**OLD))
        new = plan(depth, intrinsics, params=PlannerParams(**OBLIQUE))
        assert old.status is PlanStatus.FOUND and new.status is PlanStatus.FOUND
        assert new.best.phi == pytest.approx(old.best.phi, abs=1e-9)


def test_contact_check_parameters_are_validated():
    with pytest.raises(PlannerInputError, match="strip_valley"):
        PlannerParams(strip_valley=-0.001)
    with pytest.raises(PlannerInputError, match="strip_valley"):
        PlannerParams(strip_valley=float("nan"))
    with pytest.raises(PlannerTypeError, match="contact_obliquity"):
        PlannerParams(contact_obliquity=1)
