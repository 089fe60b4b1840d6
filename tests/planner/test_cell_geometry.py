"""The planner's poses in the cell's geometry: the bin walls (issue 6, task E item 1).

The bin's rim is a thin, partly invalid line in the Kinect image and its inner faces are
seen at a grazing angle; the palm (80 x 60 mm, its diagonal 100 mm) and the open jaws can
reach over it although the grasp centre lies inside the interior.  With the interior given
(``PlannerParams.container``), no accepted pose puts the palm or the jaws below the wall
tops outside the interior, checked here independently from the pose's world transform.
"""

import math

import numpy as np
import pytest

from models.bins import bin_interior_bounds
from models.specs import GRIPPER
from systems.planner import PlannerInputError, PlannerParams, PlanStatus, Verdict, plan
from systems.planner.roi import bin_roi
from systems.planner.synthetic import Box, render
from tests.planner.helpers import Z_FLOOR, bin_walls

LO, HI = bin_interior_bounds()
CONTAINER = (tuple(LO), tuple(HI))


def _scene(intrinsics, x, yaw, height=0.04):
    """A 25 x 50 mm part near the +x wall; the walls' pixels invalid (NaN), as the rim and
    the grazing inner faces often are in the Kinect image."""
    part = Box(x, 0.0, 0.025, 0.05, yaw, Z_FLOOR - height, Z_FLOOR)
    walls = bin_walls()
    depth = render(walls + [part], intrinsics, Z_FLOOR)
    depth[render(walls, intrinsics, Z_FLOOR) < Z_FLOOR - 1e-6] = np.nan
    return depth


def _intrusion(pose, outer=True) -> float:
    """How far [m] a corner of the palm or the open jaws lies outside the interior while
    below the wall tops at the recommended grasp pose (<= 0: none)."""
    g = GRIPPER
    half_open = (g.opening_max if outer else g.opening_min) / 2.0
    jaw_x, jaw_y, jaw_z = g.jaw_size
    rects = [(g.palm_size[0] / 2, g.palm_size[1] / 2, 0.0, -jaw_z)]
    for side in (-1.0, 1.0):
        rects.append((jaw_x / 2, jaw_y / 2, side * (half_open + jaw_x / 2), 0.0))
    worst = -math.inf
    for hx, hy, cx, z in rects:
        for sx in (-1.0, 1.0):
            for sy in (-1.0, 1.0):
                p = pose.X_WG_grasp.multiply(np.array([cx + sx * hx, sy * hy, z]))
                out = max(LO[0] - p[0], p[0] - HI[0], LO[1] - p[1], p[1] - HI[1])
                if p[2] < HI[2]:
                    worst = max(worst, out)
    return worst


def test_no_pose_puts_palm_or_jaws_into_the_bin_walls(intrinsics, X_WC):
    roi = bin_roi(X_WC, intrinsics)
    params = PlannerParams(roi=roi, max_poses=3, container=CONTAINER)
    verdicts, accepted = set(), 0
    for x in (0.08, 0.095, 0.10):
        for yaw in (0.0, math.pi / 4, math.pi / 2):
            result = plan(_scene(intrinsics, x, yaw), intrinsics, X_WC, params=params)
            verdicts |= {h.verdict for h in result.hypotheses}
            for pose in result.poses:
                accepted += 1
                assert _intrusion(pose) <= 1e-4, (x, yaw, pose.as_dict())
    assert Verdict.WALL_COLLISION in verdicts
    assert accepted >= 5  # parts away from the wall, or turned so that the gripper fits


def test_container_limits_the_approach_above_the_wall_tops(intrinsics, X_WC):
    # A 90 mm tall part 45 mm from the +x wall, jaws at 45 deg: the palm's corner overhangs
    # the wall (its diagonal reaches 49.5 mm), the jaws do not.  The approach is cut so that
    # the palm bottom stays palm_clearance above the wall top.
    params = PlannerParams(roi=bin_roi(X_WC, intrinsics), container=CONTAINER)
    height = 0.09
    result = plan(_scene(intrinsics, 0.095, math.pi / 4, height), intrinsics, X_WC,
                  params=params)
    assert result.status is PlanStatus.FOUND
    pose = result.best
    assert abs(math.remainder(pose.phi - math.pi / 4, math.pi)) < math.radians(3)  # across it
    wall_top_depth = Z_FLOOR - (HI[2] - LO[2])
    expected = wall_top_depth - params.palm_clearance - pose.z + GRIPPER.jaw_size[2]
    assert params.epsilon_p < expected < pose.d_a
    assert pose.approach_depth == pytest.approx(expected, abs=1e-6)
    assert _intrusion(pose) <= 1e-4


