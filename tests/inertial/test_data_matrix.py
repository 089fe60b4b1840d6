"""V(a, g, omega, alpha) phi against Drake's inverse dynamics of a free body."""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import MultibodyForces

from systems.inertial.data_matrix import (
    DataMatrixInputError,
    data_matrix,
    data_matrix_from_proper,
    phi_from_spatial_inertia,
    spatial_inertia_from_phi,
)
from tests.inertial.helpers import random_motion, random_phi, random_rotation


def _drake_wrench(phi, R_WS, a_S, omega_S, alpha_S):
    """The wrench on the body at and in S that Drake's dynamics require."""
    plant = MultibodyPlant(0.0)
    body = plant.AddRigidBody("load", spatial_inertia_from_phi(phi))
    plant.Finalize()
    ctx = plant.CreateDefaultContext()
    plant.SetFreeBodyPose(ctx, body, RigidTransform(RotationMatrix(R_WS), [0.3, -0.2, 0.5]))
    R = R_WS
    v = np.concatenate([R @ omega_S, R @ np.array([0.1, 0.2, -0.3])])
    plant.SetVelocities(ctx, v)
    vdot = np.concatenate([R @ alpha_S, R @ a_S])
    forces = MultibodyForces(plant)
    plant.CalcForceElementsContribution(ctx, forces)
    tau = plant.CalcInverseDynamics(ctx, vdot, forces)
    return np.concatenate([R.T @ tau[3:6], R.T @ tau[0:3]])


def test_matches_drake_inverse_dynamics_for_random_bodies_and_motions():
    rng = np.random.default_rng(1)
    for _ in range(20):
        phi = random_phi(rng)
        R_WS = random_rotation(rng)
        a_S, _, omega_S, alpha_S = random_motion(rng)
        g_S = R_WS.T @ np.array([0.0, 0.0, -9.81])
        expected = _drake_wrench(phi, R_WS, a_S, omega_S, alpha_S)
        got = data_matrix(a_S, g_S, omega_S, alpha_S) @ phi
        np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-9)


def test_static_load_carries_its_weight():
    rng = np.random.default_rng(2)
    phi = random_phi(rng)
    g_S = random_rotation(rng) @ np.array([0.0, 0.0, -9.81])
    w = data_matrix(np.zeros(3), g_S, np.zeros(3), np.zeros(3)) @ phi
    np.testing.assert_allclose(w[:3], -phi[0] * g_S, atol=1e-12)
    np.testing.assert_allclose(w[3:], np.cross(phi[1:4], -g_S), atol=1e-12)


def test_proper_acceleration_form_equals_a_minus_g():
    rng = np.random.default_rng(3)
    a, g, w, al = random_motion(rng)
    np.testing.assert_allclose(data_matrix_from_proper(a - g, w, al), data_matrix(a, g, w, al))


def test_phi_spatial_inertia_round_trip():
    rng = np.random.default_rng(4)
    phi = random_phi(rng)
    np.testing.assert_allclose(phi_from_spatial_inertia(spatial_inertia_from_phi(phi)), phi,
                               rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("bad", [np.zeros(2), np.array([0.0, np.nan, 0.0])])
def test_rejects_bad_vectors(bad):
    with pytest.raises(DataMatrixInputError, match="alpha_S"):
        data_matrix(np.zeros(3), np.zeros(3), np.zeros(3), bad)
