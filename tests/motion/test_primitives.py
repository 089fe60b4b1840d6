"""Motion primitives: geometry of each unit, and the OTG following them."""

import numpy as np
import pytest
from ruckig import Result

from models.specs import GRIPPER, LAYOUT
from systems.motion.excitation import default_excitation, estimation_excitation
from systems.motion.ik import UnreachablePoseError, solve_ik_gripper
from systems.motion.kinematics import fk_gripper, make_pose, pose_error, rot_z
from systems.motion.otg_core import (
    JointTarget,
    MotionLimits,
    OtgPlanner,
    OtgState,
    target_state_fits,
)
from systems.motion.primitives import (
    GripperCommand,
    PrimitiveConfig,
    PrimitiveConfigError,
    _shift,
    advance,
    approach,
    close,
    depart,
    gripper_pose,
    line_path,
    line_start_velocity,
    open_gripper,
    path_line_deviation,
    place,
    place_pose_from_grasp,
    retreat,
    transfer,
)

L = MotionLimits.from_spec()
Q_HOME = np.array([0.0, 0.3, 1.5, 0.0, 1.3, 0.0])
CFG = PrimitiveConfig()
BIN_X, BIN_Y = LAYOUT.bin_center_xy
FEEDER = np.array(LAYOUT.feeder_xyz)


def _follow(planner, q0, primitive):
    """Run the OTG through the primitive's targets (next one when reached); G samples."""
    s = OtgState.hold(q0)
    targets = primitive.targets(0)
    i, p_G = 0, []
    for _ in range(20000):
        s = planner.step(s, targets[i])
        p_G.append(fk_gripper(s.p)[:3, 3])
        i = advance(targets, i, s)
        if i == len(targets):
            return s, np.array(p_G)
    raise AssertionError("primitive did not finish")


@pytest.mark.parametrize("dx, dy, phi", [(0.0, 0.0, 0.0), (0.1, 0.08, 1.2), (-0.1, -0.08, -2.5)])
def test_approach_moves_G_along_camera_axis_only(dx, dy, phi):
    z_surface = LAYOUT.bin_floor_top_z + 0.05
    X_pick = gripper_pose((BIN_X + dx, BIN_Y + dy, z_surface), phi)
    d_a = 0.03
    pre, line = approach(X_pick, d_a, Q_HOME)
    assert pre.gripper is GripperCommand.NONE and len(pre.waypoints) == 1
    assert pose_error(fk_gripper(pre.q_end), pre.waypoints[0].X_WG)[0] < 1e-9
    np.testing.assert_allclose(fk_gripper(pre.q_end)[:3, 3],
                               X_pick[:3, 3] + [0, 0, CFG.pregrasp_height], atol=1e-9)
    s, p_G = _follow(OtgPlanner(L), pre.q_end, line)
    lateral = np.hypot(p_G[:, 0] - X_pick[0, 3], p_G[:, 1] - X_pick[1, 3])
    assert lateral.max() <= CFG.line_tol * 1.05  # camera axis = world -z
    assert np.all(np.diff(p_G[:, 2]) <= 1e-12)  # monotonically down
    X_end = fk_gripper(s.p)
    assert X_end[2, 3] == pytest.approx(z_surface - (d_a - CFG.depth_clearance), abs=1e-9)
    np.testing.assert_allclose(X_end[:3, :3], X_pick[:3, :3], atol=1e-9)


def test_approach_depth_is_capped_by_the_jaw_length():
    X_pick = gripper_pose((BIN_X, BIN_Y, 0.12), 0.3)
    _, line = approach(X_pick, 0.5, Q_HOME)
    assert line.waypoints[-1].X_WG[2, 3] == pytest.approx(0.12 - GRIPPER.jaw_size[2])


def test_depart_and_retreat_go_straight_up():
    X_grasp = gripper_pose((BIN_X, BIN_Y, 0.03), 0.4)
    q = solve_ik_gripper(X_grasp, Q_HOME).q
    for prim, h in ((depart(X_grasp, q), CFG.depart_height),
                    (retreat(X_grasp, q), CFG.retreat_height)):
        assert prim.straight
        s, p_G = _follow(OtgPlanner(L), q, prim)
        assert np.hypot(p_G[:, 0] - BIN_X, p_G[:, 1] - BIN_Y).max() <= CFG.line_tol * 1.05
        assert np.all(np.diff(p_G[:, 2]) >= -1e-12)  # monotonically up
        # both pass their top moving up: reached within one cycle of it
        speed = CFG.depart_speed if prim.name == "depart" else CFG.retreat_speed
        assert 0.03 + h - 1e-9 <= fk_gripper(s.p)[2, 3] <= 0.03 + h + 1.01 * speed * 0.002


