"""The sensor frame's a, g, omega, alpha (all in S) from joint q, v, a via a plant.

Works with any plant: the robot's (the RX60 model instance and its frame S) or a test
chain.  ``a`` is the acceleration of the S origin, ``A_WS = J_WS vdot + Jdot_WS v``.
"""

from __future__ import annotations

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import Frame, JacobianWrtVariable, ModelInstanceIndex
from pydrake.systems.framework import LeafSystem


def frame_kinematics_S(plant: MultibodyPlant, context, frame_S: Frame,
                       instance: ModelInstanceIndex, q, v, vdot):
    """(a_S, g_S, omega_S, alpha_S) for the instance's q, v, vdot (other dofs at rest)."""
    plant.SetPositions(context, instance, q)
    plant.SetVelocities(context, instance, v)
    W = plant.world_frame()
    J = plant.CalcJacobianSpatialVelocity(context, JacobianWrtVariable.kV, frame_S,
                                          np.zeros(3), W, W)
    vd = np.zeros(plant.num_velocities())
    plant.SetVelocitiesInArray(instance, vdot, vd)
    bias = plant.CalcBiasSpatialAcceleration(context, JacobianWrtVariable.kV, frame_S,
                                             np.zeros(3), W, W)
    A = J @ vd + bias.get_coeffs()
    V = J @ plant.GetVelocities(context)
    R_SW = frame_S.CalcPoseInWorld(context).rotation().matrix().T
    g_W = plant.gravity_field().gravity_vector()
    return R_SW @ A[3:], R_SW @ g_W, R_SW @ V[:3], R_SW @ A[:3]


class SensorFrameKinematics(LeafSystem):
    """
    .. pydrake_system::

        name: SensorFrameKinematics
        input_ports:
        - q_v_a
        output_ports:
        - kinematics_S

    Args:
        plant: a finalized plant (only read; the system keeps its own context).
        frame_S: the sensor frame.
        instance: the model instance whose joints ``q_v_a`` describes.

    ``q_v_a`` = [q, v, a] of the instance; ``kinematics_S`` = [a_S, g_S, omega_S, alpha_S]
    (12) in S [m/s^2, m/s^2, rad/s, rad/s^2].
    """

    def __init__(self, plant: MultibodyPlant, frame_S: Frame, instance: ModelInstanceIndex):
        super().__init__()
        self._plant = plant
        self._frame = frame_S
        self._instance = instance
        self._ctx = plant.CreateDefaultContext()
        self._nq = plant.num_positions(instance)
        self._nv = plant.num_velocities(instance)
        self.q_v_a_input = self.DeclareVectorInputPort("q_v_a", self._nq + 2 * self._nv)
        self.kinematics_output = self.DeclareVectorOutputPort("kinematics_S", 12, self._calc)

    def _calc(self, context, output):
        x = self.q_v_a_input.Eval(context)
        nq, nv = self._nq, self._nv
        out = frame_kinematics_S(self._plant, self._ctx, self._frame, self._instance,
                                 x[:nq], x[nq:nq + nv], x[nq + nv:])
        output.SetFromVector(np.concatenate(out))