def test_container_needs_the_camera_pose_and_a_proper_box(intrinsics):
    depth = _scene(intrinsics, 0.0, 0.0)
    result = plan(depth, intrinsics, None, params=PlannerParams(container=CONTAINER))
    assert result.status is PlanStatus.INVALID_INPUT and "X_WC" in result.message
    with pytest.raises(PlannerInputError, match="container"):
        PlannerParams(container=((0.0, 0.0), (1.0, 1.0)))
    with pytest.raises(PlannerInputError, match="hi_W > lo_W"):
        PlannerParams(container=((0.0, 0.0, 0.0), (1.0, -1.0, 1.0)))


def _bore_margin(pose, x, y, r_bore) -> float:
    """Bore radius minus the farthest closed-jaw corner's distance from the bore axis [m]."""
    hx = GRIPPER.opening_min / 2 + GRIPPER.jaw_size[0]
    hy = GRIPPER.jaw_size[1] / 2
    c, s = math.cos(pose.phi), math.sin(pose.phi)
    far = 0.0
    for sx in (-1.0, 1.0):
        for sy in (-1.0, 1.0):
            px = pose.p_CG[0] + c * sx * hx - s * sy * hy
            py = pose.p_CG[1] + s * sx * hx + c * sy * hy
            far = max(far, math.hypot(px - x, py - y))
    return r_bore - far


@pytest.mark.parametrize("x, y", [(0.0, 0.0), (0.10, 0.07), (-0.09, 0.08)])
def test_inner_grasp_centres_the_bore_in_both_axes(intrinsics, x, y):
    # The rod's big end: 36 mm bore, 56 mm ring, 20 mm thick, on the floor.  The closed
    # jaws (29 x 14 mm) clear the bore by only 1.9 mm at their corners, so the centre must
    # be right across the jaw axis too, also off the optical axis (the hole's outline is
    # the rim's edge, at the rim's depth, not the floor's).
    from models.specs import PISTON_ROD
    from systems.planner import GraspMode
    from systems.planner.synthetic import Ring

    r_bore = PISTON_ROD.big_end_bore / 2
    ring = Ring(x, y, PISTON_ROD.big_end_od / 2, r_bore, Z_FLOOR - PISTON_ROD.ring_thickness,
                Z_FLOOR)
    params = PlannerParams(mode=GraspMode.INNER, epsilon_p=GRIPPER.epsilon_p_inner)
    result = plan(render([ring], intrinsics, Z_FLOOR), intrinsics, params=params)
    assert result.status is PlanStatus.FOUND
    pose = result.best
    assert math.hypot(pose.p_CG[0] - x, pose.p_CG[1] - y) < 0.0006
    ideal = r_bore - math.hypot(GRIPPER.opening_min / 2 + GRIPPER.jaw_size[0],
                                GRIPPER.jaw_size[1] / 2)  # 1.9 mm
    assert _bore_margin(pose, x, y, r_bore) > 0.6 * ideal
    # The reported clearance: the jaws' rectangle to the nearest wall pixel.
    assert 0.0 < pose.clearance < ideal + 0.001


def test_inner_grasp_treats_invalid_rim_pixels_as_wall(intrinsics):
    # A 1 px band of invalid pixels along part of the bore's edge (as the Kinect gives at
    # depth jumps): unknown pixels there must not widen the hole (or open the ring).
    from models.specs import PISTON_ROD
    from systems.planner import GraspMode
    from systems.planner.synthetic import Ring, rays

    r_bore = PISTON_ROD.big_end_bore / 2
    top = Z_FLOOR - PISTON_ROD.ring_thickness
    ring = Ring(0.0, 0.0, PISTON_ROD.big_end_od / 2, r_bore, top, Z_FLOOR)
    depth = render([ring], intrinsics, Z_FLOOR)
    a, b = rays(intrinsics)
    r_top = np.hypot(a * top, b * top)
    band = (r_top >= r_bore) & (r_top < r_bore + 1.2 * top / intrinsics.fx) & (b * top > 0.004)
    depth[band] = np.nan
    params = PlannerParams(mode=GraspMode.INNER, epsilon_p=GRIPPER.epsilon_p_inner)
    result = plan(depth, intrinsics, params=params)
    assert result.status is PlanStatus.FOUND
    pose = result.best
    assert math.hypot(pose.p_CG[0], pose.p_CG[1]) < 0.0008
    assert _bore_margin(pose, 0.0, 0.0, r_bore) > 0.0
