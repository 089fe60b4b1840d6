"""F/T, IMU, encoder Kalman filter and sensor-frame kinematics on small plants."""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, MultibodyPlant
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    RevoluteJoint,
    RotationalInertia,
    SpatialInertia,
)
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import VectorLogSink

from models.specs import FT_SENSOR, IMU, FTSensorSpec
from systems.inertial.data_matrix import data_matrix, phi_from_spatial_inertia
from systems.sensors.encoder_kf import (
    EncoderConfigError,
    EncoderKalman,
    EncoderKalmanFilter,
    EncoderKfParams,
    quantize,
)
from systems.sensors.frame_kinematics import SensorFrameKinematics, frame_kinematics_S
from systems.sensors.ft_sensor import ForceTorqueSensor, FtSensorConfigError, ft_offset
from systems.sensors.imu import add_imu, gyro_sigma, imu_biases

M_LOAD = SpatialInertia.MakeFromCentralInertia(
    1.3, [0.01, -0.02, 0.09], RotationalInertia(0.004, 0.005, 0.003, 0.0002, -0.0001, 0.0003))
X_WS = RigidTransform(RollPitchYaw(0.4, -0.7, 1.1), [0.1, 0.2, 0.5])


def _welded_load(spec=FT_SENSOR, seed=3, T=0.5):
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlantSceneGraph(builder, 0.002)
    body = plant.AddRigidBody("load", M_LOAD)
    weld = plant.WeldFrames(plant.world_frame(), body.body_frame(), X_WS)
    plant.Finalize()
    ft = builder.AddSystem(ForceTorqueSensor(weld.index(), spec, random_seed=seed))
    builder.Connect(plant.get_reaction_forces_output_port(), ft.reaction_forces_input)
    imu = add_imu(builder, plant, body, RigidTransform(), IMU, random_seed=seed)
    logs = {}
    for name, port in (("ft", ft.wrench_output), ("sat", ft.saturated_output),
                       ("gyro", imu.gyro_output), ("accel", imu.accel_output)):
        sink = builder.AddSystem(VectorLogSink(port.size(), 1.0 / 500.0))
        builder.Connect(port, sink.get_input_port())
        logs[name] = sink
    diagram = builder.Build()
    sim = Simulator(diagram)
    sim.AdvanceTo(T)
    ctx = sim.get_context()
    return {k: s.GetLog(s.GetMyContextFromRoot(ctx)).data()[:, 5:] for k, s in logs.items()}


def test_static_ft_reading_is_the_weight_plus_offset_and_noise():
    logs = _welded_load(seed=3)
    g_S = X_WS.rotation().inverse() @ np.array([0.0, 0.0, -9.81])
    phi = phi_from_spatial_inertia(M_LOAD)
    expected = data_matrix(np.zeros(3), g_S, np.zeros(3), np.zeros(3)) @ phi + ft_offset(3)
    y = logs["ft"]
    n = y.shape[1]
    sig = np.array([FT_SENSOR.force_noise_sigma] * 3 + [FT_SENSOR.torque_noise_sigma] * 3)
    assert np.all(np.abs(y.mean(axis=1) - expected) < 5 * sig / np.sqrt(n))
    np.testing.assert_allclose(y.std(axis=1), sig, rtol=0.2)
    assert np.linalg.norm(ft_offset(3)[:3]) <= FT_SENSOR.offset_force_max
    assert not np.any(ft_offset(3) == ft_offset(4))
    assert not logs["sat"].any()


def test_ft_saturates_at_its_range():
    spec = FTSensorSpec(torque_range=(0.05, 0.05, 0.05))
    logs = _welded_load(spec, T=0.05)
    assert np.all(np.abs(logs["ft"][3:]) <= 0.05 + 1e-12)
    assert logs["sat"][3:].any()


def test_static_imu_reads_bias_and_minus_gravity():
    logs = _welded_load(seed=5)
    b_g, b_a = imu_biases(5)
    g_S = X_WS.rotation().inverse() @ np.array([0.0, 0.0, -9.81])
    n = logs["gyro"].shape[1]
    np.testing.assert_allclose(logs["gyro"].mean(axis=1), b_g, atol=5 * gyro_sigma() / n**0.5)
    np.testing.assert_allclose(logs["accel"].mean(axis=1), -g_S + b_a,
                               atol=5 * IMU.accel_noise_sigma / n**0.5)
    assert logs["gyro"].std(axis=1) == pytest.approx(np.full(3, gyro_sigma()), rel=0.2)


