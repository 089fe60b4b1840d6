"""The pure FK agrees with the robot developer's MultibodyPlant frames (F, S, G)."""

import numpy as np
import pytest
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant

from diagrams.robot_plant import add_robot
from models.specs import RX60
from systems.motion.ik import solve_ik_gripper
from systems.motion.kinematics import fk_flange, fk_gripper, fk_sensor, pose_error
from systems.motion.otg_core import MotionLimits


@pytest.fixture(scope="module")
def plant_and_robot():
    plant = MultibodyPlant(0.002)
    robot = add_robot(plant, Parser(plant))
    plant.Finalize()
    return plant, robot, plant.CreateDefaultContext()


def test_fk_matches_plant_frames_at_random_configurations(plant_and_robot):
    plant, robot, ctx = plant_and_robot
    rng = np.random.default_rng(3)
    frames = [(robot.flange, fk_flange), (robot.sensor_frame, fk_sensor),
              (robot.gripper_frame, fk_gripper)]
    for _ in range(300):
        q = rng.uniform(RX60.q_lower_array, RX60.q_upper_array)
        plant.SetPositions(ctx, robot.rx60, q)
        for frame, fk in frames:
            dp, dr = pose_error(frame.CalcPoseInWorld(ctx).GetAsMatrix4(), fk(q))
            assert dp < 1e-9 and dr < 1e-9, frame.name()


def test_plant_limits_match_spec(plant_and_robot):
    plant, robot, _ = plant_and_robot
    idx = [plant.GetJointByName(n, robot.rx60).position_start() for n in robot.arm_joint_names]
    np.testing.assert_allclose(plant.GetPositionLowerLimits()[idx], RX60.q_lower, atol=1e-12)
    np.testing.assert_allclose(plant.GetPositionUpperLimits()[idx], RX60.q_upper, atol=1e-12)
    np.testing.assert_allclose(plant.GetVelocityUpperLimits()[idx], RX60.v_max, atol=1e-12)


def test_ik_solution_puts_plant_gripper_frame_at_target(plant_and_robot):
    plant, robot, ctx = plant_and_robot
    rng = np.random.default_rng(4)
    for _ in range(20):
        q = rng.uniform(RX60.q_lower_array, RX60.q_upper_array)
        X_WG = fk_gripper(q)
        res = solve_ik_gripper(X_WG, q + 0.3)
        assert res.ok
        plant.SetPositions(ctx, robot.rx60, res.q)
        dp, dr = pose_error(robot.gripper_frame.CalcPoseInWorld(ctx).GetAsMatrix4(), X_WG)
        assert dp < 1e-9 and dr < 1e-9


def test_motion_limits_from_plant_equal_the_spec(plant_and_robot):
    plant, robot, _ = plant_and_robot
    a, b = MotionLimits.from_plant(plant, robot), MotionLimits.from_spec()
    for name in ("q_lower", "q_upper", "v_max", "a_max", "j_max"):
        np.testing.assert_allclose(getattr(a, name), getattr(b, name), atol=1e-12)
