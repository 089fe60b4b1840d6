"""The pieces of ``benchmarks.grasp_rigidity`` that do not need a cell run."""

import math

import numpy as np
import pytest
from pydrake.math import RollPitchYaw

from benchmarks.grasp_rigidity import NoiseFreeEstimate, rigid_body_residual, rotation_angle_deg
from systems.inertial.data_matrix import data_matrix_unchecked, phi_from_parts

PHI = phi_from_parts(0.39, np.array([0.01, -0.02, 0.14]),
                     np.array([[9e-4, 1e-5, 0.0], [1e-5, 8e-4, 2e-5], [0.0, 2e-5, 1e-4]]))


def _motion(k: int):
    """A smooth excitation of the sensor frame: a - g, omega, alpha at sample k (500 Hz)."""
    t = 0.002 * k
    w = np.array([1.5 * math.sin(2 * math.pi * 1.5 * t),
                  1.2 * math.sin(2 * math.pi * 2.0 * t + 2.1),
                  2.0 * math.sin(2 * math.pi * 2.5 * t + 4.2)])
    al = np.array([1.5 * 2 * math.pi * 1.5 * math.cos(2 * math.pi * 1.5 * t),
                   1.2 * 2 * math.pi * 2.0 * math.cos(2 * math.pi * 2.0 * t + 2.1),
                   2.0 * 2 * math.pi * 2.5 * math.cos(2 * math.pi * 2.5 * t + 4.2)])
    amg = np.array([3.0 * math.sin(2 * math.pi * 1.1 * t), 2.0 * math.cos(2 * math.pi * 1.7 * t),
                    9.81 + math.sin(2 * math.pi * 0.9 * t)])
    return amg, w, al


def test_the_rotation_angle_of_a_rotation_matrix():
    R = RollPitchYaw(0.0, 0.0, math.radians(7.0)).ToRotationMatrix().matrix()
    assert rotation_angle_deg(R) == pytest.approx(7.0, abs=1e-9)
    assert rotation_angle_deg(np.eye(3)) == 0.0


def test_a_rigid_load_leaves_no_residual_and_another_load_does():
    amg, w, al = _motion(37)
    y = data_matrix_unchecked(amg, w, al) @ PHI
    np.testing.assert_allclose(rigid_body_residual(y, amg, w, al, PHI), 0.0, atol=1e-12)
    other = PHI.copy()
    other[0] += 0.01  # 10 g more: the force residual is 10 g times |a - g|
    r = rigid_body_residual(y, amg, w, al, other)
    assert np.linalg.norm(r[:3]) == pytest.approx(0.01 * np.linalg.norm(amg), rel=1e-9)


def test_the_noise_free_recursion_recovers_a_rigid_load():
    est = NoiseFreeEstimate()
    for k in range(400):  # 0.8 s, the length of a cell window
        amg, w, al = _motion(k)
        V = data_matrix_unchecked(amg, w, al)
        est.step(V, V @ PHI)
    np.testing.assert_allclose(est.phi[:4], PHI[:4], rtol=0, atol=1e-5)
    np.testing.assert_allclose(est.phi[4:], PHI[4:], rtol=0, atol=2e-6)


def test_a_run_without_windows_summarises_to_none_not_an_error():
    from benchmarks.grasp_rigidity import summarise

    out = summarise([], [])
    assert out["windows"] == 0
    assert out["residual_rms_median"] is None
    assert out["empty_gripper_residual_rms_median"] is None
    assert out["angle_error_deg_phi_hat"] is None
