"""RX60 model: generated file is current, kinematics by hand, limits, masses, actuators."""

import numpy as np
import pytest
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import SpatialInertia
from pydrake.systems.analysis import Simulator

from diagrams.robot_plant import (
    ARM_JOINT_NAMES,
    HOLD_KP,
    HOLD_Q,
    GainsError,
    add_robot,
    build_held_still,
    jaw_opening,
    measure_real_time_factor,
    set_arm_pd_gains,
)
from models.gripper.generate import SDF_PATH as GRIPPER_SDF
from models.gripper.generate import gripper_sdf
from models.rx60.generate import SDF_PATH, rx60_sdf
from models.rx60.sdf_xml import shape
from models.specs import FT_SENSOR, GRIPPER, RX60

D1, A2, D3, D4, D6 = RX60.d1, RX60.a2, RX60.d3, RX60.d4, RX60.d6


@pytest.fixture(scope="module")
def robot_plant():
    plant = MultibodyPlant(0.002)
    robot = add_robot(plant, Parser(plant))
    plant.Finalize()
    return plant, robot


def test_committed_sdfs_equal_a_fresh_generation(same_text):
    assert same_text(SDF_PATH.read_text(), rx60_sdf())
    assert same_text(GRIPPER_SDF.read_text(), gripper_sdf())


def test_shape_rejects_unknown_kind():
    with pytest.raises(ValueError, match="shape kind"):
        shape("cone", (1.0, 2.0))


# (q, flange position) computed by hand from the lengths and the axis conventions.
HAND_FK = [
    (np.zeros(6), (0.0, D3, D1 + A2 + D4 + D6)),
    # J2 = +90 deg about +y turns the whole arm onto +x.
    ([0, np.pi / 2, 0, 0, 0, 0], (A2 + D4 + D6, D3, D1)),
    # J1 = +90 deg about +z maps the shoulder offset +y onto -x.
    ([np.pi / 2, 0, 0, 0, 0, 0], (-D3, 0.0, D1 + A2 + D4 + D6)),
    # J3 = +90 deg: forearm and flange along +x from the elbow.
    ([0, 0, np.pi / 2, 0, 0, 0], (D4 + D6, D3, D1 + A2)),
    # J5 = +90 deg: the flange d6 along +x from the wrist centre.
    ([0, 0, 0, 0, np.pi / 2, 0], (D6, D3, D1 + A2 + D4)),
    # J4 = J5 = +90 deg: Rz(90) Ry(90) z = +y.
    ([0, 0, 0, np.pi / 2, np.pi / 2, 0], (0.0, D3 + D6, D1 + A2 + D4)),
    # J2 = -90, J3 = +90: upper arm along -x, forearm up again.
    ([0, -np.pi / 2, np.pi / 2, 0, 0, 0], (-A2, D3, D1 + D4 + D6)),
]


@pytest.mark.parametrize("q, p_expected", HAND_FK)
def test_flange_position_by_hand(robot_plant, q, p_expected):
    plant, robot = robot_plant
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, robot.rx60, np.asarray(q, float))
    p_WF = robot.flange.CalcPoseInWorld(context).translation()
    np.testing.assert_allclose(p_WF, p_expected, atol=1e-9)


def test_tool_frames_are_parallel_and_offset_along_z(robot_plant):
    plant, robot = robot_plant
    context = plant.CreateDefaultContext()
    rng = np.random.default_rng(7)
    q = rng.uniform(RX60.q_lower_array, RX60.q_upper_array)
    plant.SetPositions(context, robot.rx60, q)
    X_WF = robot.flange.CalcPoseInWorld(context)
    X_WS = robot.sensor_frame.CalcPoseInWorld(context)
    X_WG = robot.gripper_frame.CalcPoseInWorld(context)
    R = X_WF.rotation().matrix()
    np.testing.assert_allclose(X_WS.rotation().matrix(), R, atol=1e-12)
    np.testing.assert_allclose(X_WG.rotation().matrix(), R, atol=1e-12)
    np.testing.assert_allclose(X_WS.translation() - X_WF.translation(),
                               FT_SENSOR.thickness * R[:, 2], atol=1e-12)
    np.testing.assert_allclose(X_WG.translation() - X_WS.translation(), R @ GRIPPER.p_SG,
                               atol=1e-12)
    # Flange z is the tool direction: it is the last column of R_WF = Rz Ry Ry Rz Ry Rz.
    c, s = np.cos, np.sin
    q1, q23, q4, q5 = q[0], q[1] + q[2], q[3], q[4]
    z_3 = np.array([c(q1) * s(q23), s(q1) * s(q23), c(q23)])
    x_3 = np.array([c(q1) * c(q23), s(q1) * c(q23), -s(q23)])
    y_3 = np.cross(z_3, x_3)
    z_expected = (c(q4) * s(q5)) * x_3 + (s(q4) * s(q5)) * y_3 + c(q5) * z_3
    np.testing.assert_allclose(R[:, 2], z_expected, atol=1e-12)


