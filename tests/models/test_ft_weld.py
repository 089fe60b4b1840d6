"""The F/T weld's reaction force is the static wrench of the tool side, at and in S.

A known test mass is welded to the palm here (this test is about the weld reading, not a
grasp); the robot is held still by exact gravity compensation.
"""

import numpy as np
import pytest
from pydrake.geometry import Sphere
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant
from pydrake.multibody.tree import SpatialInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from diagrams.robot_plant import add_robot, default_plant_config, ft_wrench_S, set_jaw_opening
from models.gripper.inertia import gripper_spatial_inertia_S
from models.specs import FT_SENSOR

TEST_MASS = 0.75  # [kg]
P_SM = np.array([0.012, -0.018, 0.165])  # test mass centre in S [m]
OPENING = 0.03  # [m]
G = 9.81


def static_reading(q: np.ndarray):
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(default_plant_config(), builder)
    robot = add_robot(plant, Parser(plant))
    body = plant.AddRigidBody("test_mass", plant.AddModelInstance("test_mass"),
                              SpatialInertia.SolidSphereWithMass(TEST_MASS, 0.02))
    plant.RegisterVisualGeometry(body, RigidTransform(), Sphere(0.02), "v", [1, 0, 0, 1])
    plant.WeldFrames(robot.sensor_frame, body.body_frame(), RigidTransform(P_SM))
    plant.Finalize()
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    plant.SetPositions(context, robot.rx60, q)
    set_jaw_opening(plant, context, robot, OPENING)
    # Exact gravity compensation of all actuated joints: B u = -tau_g.
    B = plant.MakeActuationMatrix()
    u = np.linalg.lstsq(B, -plant.CalcGravityGeneralizedForces(context), rcond=None)[0]
    plant.get_actuation_input_port().FixValue(context, u)
    simulator.AdvanceTo(0.1)
    assert np.max(np.abs(plant.GetVelocities(context))) < 1e-6  # still
    F = ft_wrench_S(plant, context, robot)
    R_WS = robot.sensor_frame.CalcPoseInWorld(context).rotation()
    return F, R_WS


@pytest.mark.parametrize("q", [
    np.array([0.0, 0.3, 1.2, 0.4, -0.7, 0.9]),
    np.array([0.6, -0.2, 0.8, -1.3, 1.6, -2.0]),
])
def test_weld_reads_tool_weight_and_moment_in_S(q):
    F, R_WS = static_reading(q)
    g_S = R_WS.inverse() @ np.array([0.0, 0.0, -G])
    # Gripper's own part (paper Eq. 4) from the spec function, and the test mass.
    M_grip = gripper_spatial_inertia_S(OPENING)
    m_grip, p_SGcm = M_grip.get_mass(), M_grip.get_com()
    f_expected = -(m_grip + TEST_MASS) * g_S
    tau_expected = -(np.cross(p_SGcm, m_grip * g_S) + np.cross(P_SM, TEST_MASS * g_S))
    np.testing.assert_allclose(F.translational(), f_expected, atol=1e-6)
    np.testing.assert_allclose(F.rotational(), tau_expected, atol=1e-6)
    # After subtracting the gripper: m g and r x m g of the test mass alone.
    f_obj = F.translational() + m_grip * g_S
    tau_obj = F.rotational() + np.cross(p_SGcm, m_grip * g_S)
    assert np.linalg.norm(f_obj) == pytest.approx(TEST_MASS * G, rel=1e-7)
    np.testing.assert_allclose(tau_obj, -np.cross(P_SM, TEST_MASS * g_S), atol=1e-6)


def test_two_orientations_give_different_readings():
    F1, _ = static_reading(np.array([0.0, 0.3, 1.2, 0.4, -0.7, 0.9]))
    F2, _ = static_reading(np.array([0.6, -0.2, 0.8, -1.3, 1.6, -2.0]))
    assert np.linalg.norm(F1.translational() - F2.translational()) > 1.0
    assert np.linalg.norm(F1.translational()) == pytest.approx(
        np.linalg.norm(F2.translational()), rel=1e-7)


def test_weld_child_frame_is_S_and_parent_is_the_sensor_tool_face():
    plant = MultibodyPlant(0.002)
    robot = add_robot(plant, Parser(plant))
    plant.Finalize()
    context = plant.CreateDefaultContext()
    weld = robot.ft_weld
    assert weld.child_body().name() == "palm" and weld.parent_body().name() == "ft_sensor"
    X_JcS = robot.sensor_frame.CalcPose(context, weld.frame_on_child())  # S in Jc
    assert X_JcS.IsExactlyIdentity()
    X_JpF = robot.flange.CalcPose(context, weld.frame_on_parent())  # F in Jp
    np.testing.assert_allclose(X_JpF.translation(), [0, 0, -FT_SENSOR.thickness], atol=1e-15)
