"""The inner grasp's angle with the hole's placement across the jaws (sigma_hole_y).

With the rod's long axis along the jaw axis the jaw-centring constraint x_G = 0 says
little about the angle (and has no solution once the COM's x error exceeds the hole
distance); the hole's y_G within the grasp's placement tolerance then fixes it."""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix

from models.specs import GRIPPER
from systems.inertial.inner_refine import _geometric_minima, inner_angle_candidates
from systems.inertial.pose import (
    DisambiguationParams,
    GraspGeometry,
    GraspType,
    ObjectModel,
    angle_about_approach,
    estimate_grasp_pose,
)
from systems.inertial.reference import rod_mass_properties, rod_solid_points
from tests.inertial.helpers import rod_phi_S

X_SG = RigidTransform(GRIPPER.p_SG)
ROD = rod_mass_properties()
MODEL = ObjectModel.from_inertia(ROD.p_OC, ROD.I_C_O, rod_solid_points(spacing=0.003),
                                 0.003**3, [(0, 0, 0), (0.110, 0, 0)], [0.036, 0.014])
GEO = GraspGeometry(0.036 - 2 * GRIPPER.jaw_size[0], GraspType.INNER)


def _X_GO(theta, y0=0.0, depth=0.015):
    return RigidTransform(RotationMatrix.MakeZRotation(theta), [0.0, y0, -depth])


def test_geometric_minima_recover_the_angle_of_an_exact_com():
    u = np.array([-ROD.p_OC[0], 0.0, 0.0])  # COM -> hole, in O
    for theta in (0.02, 0.7, 2.0, -3.1):
        p_GC = _X_GO(theta) @ ROD.p_OC
        got = _geometric_minima(p_GC, np.diag([1e-8, 1e-8, 1e-8]), u, 1e-3)
        assert min(abs(np.angle(np.exp(1j * (t - theta)))) for t, _ in got) < 1e-6


@pytest.mark.parametrize("theta", [0.03, np.pi - 0.03])
def test_axis_along_the_jaws_with_a_com_x_error(theta):
    """COM 0.5 mm too far out along the jaw axis: no x-only solution, the prior finds it."""
    X_GO = _X_GO(theta)
    phi = rod_phi_S(X_SG @ X_GO)
    dc = np.array([0.0005 * np.sign(np.cos(theta)), 0.0, 0.0])
    phi[1:4] += phi[0] * (X_SG.rotation().matrix().T @ dc)  # shift the COM in G
    sd = np.array([2e-3] + [1.5e-4] * 3 + [1e-4] * 6)
    Sigma = np.diag(sd**2)
    X0 = estimate_grasp_pose(phi, MODEL, GEO, X_SG).X_GO
    X_GS = X_SG.inverse()
    assert inner_angle_candidates(X0, phi, Sigma, X_GS, MODEL.X_OP.translation(),
                                  (0, 0, 0)) == []
    res = estimate_grasp_pose(phi, MODEL, GEO, X_SG, None,
                              DisambiguationParams(hole_offset_sigma_y=0.001), Sigma)
    assert abs(np.degrees(angle_about_approach(res.X_GO, X_GO))) < 1.5
    assert np.isfinite(res.angle_sigma)


def test_prior_off_keeps_the_jaw_axis_solution():
    """Across the jaws (theta ~ 90 deg) both give the same angle."""
    X_GO = _X_GO(1.5, y0=0.0008)
    phi = rod_phi_S(X_SG @ X_GO)
    Sigma = np.diag(np.array([2e-3] + [1e-4] * 3 + [6e-5] * 6) ** 2)
    a = estimate_grasp_pose(phi, MODEL, GEO, X_SG, None, DisambiguationParams(), Sigma)
    b = estimate_grasp_pose(phi, MODEL, GEO, X_SG, None,
                            DisambiguationParams(hole_offset_sigma_y=0.001), Sigma)
    assert abs(np.degrees(angle_about_approach(a.X_GO, X_GO))) < 0.2
    assert abs(np.degrees(angle_about_approach(b.X_GO, X_GO))) < 0.2