def test_joint_limits_and_actuators_from_specs(robot_plant):
    plant, robot = robot_plant
    actuators = [plant.get_joint_actuator(a) for a in plant.GetJointActuatorIndices(robot.rx60)]
    assert len(actuators) == 6
    by_joint = {a.joint().name(): a for a in actuators}
    for i, name in enumerate(ARM_JOINT_NAMES):
        joint = plant.GetJointByName(name, robot.rx60)
        assert joint.position_lower_limits()[0] == pytest.approx(RX60.q_lower[i], abs=1e-12)
        assert joint.position_upper_limits()[0] == pytest.approx(RX60.q_upper[i], abs=1e-12)
        assert joint.velocity_upper_limits()[0] == pytest.approx(RX60.v_max[i], abs=1e-12)
        assert joint.velocity_lower_limits()[0] == pytest.approx(-RX60.v_max[i], abs=1e-12)
        assert 0.0 < joint.default_damping_vector()[0] <= 1.0
        actuator = by_joint[name]
        assert actuator.effort_limit() == pytest.approx(RX60.effort_max[i])
        assert actuator.default_reflected_inertia() == pytest.approx(RX60.armature[i])


def test_link_masses_from_specs_and_inertias_physical(robot_plant):
    plant, robot = robot_plant
    bodies = [plant.get_body(b) for b in plant.GetBodyIndices(robot.rx60)]
    assert sum(b.default_mass() for b in bodies) == pytest.approx(sum(RX60.link_masses))
    for body in bodies:
        M = body.default_spatial_inertia()
        assert M.IsPhysicallyValid()
        moments = np.linalg.eigvalsh(M.CalcRotationalInertia().CopyToFullMatrix3())
        # A link of ~0.1-0.4 m and a few kg: moments between 1e-5 and 1 kg m^2.
        assert np.all(moments > 1e-6) and np.all(moments < 1.0)


def test_held_still_by_plant_pd_and_gripper_closes():
    diagram, plant, robot = build_held_still(with_fixtures=False)
    simulator = Simulator(diagram)
    simulator.AdvanceTo(0.3)
    context = plant.GetMyContextFromRoot(simulator.get_context())
    q = plant.GetPositions(context, robot.rx60)
    # Static PD equilibrium under gravity: kp (q_d - q) + tau_g(q) = 0.
    tau_g = plant.CalcGravityGeneralizedForces(context)[:6]
    np.testing.assert_allclose(q, np.array(HOLD_Q) + tau_g / HOLD_KP, atol=1e-6)
    assert np.max(np.abs(plant.GetVelocities(context, robot.rx60))) < 1e-3
    assert jaw_opening(plant, context, robot) == pytest.approx(GRIPPER.opening_min, abs=1e-4)
    result = measure_real_time_factor(sim_time=0.05, with_fixtures=False)
    assert result["real_time_factor"] > 0 and result["sim_time_s"] == 0.05


@pytest.mark.parametrize("kp, kd", [(np.ones(5), np.ones(6)), (-np.ones(6), np.ones(6))])
def test_pd_gains_errors(kp, kd):
    plant = MultibodyPlant(0.002)
    robot = add_robot(plant, Parser(plant))
    with pytest.raises(GainsError, match="kp and kd"):
        set_arm_pd_gains(plant, robot, kp, kd)


NOMINAL_PAYLOAD = 2.5  # RX60 nominal payload (SPEC section 3) [kg]


def test_effort_limits_hold_the_nominal_payload_with_the_arm_horizontal():
    """Static gravity torques, arm stretched out horizontally (the worst case for J2 and
    J3) with the 2.5 kg nominal payload at G, stay within the effort limits."""
    plant = MultibodyPlant(0.0)
    robot = add_robot(plant, Parser(plant))
    payload = plant.AddRigidBody("payload", plant.AddModelInstance("payload"),
                                 SpatialInertia.SolidSphereWithMass(NOMINAL_PAYLOAD, 0.03))
    plant.WeldFrames(robot.gripper_frame, payload.body_frame())
    plant.Finalize()
    context = plant.CreateDefaultContext()
    worst = np.zeros(6)
    for q2, q5 in [(np.pi / 2, 0.0), (np.pi / 2, -np.pi / 2), (-np.pi / 2, 0.0)]:
        plant.SetPositions(context, robot.rx60, [0.0, q2, 0.0, 0.0, q5, 0.0])
        tau = -plant.CalcGravityGeneralizedForces(context)[:6]
        worst = np.maximum(worst, np.abs(tau))
    # Sanity of the magnitudes: J2 carries everything at up to ~0.8 m.
    reach = RX60.a2 + RX60.d4 + RX60.d6 + FT_SENSOR.thickness + GRIPPER.p_SG[2]
    assert worst[1] > 9.81 * NOMINAL_PAYLOAD * reach  # the payload alone
    assert np.all(worst < np.array(RX60.effort_max)), (worst, RX60.effort_max)