def test_transfer_and_place_put_G_at_the_place_pose():
    X_place = gripper_pose(FEEDER + [0, 0, 0.02], LAYOUT.feeder_yaw + 0.2)
    X_grasp = gripper_pose((BIN_X, BIN_Y, 0.15), 0.0)
    q0 = solve_ik_gripper(X_grasp, Q_HOME).q
    for exc in (None, default_excitation(L.v_max, L.a_max, L.j_max), estimation_excitation()):
        tr = transfer(X_place, q0, excitation=exc)
        assert len(tr.waypoints) == 1 and tr.excitation is exc
        assert all(t.excitation is exc for t in tr.targets(5))
        s, _ = _follow(OtgPlanner(L), q0, tr)
        # reached moving down the place line: within one cycle of the pre-place pose
        p_end = fk_gripper(s.p)[:3, 3] - (X_place[:3, 3] + [0, 0, CFG.preplace_height])
        assert np.abs(p_end[:2]).max() < 1e-6
        assert -1.01 * CFG.preplace_speed * 0.002 <= p_end[2] <= 1e-9
        pl = place(X_place, s.p)
        s2, p_G = _follow(OtgPlanner(L), s.p, pl)
        dp, dr = pose_error(fk_gripper(s2.p), X_place)
        assert dp < 1e-9 and dr < 1e-9
        assert np.hypot(p_G[:, 0] - X_place[0, 3], p_G[:, 1] - X_place[1, 3]).max() \
            <= CFG.line_tol * 1.05


def test_gripper_primitives():
    assert close().gripper is GripperCommand.CLOSE and not close().waypoints
    assert open_gripper().gripper is GripperCommand.OPEN and open_gripper().q_end is None


def test_place_pose_from_grasp_composes_to_the_object_target():
    X_WO = make_pose(rot_z(0.4), np.array([0.05, 0.42, 0.05]))
    X_GO = make_pose(rot_z(-0.1), np.array([0.004, -0.002, 0.01]))
    X_WG = place_pose_from_grasp(X_WO, X_GO)
    dp, dr = pose_error(X_WG @ X_GO, X_WO)
    assert dp < 1e-12 and dr < 1e-12


def test_errors():
    X_pick = gripper_pose((BIN_X, BIN_Y, 0.05), 0.0)
    with pytest.raises(PrimitiveConfigError, match="d_a"):
        approach(X_pick, 0.001, Q_HOME)
    with pytest.raises(UnreachablePoseError, match="pre-place"):
        transfer(gripper_pose((1.5, 0.0, 0.1), 0.0), Q_HOME)
    with pytest.raises(PrimitiveConfigError, match="line_tol"):
        PrimitiveConfig(line_tol=0.0)
    with pytest.raises(PrimitiveConfigError, match="depth_clearance"):
        PrimitiveConfig(depth_clearance=-0.01)


def test_advance_waits_for_the_matching_seq():
    planner = OtgPlanner(L)
    q = Q_HOME
    targets = transfer(gripper_pose(FEEDER + [0, 0, 0.02], 0.0), q).targets(7)
    s = OtgState.hold(q)
    assert s.reached and advance(targets, 0, s) == 0  # holding is not this target's end
    s = planner.step(s, targets[0])
    assert advance(targets, 0, s) == 0  # moving
    while not s.reached:
        s = planner.step(s, targets[0])
    assert advance(targets, 0, s) == 1 and advance(targets, 1, s) == 1


def test_transfer_limit_scale_slows_the_transfer_within_the_scaled_limits():
    X_place = gripper_pose(FEEDER + [0, 0, 0.02], LAYOUT.feeder_yaw)
    q0 = solve_ik_gripper(gripper_pose((BIN_X, BIN_Y, 0.15), 0.0), Q_HOME).q
    runs = {}
    for scale in (1.0, 0.7):
        tr = transfer(X_place, q0, cfg=PrimitiveConfig(transfer_limit_scale=scale))
        assert all(t.limit_scale == scale for t in tr.targets(0))
        planner, s, rows = OtgPlanner(L), OtgState.hold(q0), []
        target = tr.targets(0)[0]
        while not (s.reached and s.seq_accepted == target.seq):
            s = planner.step(s, target)
            rows.append(np.r_[s.v, s.a])
        runs[scale] = np.array(rows)
    V = runs[0.7]
    assert np.all(np.abs(V[:, :6]) <= 0.7 * L.v_max * (1 + 1e-6))
    assert np.all(np.abs(V[:, 6:]) <= 0.7 * L.a_max * (1 + 1e-6))
    assert len(runs[1.0]) < len(runs[0.7]) < len(runs[1.0]) / 0.7 * 1.05
    with pytest.raises(PrimitiveConfigError, match="transfer_limit_scale"):
        PrimitiveConfig(transfer_limit_scale=0.0)


