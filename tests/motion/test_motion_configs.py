"""Motion configs load from YAML (yaml_load_typed) and are validated where they are used."""

import numpy as np
import pytest
from pydrake.common.yaml import yaml_load_typed
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant

from diagrams.robot_plant import add_robot
from systems.motion.arm_control import ArmControlConfig, ArmControlConfigError, prepare_arm_pd
from systems.motion.excitation import ExcitationParams
from systems.motion.gripper_driver import (
    GripperDriver,
    GripperDriverConfigError,
    GripperDriverParams,
)
from systems.motion.otg_core import JointTarget, MotionLimits, OtgPlanner, OtgState
from systems.motion.primitives import PrimitiveConfig, PrimitiveConfigError, gripper_pose, place


def test_yaml_round_trip_of_every_config():
    arm = yaml_load_typed(schema=ArmControlConfig, data="kp: [1, 2, 3, 4, 5, 6]\n"
                                                        "tracking: idc")
    assert arm.kp == [1, 2, 3, 4, 5, 6] and arm.tracking == "idc" and arm.kd[0] == 600.0
    assert yaml_load_typed(schema=PrimitiveConfig, data="line_tol: 0.002").line_tol == 0.002
    exc = yaml_load_typed(schema=ExcitationParams, data="amplitude: [0.1, 0.1, 0.1]")
    assert exc.amplitude == [0.1, 0.1, 0.1] and exc.lengthen == 1.2
    assert yaml_load_typed(schema=GripperDriverParams, data="rate_tol: 0.01").rate_tol == 0.01


def test_invalid_yaml_values_are_caught_when_used():
    arm = yaml_load_typed(schema=ArmControlConfig, data="kp: [1, 2]")
    plant = MultibodyPlant(0.002)
    robot = add_robot(plant, Parser(plant))
    with pytest.raises(ArmControlConfigError, match="kp"):
        prepare_arm_pd(plant, robot, arm)
    prim = yaml_load_typed(schema=PrimitiveConfig, data="line_tol: -1.0")
    with pytest.raises(PrimitiveConfigError, match="line_tol"):
        place(gripper_pose((0.05, 0.42, 0.07), 0.0), np.zeros(6), prim)
    drv = yaml_load_typed(schema=GripperDriverParams, data="settle_time: 0.0")
    with pytest.raises(GripperDriverConfigError, match="settle_time"):
        GripperDriver(params=drv)
    exc = yaml_load_typed(schema=ExcitationParams, data="frequency: [1.0, -1.0, 1.0]")
    s = OtgPlanner(MotionLimits.from_spec()).step(
        OtgState.hold(np.zeros(6)), JointTarget.position(np.full(6, 0.1), 0, excitation=exc))
    assert s.last_target_rejected and "frequency" in s.message
