"""Two root causes of the rig's angle error (issue 5, session 3).

* alpha is taken at the sample (second-order backward difference of the gyroscope), like
  a, omega and the wrench: on noise-free signals the data then fit phi to the noise level
  (with the first-order difference alpha lags half a sample: residual level 9, 1.2 g).
* the inner grasp's model fit (inner_refine.inner_pose_fit) recovers the grasp from
  (phi-hat, Sigma-phi) with the jaw constraints, and on noisy estimates beats the COM and
  principal-axis route.
"""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix

from models.specs import GRIPPER
from systems.inertial.estimators import EstimatorMethod, residual_level
from systems.inertial.inner_refine import inner_pose_fit
from systems.inertial.pose import (
    DisambiguationParams,
    GraspGeometry,
    GraspType,
    ObjectModel,
    PoseArgumentError,
    angle_about_approach,
    estimate_grasp_pose,
)
from systems.inertial.reference import rod_mass_properties, rod_solid_points
from tests.inertial.helpers import rod_phi_S
from tests.inertial.test_systems import PHI_ROD, _run_estimator

X_SG = RigidTransform(GRIPPER.p_SG)
ROD = rod_mass_properties()
HOLES = dict(hole_centers_O=[(0, 0, 0), (0.110, 0, 0)], hole_diameters=[0.036, 0.014])
PTS = rod_solid_points(spacing=0.003)
MODEL_FIT = ObjectModel.from_inertia(ROD.p_OC, ROD.I_C_O, PTS, 0.003**3, mass=ROD.mass,
                                     **HOLES)
MODEL_COM = ObjectModel.from_inertia(ROD.p_OC, ROD.I_C_O, PTS, 0.003**3, **HOLES)
GEO = GraspGeometry(0.036 - 2 * GRIPPER.jaw_size[0], GraspType.INNER)
PARAMS = DisambiguationParams(hole_offset_sigma_y=0.0012)


def _X_GO(theta, hole_xy=(0.0, 0.0), depth=0.012, flip=False):
    R = RotationMatrix.MakeZRotation(theta)
    if flip:
        R = R @ RotationMatrix.MakeXRotation(np.pi)
    return RigidTransform(R, [hole_xy[0], hole_xy[1], -depth])


@pytest.mark.parametrize("method", [EstimatorMethod.RLS, EstimatorMethod.RIV])
def test_noise_free_signals_fit_to_the_noise_level(method):
    est, ctx = _run_estimator(method, T=1.0)
    st = est._st(ctx).est
    assert residual_level(st) == pytest.approx(1.0, abs=0.05)
    phi = est.phi_output.Eval(ctx)
    assert abs(phi[0] - PHI_ROD[0]) < 1e-4 * PHI_ROD[0]  # 0.04 g of 0.39 kg
    np.testing.assert_allclose(phi[1:4], PHI_ROD[1:4], atol=2e-5)
    np.testing.assert_allclose(phi[4:], PHI_ROD[4:], atol=1e-5)


@pytest.mark.parametrize("theta", [0.0, 0.4, np.pi / 2, 2.5, np.pi, -1.2])
@pytest.mark.parametrize("flip", [False, True])
def test_model_fit_recovers_an_exact_grasp(theta, flip):
    X_GO = _X_GO(theta, (0.0001, -0.0008), flip=flip)
    phi = rod_phi_S(X_SG @ X_GO)
    Sigma = np.diag(np.array([1e-3] + [1e-5] * 3 + [1e-6] * 6) ** 2)
    fits = inner_pose_fit(X_GO, phi, Sigma, X_SG.inverse(), ROD.p_OC,
                          ROD.I_C_O / ROD.mass, np.zeros(3), 0.00015, 0.0012)
    X, sigma, chi2 = fits[0]
    assert abs(np.degrees(angle_about_approach(X, X_GO))) < 0.05
    # the priors pull the hole towards the jaws' centre by a fraction of the data's sigma
    np.testing.assert_allclose(X.translation(), X_GO.translation(), atol=5e-5)
    assert 0.0 < sigma < np.radians(0.5) and chi2 < 1.0
    if len(fits) > 1:  # the reflected solution does not explain the data
        assert fits[1][2] > chi2 + 100.0


def _regression_covariance(X_GO, com_sd=0.001):
    """Sigma-phi of least squares on a smooth 0.35 s excitation (the structure of a rig
    estimate: first moments and inertia about S correlated), scaled to a COM sd."""
    from systems.inertial.data_matrix import data_matrix
    from tests.inertial.test_systems import _Signals

    sig = _Signals(0.0)
    w = 1.0 / np.array([0.006] * 3 + [0.0004] * 3) ** 2
    info = sum(data_matrix(*sig._kin(t)).T @ (w[:, None] * data_matrix(*sig._kin(t)))
               for t in np.arange(0.0, 0.35, 0.002))
    S = np.linalg.inv(info)
    return S * (com_sd * ROD.mass) ** 2 / np.max(np.diag(S)[1:3])


def test_model_fit_beats_com_and_principal_axis_on_noisy_estimates():
    rng = np.random.default_rng(3)
    err_fit, err_com = [], []
    for _ in range(12):
        X_GO = _X_GO(rng.uniform(-np.pi, np.pi), (rng.normal(0, 1.5e-4), rng.normal(0, 1.2e-3)),
                     rng.uniform(0.008, 0.016), bool(rng.integers(2)))
        S = _regression_covariance(X_GO)
        phi = rod_phi_S(X_SG @ X_GO) + np.linalg.cholesky(S) @ rng.normal(size=10)
        for model, errs in ((MODEL_FIT, err_fit), (MODEL_COM, err_com)):
            res = estimate_grasp_pose(phi, model, GEO, X_SG, None, PARAMS, S)
            errs.append(abs(np.degrees(angle_about_approach(res.X_GO, X_GO))))
    assert max(err_fit) < 90.0  # never the reflected rod
    assert np.mean(err_fit) < 0.8 * np.mean(err_com), (np.mean(err_fit), np.mean(err_com))


def test_object_model_rejects_a_non_positive_mass():
    with pytest.raises(PoseArgumentError, match="mass"):
        ObjectModel.from_inertia(ROD.p_OC, ROD.I_C_O, PTS, 0.003**3, mass=0.0)
    assert MODEL_COM.I_C_O_unit is None
    np.testing.assert_allclose(MODEL_FIT.I_C_O_unit * ROD.mass, ROD.I_C_O)
