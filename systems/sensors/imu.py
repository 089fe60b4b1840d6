"""IMU on the gripper: Drake's Gyroscope and Accelerometer plus noise and constant bias.

``ImuNoise`` samples the ideal signals at 500 Hz: ``omega_meas = omega + b_g + s_g n``,
``accel_meas = (a - g) + b_a + s_a n`` (the accelerometer's proper acceleration), with
``s_g = gyro_noise_density sqrt(rate / 2)`` and per-seed biases within the spec's bounds.
``add_imu`` wires the two Drake sensors to the plant and returns the noisy system.
"""

from __future__ import annotations

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem
from pydrake.systems.sensors import Accelerometer, Gyroscope

from models.specs import IMU, ImuSpec
from systems.sensors.noise import STREAM_ACCEL, STREAM_GYRO, in_ball, normal


def gyro_sigma(spec: ImuSpec = IMU) -> float:
    """Per-sample gyro noise from the datasheet density [rad/s]."""
    return spec.gyro_noise_density * np.sqrt(0.5 * spec.rate_hz)


def imu_biases(seed: int, spec: ImuSpec = IMU) -> tuple[np.ndarray, np.ndarray]:
    return (in_ball(seed, STREAM_GYRO, spec.gyro_bias_max),
            in_ball(seed, STREAM_ACCEL, spec.accel_bias_max))


class ImuNoise(LeafSystem):
    """
    .. pydrake_system::

        name: ImuNoise
        input_ports:
        - angular_velocity
        - proper_acceleration
        output_ports:
        - gyro
        - accel

    Inputs are the ideal Gyroscope / Accelerometer outputs (in the IMU frame) [rad/s],
    [m/s^2]; outputs are sampled at ``spec.rate_hz`` with noise and bias.  The numeric
    parameter ``random_seed`` selects the noise and the biases.
    """

    def __init__(self, spec: ImuSpec = IMU, random_seed: int = 0):
        super().__init__()
        self._spec = spec
        self._sg = gyro_sigma(spec)
        self._seed_param = self.DeclareNumericParameter(BasicVector([float(random_seed)]))
        self.angular_velocity_input = self.DeclareVectorInputPort("angular_velocity", 3)
        self.proper_acceleration_input = self.DeclareVectorInputPort("proper_acceleration", 3)
        self._state = self.DeclareDiscreteState(7)  # gyro (3), accel (3), counter
        self.DeclarePeriodicDiscreteUpdateEvent(1.0 / spec.rate_hz, 0.0, self._update)
        self.gyro_output = self.DeclareVectorOutputPort(
            "gyro", 3, lambda c, o: o.SetFromVector(c.get_discrete_state(self._state).value()[:3]))
        self.accel_output = self.DeclareVectorOutputPort(
            "accel", 3, lambda c, o: o.SetFromVector(
                c.get_discrete_state(self._state).value()[3:6]))

    def set_random_seed(self, context, seed: int) -> None:
        context.get_mutable_numeric_parameter(self._seed_param).SetAtIndex(0, float(seed))

    def _update(self, context, discrete_state):
        k = int(context.get_discrete_state(self._state).value()[6])
        seed = int(context.get_numeric_parameter(self._seed_param).value()[0])
        b_g, b_a = imu_biases(seed, self._spec)
        w = self.angular_velocity_input.Eval(context) + b_g + \
            self._sg * normal(seed, STREAM_GYRO, k, 3)
        a = self.proper_acceleration_input.Eval(context) + b_a + \
            self._spec.accel_noise_sigma * normal(seed, STREAM_ACCEL, k, 3)
        discrete_state.get_mutable_vector(self._state).SetFromVector(
            np.concatenate([w, a, [k + 1]]))


def add_imu(builder: DiagramBuilder, plant: MultibodyPlant, body, X_BI: RigidTransform,
            spec: ImuSpec = IMU, random_seed: int = 0) -> ImuNoise:
    """Gyroscope + Accelerometer (with the plant's gravity) on ``body`` at X_BI, + noise."""
    gyro = builder.AddSystem(Gyroscope(body, X_BI))
    accel = builder.AddSystem(Accelerometer(body, X_BI, plant.gravity_field().gravity_vector()))
    for s in (gyro, accel):
        builder.Connect(plant.get_body_poses_output_port(), s.get_body_poses_input_port())
        builder.Connect(plant.get_body_spatial_velocities_output_port(),
                        s.get_body_velocities_input_port())
    builder.Connect(plant.get_body_spatial_accelerations_output_port(),
                    accel.get_body_accelerations_input_port())
    noise = builder.AddSystem(ImuNoise(spec, random_seed))
    noise.set_name("imu_noise")
    builder.Connect(gyro.get_measurement_output_port(), noise.angular_velocity_input)
    builder.Connect(accel.get_measurement_output_port(), noise.proper_acceleration_input)
    return noise
