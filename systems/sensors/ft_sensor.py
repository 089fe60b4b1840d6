"""Wrist force/torque sensor: the F/T weld's reaction wrench as the sensor's reading.

Reading model (per 500 Hz sample k): ``y_k = sat(F_CJc_Jc + offset + sigma n_k)`` with the
wrench ``[f; tau]`` the sensor exerts on the tool, at and in S (the convention of
:mod:`systems.inertial.data_matrix`), a constant per-seed offset within
``offset_force_max`` / ``offset_torque_max``, white noise and saturation at the ranges.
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
        output_ports:
        - wrench_S
        - saturated

    Args:
        ft_joint_index: index of the F/T weld joint in the plant's reaction_forces vector.
        spec: sensor ranges, noise sigmas, offset bounds, rate [Hz].
        random_seed: default of the ``random_seed`` numeric parameter (noise and offset).

    ``reaction_forces`` is the plant's ``get_reaction_forces_output_port()`` (a list of
    SpatialForce, one per joint); ``wrench_S`` = [f; tau] (6) held between samples;
    ``saturated`` (6) is 1 where a channel clipped.
    """

    def __init__(self, ft_joint_index: int, spec: FTSensorSpec = FT_SENSOR,
                 random_seed: int = 0):
        super().__init__()
        if int(ft_joint_index) < 0:
            raise FtSensorConfigError(f"ft_joint_index must be >= 0, got {ft_joint_index}")
        self._j = int(ft_joint_index)
        self._spec = spec
        self._sigma = ft_sigmas(spec)
        self._range = np.concatenate([spec.force_range, spec.torque_range])
        self._offsets: dict[int, np.ndarray] = {}  # seed -> ft_offset (a constant per seed)
        self._seed_param = self.DeclareNumericParameter(BasicVector([float(random_seed)]))
        self.reaction_forces_input = self.DeclareAbstractInputPort(
            "reaction_forces", self._model_value())
        # state: [wrench (6), saturated (6), sample counter (1)]
        self._state = self.DeclareDiscreteState(13)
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
        offset = self._offsets.get(seed)
        if offset is None:
            offset = self._offsets[seed] = ft_offset(seed, self._spec)
        # ft_measurement's arithmetic, without its per-call allocations
        raw = np.concatenate([F.translational(), F.rotational()]) + offset \
            + self._sigma * normal(seed, STREAM_FT, k, 6)
        x = np.empty(13)
        np.clip(raw, -self._range, self._range, out=x[:6])
        x[6:12] = np.abs(raw) > self._range
        x[12] = k + 1
        discrete_state.get_mutable_vector(self._state).SetFromVector(x)