def test_encoder_kalman_tracks_a_sinusoid():
    kf = EncoderKalman.make(EncoderKfParams(), 1e-5)
    dt, A, w = 0.002, 0.3, 15.0
    x = np.zeros((4, 1))
    errs = []
    for k in range(1500):
        t = k * dt
        x = kf.step(x, quantize(np.array([A * np.sin(w * t)]), 1e-5))
        if k > 500:
            errs.append([x[1, 0] - A * w * np.cos(w * t), x[2, 0] + A * w * w * np.sin(w * t)])
    rms = np.sqrt(np.mean(np.square(errs), axis=0))
    assert rms[0] < 0.01 * A * w and rms[1] < 0.02 * A * w * w
    assert quantize(np.array([1.23456789e-3]), 1e-5)[0] == pytest.approx(1.23e-3)
    with pytest.raises(EncoderConfigError):
        EncoderKfParams(snap_psd=0.0)
    with pytest.raises(EncoderConfigError, match="n_joints"):
        EncoderKalmanFilter(0)
    with pytest.raises(FtSensorConfigError, match="ft_joint_index"):
        ForceTorqueSensor(-1)


def _chain():
    plant = MultibodyPlant(0.0)
    inst = plant.AddModelInstance("chain")
    prev = plant.world_body()
    for i, (axis, off) in enumerate(((np.array([0, 0, 1.0]), [0, 0, 0.3]),
                                     (np.array([0, 1.0, 0]), [0.2, 0, 0.1]),
                                     (np.array([1.0, 0, 0]), [0.1, 0.05, 0.0]))):
        b = plant.AddRigidBody(f"l{i}", inst, SpatialInertia.SolidBoxWithMass(1, .1, .1, .1))
        F = plant.AddFrame(FixedOffsetFrame(f"F{i}", prev.body_frame(), RigidTransform(off)))
        plant.AddJoint(RevoluteJoint(f"j{i}", F, b.body_frame(), axis))
        prev = b
    S = plant.AddFrame(FixedOffsetFrame("S", prev.body_frame(),
                                        RigidTransform(RollPitchYaw(0.2, 0.1, 0), [0.05, 0, 0.1])))
    plant.Finalize()
    return plant, inst, S


def test_frame_kinematics_against_finite_differences():
    plant, inst, S = _chain()
    ctx = plant.CreateDefaultContext()
    q, v, a = np.array([0.3, -0.5, 0.8]), np.array([1.0, -2.0, 0.5]), np.array([3., 1., -4.])
    a_S, g_S, w_S, al_S = frame_kinematics_S(plant, ctx, S, inst, q, v, a)
    h = 1e-4

    def pose(t):
        plant.SetPositions(ctx, inst, q + v * t + 0.5 * a * t * t)
        return S.CalcPoseInWorld(ctx)

    X0, Xp, Xm = pose(0.0), pose(h), pose(-h)
    R0 = X0.rotation().matrix()
    acc_W = (Xp.translation() - 2 * X0.translation() + Xm.translation()) / h**2
    np.testing.assert_allclose(a_S, R0.T @ acc_W, atol=1e-5)
    Rdot = (Xp.rotation().matrix() - Xm.rotation().matrix()) / (2 * h)
    W = R0.T @ Rdot  # [omega_S]x
    np.testing.assert_allclose(w_S, [W[2, 1], W[0, 2], W[1, 0]], atol=1e-6)

    def omega_W_at(t):  # from the rotation's finite difference along q(t)
        Rd = (pose(t + h).rotation().matrix() - pose(t - h).rotation().matrix()) / (2 * h)
        Wx = Rd @ pose(t).rotation().matrix().T
        return np.array([Wx[2, 1], Wx[0, 2], Wx[1, 0]])

    H = 1e-3
    alpha_W = (omega_W_at(H) - omega_W_at(-H)) / (2 * H)
    np.testing.assert_allclose(al_S, R0.T @ alpha_W, atol=1e-3)
    np.testing.assert_allclose(g_S, R0.T @ [0, 0, -9.81], atol=1e-12)
    sys = SensorFrameKinematics(plant, S, inst)
    c = sys.CreateDefaultContext()
    sys.q_v_a_input.FixValue(c, np.concatenate([q, v, a]))
    np.testing.assert_allclose(sys.kinematics_output.Eval(c)[:3], a_S, atol=1e-12)
