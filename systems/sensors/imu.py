"""IMU on the gripper: Drake's Gyroscope and Accelerometer plus noise and constant bias.

``ImuNoise`` samples the ideal signals at 500 Hz: ``omega_meas = omega + b_g + s_g n``,
``accel_meas = (a - g) + b_a + s_a n`` (the accelerometer's proper acceleration), with
``s_g = gyro_noise_density sqrt(rate / 2)`` and per-seed biases within the spec's bounds.
``add_imu`` wires the two Drake sensors to the plant and returns the noisy system.

The frame of a sample (``step_start_frame``).  A discrete MultibodyPlant's step k-1 -> k is
evaluated at the configuration of k-1: the F/T weld's reaction it reports at k is the
step's wrench in the child frame as it was at k-1, while Drake's Gyroscope and
Accelerometer express the step's velocity and acceleration in the frame at k.  On a load
spinning at omega that turns the IMU's vectors against the wrench by omega h (0.004 rad at
2 rad/s): the rigid-body model then misses the weight by about m |g| |omega| h (0.06 N for
the cell's 1.6 kg tool), a systematic residual larger than the filtered F/T noise.  With
``step_start_frame`` the IMU re-expresses its vectors in the frame of its previous sample,
one plant step back, so that both sensors describe one step in one frame (residual on a
spinning load: 0.002 N, 4e-5 N m instead of 0.09 N, 0.004 N m; ``tests/sensors/
test_imu_frame.py``).  This needs one IMU sample per plant step (checked).
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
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


class ImuConfigError(ValueError):
    """A bad body index, IMU orientation or plant step for the step-start frame."""


class ImuNoise(LeafSystem):
    """
    .. pydrake_system::

        name: ImuNoise
        input_ports:
        - angular_velocity
        - proper_acceleration
        - body_poses (only with body_index)
        output_ports:
        - gyro
        - accel

    Inputs are the ideal Gyroscope / Accelerometer outputs (in the IMU frame) [rad/s],
    [m/s^2]; outputs are sampled at ``spec.rate_hz`` with noise and bias.  The numeric
    parameter ``random_seed`` selects the noise and the biases.  With ``body_index`` (the
    IMU's body in the plant's body poses), ``R_BI`` (the IMU frame's orientation in that
    body) and ``plant_time_step`` (equal to the IMU period) the vectors are re-expressed in
    the frame of the previous sample: the frame the plant's step was evaluated at (module
    docstring).
    """

    def __init__(self, spec: ImuSpec = IMU, random_seed: int = 0,
                 body_index: int | None = None, R_BI: np.ndarray | None = None,
                 plant_time_step: float | None = None):
        super().__init__()
        self._body = None
        if body_index is not None:
            if int(body_index) < 0:
                raise ImuConfigError(f"body_index must be a body index >= 0, got {body_index}")
            period = 1.0 / spec.rate_hz
            if plant_time_step is None or not abs(plant_time_step - period) <= 1e-12:
                raise ImuConfigError(
                    "the step-start frame needs one IMU sample per plant step: "
                    f"plant_time_step must equal the IMU period {period} s, got "
                    f"{plant_time_step!r}")
            R = np.eye(3) if R_BI is None else np.asarray(R_BI, dtype=float)
            if R.shape != (3, 3) or not np.allclose(R.T @ R, np.eye(3), atol=1e-9):
                raise ImuConfigError("R_BI must be a 3x3 rotation matrix (the IMU in the body)")
            # (None: the IMU frame is the body's, as in the cell: no product per sample)
            self._body = int(body_index)
            self._R_BI = None if np.array_equal(R, np.eye(3)) else R
        self._spec = spec
        self._sg = gyro_sigma(spec)
        self._seed_param = self.DeclareNumericParameter(BasicVector([float(random_seed)]))
        self.angular_velocity_input = self.DeclareVectorInputPort("angular_velocity", 3)
        self.proper_acceleration_input = self.DeclareVectorInputPort("proper_acceleration", 3)
        if self._body is not None:
            self.body_poses_input = self.DeclareAbstractInputPort(
                "body_poses", AbstractValue.Make([RigidTransform()]))
        # gyro (3), accel (3), counter, R_WI of the last sample (9, row-major; zero before
        # the first)
        self._state = self.DeclareDiscreteState(16)
        self.DeclarePeriodicDiscreteUpdateEvent(1.0 / spec.rate_hz, 0.0, self._update)
        self.gyro_output = self.DeclareVectorOutputPort(
            "gyro", 3, lambda c, o: o.SetFromVector(c.get_discrete_state(self._state).value()[:3]))
        self.accel_output = self.DeclareVectorOutputPort(
            "accel", 3, lambda c, o: o.SetFromVector(
                c.get_discrete_state(self._state).value()[3:6]))

    def set_random_seed(self, context, seed: int) -> None:
        context.get_mutable_numeric_parameter(self._seed_param).SetAtIndex(0, float(seed))

    def _update(self, context, discrete_state):
        x = context.get_discrete_state(self._state).value()
        k = int(x[6])
        seed = int(context.get_numeric_parameter(self._seed_param).value()[0])
        b_g, b_a = imu_biases(seed, self._spec)
        w = self.angular_velocity_input.Eval(context)
        a = self.proper_acceleration_input.Eval(context)
        R_now = None
        if self._body is not None:
            R_now = self.body_poses_input.Eval(context)[self._body].rotation().matrix()
            if self._R_BI is not None:
                R_now = R_now @ self._R_BI
            R_prev = x[7:16].reshape(3, 3)
            if R_prev.any():  # (the first sample has no previous frame: kept as it is)
                R = R_prev.T @ R_now  # components in the frame at k -> at k-1
                w, a = R @ w, R @ a
        out = np.zeros(16)
        out[0:3] = w + b_g + self._sg * normal(seed, STREAM_GYRO, k, 3)
        out[3:6] = a + b_a + self._spec.accel_noise_sigma * normal(seed, STREAM_ACCEL, k, 3)
        out[6] = k + 1
        if R_now is not None:
            out[7:16] = R_now.ravel()
        discrete_state.get_mutable_vector(self._state).SetFromVector(out)


def add_imu(builder: DiagramBuilder, plant: MultibodyPlant, body, X_BI: RigidTransform,
            spec: ImuSpec = IMU, random_seed: int = 0,
            step_start_frame: bool = False, name: str = "imu_noise") -> ImuNoise:
    """Gyroscope + Accelerometer (with the plant's gravity) on ``body`` at X_BI, + noise;
    with ``step_start_frame`` in the frame of the plant step's start (module docstring)."""
    gyro = builder.AddSystem(Gyroscope(body, X_BI))
    accel = builder.AddSystem(Accelerometer(body, X_BI, plant.gravity_field().gravity_vector()))
    for s in (gyro, accel):
        builder.Connect(plant.get_body_poses_output_port(), s.get_body_poses_input_port())
        builder.Connect(plant.get_body_spatial_velocities_output_port(),
                        s.get_body_velocities_input_port())
    builder.Connect(plant.get_body_spatial_accelerations_output_port(),
                    accel.get_body_accelerations_input_port())
    if step_start_frame:
        noise = builder.AddSystem(ImuNoise(spec, random_seed, body_index=int(body.index()),
                                           R_BI=X_BI.rotation().matrix(),
                                           plant_time_step=plant.time_step()))
        builder.Connect(plant.get_body_poses_output_port(), noise.body_poses_input)
    else:
        noise = builder.AddSystem(ImuNoise(spec, random_seed))
    noise.set_name(name)
    builder.Connect(gyro.get_measurement_output_port(), noise.angular_velocity_input)
    builder.Connect(accel.get_measurement_output_port(), noise.proper_acceleration_input)
    return noise
