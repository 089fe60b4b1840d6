"""B6: after an inner release in the feeder the jaws leave the bore along their own axis.

A place that levels a rod held tilted in the jaws tilts the gripper (B5's keep_roll: 20-43
deg on the campaign's seeds).  Retreating straight up from there moves the closed jaws'
cross-section in the bore's plane sideways by tan(tilt) per metre of lift: on seed 14
(G tilted 19.6 deg) the right jaw caught the bore's wall and lifted the seated rod 65 mm
out of the feeder (misplaced 70 mm).  The retreat of an inner grasp runs back along -z_G.
"""

import math

import numpy as np
import pytest

from models.fixtures.feeder import X_WO_feeder
from systems.motion.ik import UnreachablePoseError, solve_ik_gripper
from systems.motion.kinematics import fk_gripper
from systems.motion.otg_core import MotionLimits, OtgPlanner, OtgState
from systems.motion.primitives import PrimitiveConfig, advance, retreat
from systems.supervisor.logic import CycleLogic, Targets
from systems.supervisor.state import Phase, SupervisorConfig, SupervisorState

CFG = PrimitiveConfig()


def _tilted_release_pose(tilt_deg: float, about_x: bool = True) -> np.ndarray:
    """G at the feeder's seat, jaws 25 mm deep, z_G tilted from world -z by tilt_deg."""
    X = X_WO_feeder().GetAsMatrix4().copy()
    a = math.radians(tilt_deg)
    c, s = math.cos(a), math.sin(a)
    R_tilt = np.array([[1, 0, 0], [0, c, -s], [0, s, c]]) if about_x else \
        np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    X[:3, :3] = X[:3, :3] @ np.diag([1.0, -1.0, -1.0]) @ R_tilt
    X[2, 3] += 0.005
    return X


def _follow(q0, prim):
    planner = OtgPlanner(MotionLimits.from_spec())
    s = OtgState.hold(q0)
    targets = prim.targets(0)
    i, X = 0, []
    for _ in range(20000):
        s = planner.step(s, targets[i])
        X.append(fk_gripper(s.p))
        i = advance(targets, i, s)
        if i == len(targets):
            return X
    raise AssertionError("primitive did not finish")


def _off_axis(X0: np.ndarray, p: np.ndarray) -> float:
    """Distance of p from the jaw axis (the line through G along z_G) of pose X0 [m]."""
    d = p - X0[:3, 3]
    z = X0[:3, 2]
    return float(np.linalg.norm(d - (d @ z) * z))


@pytest.mark.parametrize("tilt_deg, about_x", [(19.6, True), (-25.5, False), (0.0, True)])
def test_retreat_along_the_tool_keeps_the_jaws_on_their_axis(tilt_deg, about_x):
    X0 = _tilted_release_pose(tilt_deg, about_x)
    q0 = solve_ik_gripper(X0, np.array(SupervisorConfig().home_q)).q
    path = _follow(q0, retreat(X0, q0, CFG, along_tool=True))
    worst = max(_off_axis(X0, X[:3, 3]) for X in path)
    assert worst <= CFG.line_tol * 1.05
    back = path[-1][:3, 3] - X0[:3, 3]
    # reached moving back (retreat_speed): within one 2 ms cycle beyond the end
    assert CFG.retreat_height - 1e-9 <= float(back @ -X0[:3, 2]) \
        <= CFG.retreat_height + 1.01 * CFG.retreat_speed * 0.002
    for X in path:  # the jaws keep their orientation
        np.testing.assert_allclose(X[:3, :3], X0[:3, :3], atol=1e-6)
    # straight up instead, the jaws' line leaves the axis by h sin(tilt)
    up = _follow(q0, retreat(X0, q0, CFG))
    h = up[-1][2, 3] - X0[2, 3]
    assert _off_axis(X0, up[-1][:3, 3]) == pytest.approx(h * abs(math.sin(math.radians(
        tilt_deg))), abs=CFG.line_tol * 1.05)


def test_the_supervisor_retreats_an_inner_release_along_the_tool():
    """CycleLogic (known mode, inner grasp) at the end of the release: its retreat ends on
    the released jaws' axis, ``retreat_height`` back along -z_G."""
    cfg = SupervisorConfig(mode="known")
    logic = CycleLogic(cfg, Targets(X_WO_feeder().GetAsMatrix4(), np.zeros(3)))
    X0 = _tilted_release_pose(19.6)
    q0 = solve_ik_gripper(X0, np.array(cfg.home_q)).q

    class _Inp:
        t = 6.0
        q = q0

    s = logic._on_queue_empty(SupervisorState(phase=Phase.RELEASE), _Inp())
    assert s.phase is Phase.RETREAT
    last = [st for st in s.queue if st.target is not None][-1]
    X1 = fk_gripper(last.target.q)
    assert _off_axis(X0, X1[:3, 3]) < 1e-6
    assert float((X1[:3, 3] - X0[:3, 3]) @ -X0[:3, 2]) == pytest.approx(
        logic.pcfg_lift.retreat_height, abs=1e-6)


@pytest.mark.parametrize("tilt_deg, expected", [(40.0, "vertical"), (60.0, "none")])
def test_an_unreachable_retreat_falls_back_and_is_logged(tilt_deg, expected):
    """A release tilted so far that the line back along -z_G leaves the RX60's joint range
    (session 11, bin-picking seed 23 raised UnreachablePoseError here and lost the trial):
    the supervisor retreats straight up instead, or, where that is unreachable too, not at
    all, and logs which in ``CycleRecord.retreat``."""
    cfg = SupervisorConfig(mode="known")
    logic = CycleLogic(cfg, Targets(X_WO_feeder().GetAsMatrix4(), np.zeros(3)))
    X0 = _tilted_release_pose(tilt_deg)
    q0 = solve_ik_gripper(X0, np.array(cfg.home_q)).q
    with pytest.raises(UnreachablePoseError):
        retreat(X0, q0, logic.pcfg_lift, along_tool=True)

    class _Inp:
        t = 6.0
        q = q0

    s = logic._on_queue_empty(SupervisorState(phase=Phase.RELEASE), _Inp())
    assert s.phase is Phase.RETREAT
    assert s.cycle.retreat == expected
    targets = [st.target for st in s.queue if st.target is not None]
    if expected == "none":
        assert not targets
    else:
        X1 = fk_gripper(targets[-1].q)
        np.testing.assert_allclose(X1[:3, 3] - X0[:3, 3], [0, 0, logic.pcfg_lift.retreat_height],
                                   atol=1e-6)