def test_a_transfer_scaled_below_its_place_entry_speed_enters_the_place_line_slower():
    """At 0.1 of the limits the place line's entry at preplace_speed is a target state
    ruckig refuses (ErrorInvalidInput: the move would have come faster than the limits):
    the transfer lowers its arrival speed, the place enters the line at that speed."""
    X_place = gripper_pose(FEEDER + [0, 0, 0.02], LAYOUT.feeder_yaw)
    q0 = solve_ik_gripper(gripper_pose((BIN_X, BIN_Y, 0.15), 0.0), Q_HOME).q
    cfg = PrimitiveConfig(transfer_limit_scale=0.1)
    q_pre = transfer(X_place, q0).q_end
    v, a = line_start_velocity(_shift(X_place, CFG.preplace_height), X_place, q_pre,
                               CFG.preplace_speed)
    full = JointTarget.position(q_pre, 0, v, None, False, a, 0.1)
    assert not target_state_fits(L, full)
    assert OtgPlanner(L).plan(np.r_[q0, np.zeros(12)], full)[1] is Result.ErrorInvalidInput
    tr = transfer(X_place, q0, cfg=cfg)
    assert transfer(X_place, q0).speed_end == CFG.preplace_speed
    assert 0.3 * CFG.preplace_speed < tr.speed_end < CFG.preplace_speed
    assert target_state_fits(L, tr.targets(0)[0])
    s, _ = _follow(OtgPlanner(L), q0, tr)
    assert np.all(np.abs(s.v) <= 0.1 * L.v_max * (1 + 1e-6))
    pl = place(X_place, s.p, cfg, tr.speed_end)
    # the place line is entered at the transfer's speed: no jump in the joint velocity
    assert np.abs(pl.waypoints[0].path.state(0.0, pl.waypoints[0].path.speed_start, 0.0)[1]
                  - s.v).max() < 0.05 * np.abs(s.v).max()
    s2, _ = _follow(OtgPlanner(L), s.p, pl)
    dp, dr = pose_error(fk_gripper(s2.p), X_place)
    assert dp < 1e-9 and dr < 1e-9


# A place line's start (bin picking seed 10 of a session-26 variant): J6 0.603 rad from its
# -270 deg limit, just outside ik.WRAP_MARGIN (0.6 rad); the line goes 60 mm straight down and
# takes J6 towards the limit.  (Also the case of test_ik's and test_otg's wrist-flip tests.)
Q_NEAR_WRAP_MARGIN = np.array([1.373725, 0.794702, 1.448331, 0.186702, 1.073697, -4.108683])


def _down(q0, dz):
    X0 = fk_gripper(q0)
    return X0, _shift(X0, -dz)


def test_a_line_path_keeps_the_wrist_on_its_branch_past_the_wrap_margin():
    """Past the margin the wrist-room rule of a target's IK prefers the flipped wrist; a
    line's knots must not take it (the spline would turn J4/J6 by pi within 10 mm)."""
    X0, X1 = _down(Q_NEAR_WRAP_MARGIN, 0.06)
    path = line_path(X0, X1, Q_NEAR_WRAP_MARGIN, CFG, "place", v_start=0.05)
    assert np.max(np.abs(np.diff(path.q, axis=0))) < 0.05  # rad per 10 mm knot interval
    assert path.q[-1][5] < -4.112  # J6 went on into the margin
    # speed along it as any line this far from a singularity (0.0078 m/s with the flip)
    assert path.v_l > 0.3
    assert path_line_deviation(path, X0, X1) < 1e-4


def test_a_line_whose_branch_leaves_the_joint_limits_is_refused():
    """Starting 0.022 rad from J6's limit, the branch followed passes it within 60 mm: the
    line is unreachable (no flip inside the line)."""
    q0 = Q_NEAR_WRAP_MARGIN.copy()
    q0[5] = -4.69
    X0, X1 = _down(q0, 0.06)
    with pytest.raises(UnreachablePoseError, match=r"changes branch .*\(J4 steps"):
        line_path(X0, X1, q0, CFG, "place", v_start=0.05)
