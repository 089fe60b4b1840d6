"""Joint tracking of the OTG output by the plant's PD actuators + inverse-dynamics feed-forward."""

import numpy as np
import pytest
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from diagrams.robot_plant import add_robot
from models.specs import LAYOUT
from systems.motion.arm_control import (
    ArmControlConfig,
    ArmControlConfigError,
    add_arm_controller,
    prepare_arm_pd,
)
from systems.motion.ik import solve_ik_gripper
from systems.motion.kinematics import fk_gripper
from systems.motion.otg_core import JointTarget
from systems.motion.primitives import gripper_pose
from systems.motion.tracking_rig import build_tracking_rig, init_rig_context, tracking_errors

Q_HOME = np.array([0.0, 0.3, 1.5, 0.0, 1.3, 0.0])
Q_BIN = solve_ik_gripper(gripper_pose((*LAYOUT.bin_center_xy, 0.2), 0.0), Q_HOME).q
Q_FEEDER = solve_ik_gripper(gripper_pose((*LAYOUT.feeder_xyz[:2], 0.15), 0.0), Q_HOME).q


def _transfer(payload_mass, cfg, t_end):
    rig = build_tracking_rig(payload_mass, cfg, Q_BIN)
    ctx = init_rig_context(rig, Q_BIN)
    otg_ctx = rig.arm.otg.GetMyMutableContextFromRoot(ctx)
    rig.arm.target_input.FixValue(otg_ctx, JointTarget.position(Q_FEEDER, 0))
    Simulator(rig.diagram, ctx).AdvanceTo(t_end)
    return rig, ctx


@pytest.mark.parametrize("tracking", ["plant_pd", "idc"])
def test_transfer_with_04kg_part_tracks_within_1_mrad_rms(tracking):
    rig, ctx = _transfer(0.4, ArmControlConfig(tracking=tracking), 1.0)
    assert rig.arm.target_reached.Eval(rig.arm.otg.GetMyContextFromRoot(ctx))[0] == 1.0
    e = tracking_errors(rig, ctx)
    rms = np.sqrt(np.mean(e**2, axis=0))
    assert np.all(rms <= 1e-3), rms
    plant_ctx = rig.plant.GetMyContextFromRoot(ctx)
    q = rig.plant.GetPositions(plant_ctx, rig.robot.rx60)
    np.testing.assert_allclose(q, Q_FEEDER, atol=2e-3)
    # the part is still held by the jaws (friction only), close to G
    p_WB = rig.plant.EvalBodyPoseInWorld(plant_ctx, rig.payload).translation()
    assert np.linalg.norm(p_WB - fk_gripper(q)[:3, 3]) < 0.03


def test_inverse_dynamics_feedforward_beats_pd_alone():
    errs = {}
    for ff in ("inverse_dynamics", "none"):
        rig, ctx = _transfer(0.0, ArmControlConfig(feedforward=ff), 0.5)
        errs[ff] = np.sqrt(np.mean(tracking_errors(rig, ctx) ** 2, axis=0))
    assert errs["inverse_dynamics"].max() < 0.5 * errs["none"].max()


def test_config_and_wiring_errors():
    with pytest.raises(ArmControlConfigError, match="kp"):
        ArmControlConfig(kp=(1.0, 2.0))
    with pytest.raises(ArmControlConfigError, match="feedforward"):
        ArmControlConfig(feedforward="magic")
    with pytest.raises(ArmControlConfigError, match="tracking"):
        ArmControlConfig(tracking="telepathy")
    plant = MultibodyPlant(0.002)
    robot = add_robot(plant, Parser(plant))
    with pytest.raises(ArmControlConfigError, match="finalized"):
        add_arm_controller(DiagramBuilder(), plant, robot)
    plant.Finalize()
    with pytest.raises(ArmControlConfigError, match="before plant.Finalize"):
        prepare_arm_pd(plant, robot)
    with pytest.raises(ArmControlConfigError, match="PD gains"):
        add_arm_controller(DiagramBuilder(), plant, robot)


def test_repeated_trial_of_the_whole_rig_reproduces_exactly():
    rig = build_tracking_rig(0.4, ArmControlConfig(), Q_BIN)
    logs = []
    for _ in range(2):
        ctx = init_rig_context(rig, Q_BIN)
        otg_ctx = rig.arm.otg.GetMyMutableContextFromRoot(ctx)
        rig.arm.target_input.FixValue(otg_ctx, JointTarget.position(Q_FEEDER, 0))
        sim = Simulator(rig.diagram, ctx)
        sim.AdvanceTo(0.1)
        rig.arm.target_input.FixValue(otg_ctx, JointTarget.position(Q_HOME, 1))  # a switch
        sim.AdvanceTo(0.3)
        logs.append((rig.arm_log.FindLog(ctx).data().copy(),
                     rig.otg_log.FindLog(ctx).data().copy()))
    np.testing.assert_array_equal(logs[0][0], logs[1][0])
    np.testing.assert_array_equal(logs[0][1], logs[1][1])
