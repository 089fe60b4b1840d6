"""Scaled unscented transform, invariant features and J_KL (Eq. 7) on known answers."""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix

from systems.inertial.reference import rod_f_Q, rod_mass_properties
from systems.inertial.skld import (
    UnscentedArgumentError,
    UnscentedParams,
    feature_distribution,
    inertial_features,
    reference_covariance,
    scaled_unscented_transform,
    symmetric_kl,
)
from tests.inertial.helpers import random_rotation, rod_phi_S


def test_identical_distributions_give_zero():
    f = np.array([0.39, 8e-5, 8.6e-4, 9.2e-4])
    S = reference_covariance(f)
    assert symmetric_kl(f, S, f, S) == pytest.approx(0.0, abs=1e-12)


def test_equal_covariances_give_the_mahalanobis_distance():
    rng = np.random.default_rng(0)
    A = rng.normal(size=(4, 4))
    S = A @ A.T + 4 * np.eye(4)
    d = rng.normal(size=4)
    assert symmetric_kl(d, S, np.zeros(4), S) == pytest.approx(d @ np.linalg.solve(S, d))


def test_scalar_closed_form():
    s1, s2, delta = 0.3, 1.7, 0.9
    expected = 0.5 * (delta**2 * (1 / s1 + 1 / s2) + s1 / s2 + s2 / s1 - 2.0)
    got = symmetric_kl([delta], [[s1]], [0.0], [[s2]])
    assert got == pytest.approx(expected)


def test_scaled_covariance_trace_term():
    S = np.diag([1.0, 2.0, 3.0, 4.0])
    k = 4.0
    assert symmetric_kl(np.zeros(4), k * S, np.zeros(4), S) == \
        pytest.approx(0.5 * 4 * (k + 1 / k - 2))


def test_unscented_transform_is_exact_for_linear_maps():
    rng = np.random.default_rng(1)
    A = rng.normal(size=(3, 5))
    mu = rng.normal(size=5)
    B = rng.normal(size=(5, 5))
    S = B @ B.T
    m, C = scaled_unscented_transform(lambda x: A @ x, mu, S, UnscentedParams(alpha=0.3))
    np.testing.assert_allclose(m, A @ mu, atol=1e-10)
    np.testing.assert_allclose(C, A @ S @ A.T, atol=1e-9)


def test_unscented_mean_of_a_square_is_exact():
    mu, var = 1.3, 0.4
    m, _ = scaled_unscented_transform(lambda x: x**2, np.array([mu]), np.array([[var]]))
    assert m[0] == pytest.approx(mu**2 + var)


def test_features_are_invariant_to_the_grasp_pose():
    rng = np.random.default_rng(2)
    for _ in range(5):
        X_SO = RigidTransform(RotationMatrix(random_rotation(rng)), rng.normal(0.0, 0.1, 3))
        np.testing.assert_allclose(inertial_features(rod_phi_S(X_SO)), rod_f_Q(), rtol=1e-9)


def test_rod_reference_is_about_0p39_kg():
    assert rod_mass_properties().mass == pytest.approx(0.39, abs=0.01)


def test_feature_distribution_shrinks_with_the_covariance():
    phi = rod_phi_S(RigidTransform([0.0, 0.0, 0.15]))
    f_Q = rod_f_Q()
    _, S_big = feature_distribution(phi, np.eye(10) * 1e-8)
    f_small, S_small = feature_distribution(phi, np.eye(10) * 1e-12)
    assert np.trace(S_small) < 1e-3 * np.trace(S_big)
    np.testing.assert_allclose(f_small, f_Q, rtol=1e-4)


def test_typed_errors():
    with pytest.raises(UnscentedArgumentError, match="alpha"):
        UnscentedParams(alpha=0.0)
    with pytest.raises(UnscentedArgumentError, match="cov"):
        scaled_unscented_transform(lambda x: x, np.zeros(2), np.eye(3))
    with pytest.raises(UnscentedArgumentError, match="semi-definite"):
        scaled_unscented_transform(lambda x: x, np.zeros(2), -np.eye(2))


def test_own_references_agree_with_the_parts_and_gripper_models():
    from models.gripper.inertia import gripper_inertial_parameters_S
    from models.parts import PART_LIBRARY
    from systems.inertial.reference import _own_gripper_phi_S, rod_parts

    spec = PART_LIBRARY["piston_rod"]
    mp = rod_mass_properties()
    assert sum(p[0] for p in rod_parts()) == pytest.approx(spec.mass, rel=1e-9)
    np.testing.assert_allclose(mp.p_OC, spec.p_OBcm, atol=1e-9)
    np.testing.assert_allclose(mp.I_C_O, spec.I_BBcm_O, atol=1e-12)
    for opening in (0.005, 0.012, 0.065):
        np.testing.assert_allclose(_own_gripper_phi_S(opening),
                                   gripper_inertial_parameters_S(opening), atol=1e-12)
