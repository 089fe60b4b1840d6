"""Wrist force/torque sensor: the F/T weld's reaction wrench as the sensor's reading.

Reading model (per 500 Hz sample k): ``y_k = sat(F_CJc_Jc + offset + sigma n_k)`` with the
wrench ``[f; tau]`` the sensor exerts on the tool, at and in S (the convention of
:mod:`systems.inertial.data_matrix`), a constant per-seed offset within
``offset_force_max`` / ``offset_torque_max``, white noise and saturation at the ranges.

The frame of the reading (``child_body_index`` given).  A discrete MultibodyPlant reports,
at sample k, the reaction of the step from k-1 to k **expressed in the child frame Jc as
it was at k-1**, the configuration the step was evaluated at; Drake's Gyroscope and
Accelerometer express theirs in the frame at k.  A real sensor pair sampled at one instant
shares one frame.  Left as it is, the wrench is turned against the IMU's vectors by
omega h (0.004 rad at 2 rad/s): the weight alone is then 0.06 N off for the cell's 1.6 kg
tool, a residual the rigid-body model cannot absorb, which biased the cell's grasp angle by
-0.7 deg (session 10, ``benchmarks.grasp_rigidity``).  With ``child_body_index`` the sensor
keeps the child frame's orientation of its previous sample and re-expresses the reaction in
the frame at k, ``R_Jc(k)^T R_Jc(k-1) F``.  This needs one sensor sample per plant step
(``plant_time_step`` equal to the sensor's period, checked).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.systems.framework import BasicVector, LeafSystem

from models.specs import FT_SENSOR, FTSensorSpec
from systems.sensors.noise import STREAM_FT, in_ball, normal


class FtSensorConfigError(ValueError):
    """Bad joint index or spec."""


@dataclass(frozen=True)
class FtReading:
    wrench: np.ndarray  # [f; tau] [N, N m]
    saturated: np.ndarray  # (6,) bool


def ft_offset(seed: int, spec: FTSensorSpec = FT_SENSOR) -> np.ndarray:
    return np.concatenate([in_ball(seed, STREAM_FT, spec.offset_force_max),
                           in_ball(seed, STREAM_FT + 100, spec.offset_torque_max)])


def ft_measurement(wrench_true, offset, noise, spec: FTSensorSpec = FT_SENSOR) -> FtReading:
    """Offset, noise (already scaled, 6-vector) and saturation of a true wrench."""
    rng = np.concatenate([spec.force_range, spec.torque_range])
    raw = np.asarray(wrench_true, dtype=float) + offset + noise
    return FtReading(np.clip(raw, -rng, rng), np.abs(raw) > rng)


def ft_sigmas(spec: FTSensorSpec = FT_SENSOR) -> np.ndarray:
    return np.array([spec.force_noise_sigma] * 3 + [spec.torque_noise_sigma] * 3)


class ForceTorqueSensor(LeafSystem):
    """
    .. pydrake_system::

        name: ForceTorqueSensor
        input_ports:
        - reaction_forces
        - body_poses (only with child_body_index)
        output_ports:
        - wrench_S
        - saturated

    Args:
        ft_joint_index: index of the F/T weld joint in the plant's reaction_forces vector.
        spec: sensor ranges, noise sigmas, offset bounds, rate [Hz].
        random_seed: default of the ``random_seed`` numeric parameter (noise and offset).
        child_body_index: the weld's child body (index into the plant's body poses): with
            it the reading is expressed in the child frame at the current sample (module
            docstring); None keeps the plant's reaction as reported.
        R_BJc: the orientation of the weld's child frame Jc in that body (3x3, default I).
        plant_time_step: the plant's step [s]; must equal the sensor period with
            ``child_body_index``.

    ``reaction_forces`` is the plant's ``get_reaction_forces_output_port()`` (a list of
    SpatialForce, one per joint); ``wrench_S`` = [f; tau] (6) held between samples;
    ``saturated`` (6) is 1 where a channel clipped.
    """

    def __init__(self, ft_joint_index: int, spec: FTSensorSpec = FT_SENSOR,
                 random_seed: int = 0, child_body_index: int | None = None,
                 R_BJc: np.ndarray | None = None, plant_time_step: float | None = None):
        super().__init__()
        if int(ft_joint_index) < 0:
            raise FtSensorConfigError(f"ft_joint_index must be >= 0, got {ft_joint_index}")
        self._child = None
        if child_body_index is not None:
            if int(child_body_index) < 0:
                raise FtSensorConfigError(
                    f"child_body_index must be a body index >= 0, got {child_body_index}")
            period = 1.0 / spec.rate_hz
            if plant_time_step is None or not abs(plant_time_step - period) <= 1e-12:
                raise FtSensorConfigError(
                    "the step-frame correction needs one sensor sample per plant step: "
                    f"plant_time_step must equal the sensor period {period} s, got "
                    f"{plant_time_step!r}")
            R = np.eye(3) if R_BJc is None else np.asarray(R_BJc, dtype=float)
            if R.shape != (3, 3) or not np.allclose(R.T @ R, np.eye(3), atol=1e-9):
                raise FtSensorConfigError("R_BJc must be a 3x3 rotation matrix (Jc in the body)")
            self._child, self._R_BJc = int(child_body_index), R
        self._j = int(ft_joint_index)
        self._spec = spec
        self._sigma = ft_sigmas(spec)
        self._range = np.concatenate([spec.force_range, spec.torque_range])
        self._offsets: dict[int, np.ndarray] = {}  # seed -> ft_offset (a constant per seed)
        self._seed_param = self.DeclareNumericParameter(BasicVector([float(random_seed)]))
        self.reaction_forces_input = self.DeclareAbstractInputPort(
            "reaction_forces", self._model_value())
        if self._child is not None:
            from pydrake.math import RigidTransform

            self.body_poses_input = self.DeclareAbstractInputPort(
                "body_poses", AbstractValue.Make([RigidTransform()]))
        # state: [wrench (6), saturated (6), sample counter (1), R_W_Jc of the last sample
        # (9, row-major; zero before the first)]
        self._state = self.DeclareDiscreteState(22)
        self.DeclarePeriodicDiscreteUpdateEvent(1.0 / spec.rate_hz, 0.0, self._update)
        self.wrench_output = self.DeclareVectorOutputPort(
            "wrench_S", 6, lambda c, o: o.SetFromVector(
                c.get_discrete_state(self._state).value()[:6]))
        self.saturated_output = self.DeclareVectorOutputPort(
            "saturated", 6, lambda c, o: o.SetFromVector(
                c.get_discrete_state(self._state).value()[6:12]))

    @staticmethod
    def _model_value():
        return AbstractValue.Make([SpatialForce()])

    def set_random_seed(self, context, seed: int) -> None:
        """Set this trial's noise / offset seed in ``context``."""
        context.get_mutable_numeric_parameter(self._seed_param).SetAtIndex(0, float(seed))

    def _update(self, context, discrete_state):
        x = context.get_discrete_state(self._state).value()
        k = int(x[12])
        seed = int(context.get_numeric_parameter(self._seed_param).value()[0])
        F = self.reaction_forces_input.Eval(context)[self._j]
        wrench = np.concatenate([F.translational(), F.rotational()])
        R_now = None
        if self._child is not None:
            R_now = self.body_poses_input.Eval(context)[self._child].rotation().matrix() \
                @ self._R_BJc
            R_prev = x[13:22].reshape(3, 3)
            if R_prev.any():  # (the first sample has no previous frame: kept as it is)
                R = R_now.T @ R_prev
                wrench = np.concatenate([R @ wrench[:3], R @ wrench[3:]])
        offset = self._offsets.get(seed)
        if offset is None:
            offset = self._offsets[seed] = ft_offset(seed, self._spec)
        # ft_measurement's arithmetic, without its per-call allocations
        raw = wrench + offset + self._sigma * normal(seed, STREAM_FT, k, 6)
        x = np.zeros(22)
        np.clip(raw, -self._range, self._range, out=x[:6])
        x[6:12] = np.abs(raw) > self._range
        x[12] = k + 1
        if R_now is not None:
            x[13:22] = R_now.ravel()
        discrete_state.get_mutable_vector(self._state).SetFromVector(x)


def add_ft_sensor(builder, plant, weld, spec: FTSensorSpec = FT_SENSOR, random_seed: int = 0,
                  name: str = "ft_sensor") -> ForceTorqueSensor:
    """A ForceTorqueSensor on the F/T ``weld`` of a discrete ``plant``, wired to its reaction
    forces and body poses, reading in the weld's child frame at each sample."""
    ft = builder.AddNamedSystem(name, ForceTorqueSensor(
        weld.index(), spec, random_seed=random_seed,
        child_body_index=int(weld.child_body().index()),
        R_BJc=weld.frame_on_child().GetFixedPoseInBodyFrame().rotation().matrix(),
        plant_time_step=plant.time_step()))
    builder.Connect(plant.get_reaction_forces_output_port(), ft.reaction_forces_input)
    builder.Connect(plant.get_body_poses_output_port(), ft.body_poses_input)
    return ft
