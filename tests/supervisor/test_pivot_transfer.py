"""A part held far from its centre of mass (the F/T estimate of the drop shift) is carried
to the drop bin more gently: it pivots in the jaws and slips when the transfer brakes."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from models.specs import LAYOUT
from systems.motion import primitives as prim
from systems.motion.kinematics import fk_gripper
from systems.supervisor.logic import (
    PIVOT_OFFSET,
    PIVOT_TRANSFER_SCALE,
    CycleLogic,
    SupervisorInputs,
    Targets,
)
from systems.supervisor.state import Phase, SupervisorConfig, SupervisorState


def _logic(scale=0.4):
    cfg = SupervisorConfig(mode="unknown", grasp="outer")
    x, y = LAYOUT.drop_bin_center_xy
    targets = Targets(np.eye(4), np.array([x, y, LAYOUT.bin_floor_top_z + cfg.drop_height]))
    return CycleLogic(cfg, targets, primitive_config=prim.PrimitiveConfig(
        transfer_limit_scale=scale))


def _after_depart():
    """q at the top of a depart over the bin (the pick at x = 0.38 m, y = 0)."""
    q_home = np.array(SupervisorConfig().home_q)
    X = prim.gripper_pose([0.38, 0.0, 0.17], 0.0)
    return prim.transfer(X, q_home, None, prim.PrimitiveConfig()).q_end


def _transfer_scales(shift):
    logic = _logic()
    q = _after_depart()
    s = replace(SupervisorState(), phase=Phase.DEPART,
                drop_shift=None if shift is None else np.asarray(shift, dtype=float))
    inp = SupervisorInputs(t=0.0, q=q, otg=None, gripper=None, kinect_seq=0, plan=None,
                           estimate=None, f_S=np.zeros(3), arm_in_view=lambda: False,
                           truth=None)
    steps, s2 = logic._place_steps(s, inp, None)
    scales = {st.target.limit_scale for st in steps
              if st.phase is Phase.TRANSFER and st.target is not None}
    # the drop point still puts the COM over the bin's centre
    X_WG_drop = fk_gripper(steps[-1].target.q)
    expected = logic.targets.p_W_drop[:2] - (np.zeros(2) if shift is None else shift)
    assert X_WG_drop[:2, 3] == pytest.approx(expected, abs=2e-3)
    return scales, s2


@pytest.mark.parametrize("shift, slow", [(None, False), ((0.02, 0.01), False),
                                         ((0.0, -0.06), True), ((0.05, 0.03), True)])
def test_transfer_is_slowed_only_for_a_part_held_far_from_its_com(shift, slow):
    scales, s2 = _transfer_scales(shift)
    assert s2.cycle.destination == "drop_bin"
    expected = 0.4 * PIVOT_TRANSFER_SCALE if slow else 0.4
    assert len(scales) == 1 and scales.pop() == pytest.approx(expected)
    if shift is not None:
        assert bool(np.linalg.norm(shift) > PIVOT_OFFSET) == slow
