"""A rod tilted in the jaws (issue 7, bin picking): the model fit with the hole's depth.

A rod grasped where it lay on others pivots about the jaws' contact line (x_G) and stays
tilted in the jaws.  With the depth of the hole's centre along z_G (from how far the jaws
went into the hole) the inner grasp's model fit also estimates that tilt; without it the
tilt stays 0 and the level model leaves the hole's position and depth off (campaign
seed 5: a 20 deg tilt, the bore centre placed 14 mm off and the rod misplaced).
"""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix

from models.specs import GRIPPER
from systems.inertial.inner_refine import inner_pose_fit
from systems.inertial.pose import (
    DisambiguationParams,
    GraspGeometry,
    GraspType,
    ObjectModel,
    PoseResult,
    PoseStatus,
    angle_about_approach,
    estimate_grasp_pose,
)
from systems.inertial.reference import rod_mass_properties, rod_solid_points
from systems.supervisor.cell_supervisor import with_estimated_pitch
from tests.inertial.helpers import TIGHT_SIGMA_PHI, X_SG, rod_phi_S

ROD = rod_mass_properties()
SIGMA = TIGHT_SIGMA_PHI


def _tilted(theta, tilt, hole=(0.0001, -0.0008, -0.014)):
    R = RotationMatrix.MakeXRotation(tilt) @ RotationMatrix.MakeZRotation(theta)
    return RigidTransform(R, list(hole))


def _elevation_deg(X):
    x = X.rotation().matrix()[:, 0]
    return float(np.degrees(np.arcsin(x[2])))


def _fit(X_GO, hole_z):
    phi = rod_phi_S(X_SG @ X_GO)
    level = RigidTransform(RotationMatrix.MakeZRotation(0.0), X_GO.translation())
    return inner_pose_fit(level, phi, SIGMA, X_SG.inverse(), ROD.p_OC, ROD.I_C_O / ROD.mass,
                          np.zeros(3), 0.00015, 0.0012, hole_z=hole_z)


@pytest.mark.parametrize("theta", [np.radians(87.0), np.radians(-60.0)])
def test_the_depth_prior_recovers_a_tilted_rod(theta):
    X_GO = _tilted(theta, np.radians(20.0))
    X, sigma, chi2 = _fit(X_GO, hole_z=-0.0145)[0]  # the depth prior 0.5 mm off
    assert abs(_elevation_deg(X) - _elevation_deg(X_GO)) < 1.0
    assert abs(np.degrees(angle_about_approach(X, X_GO))) < 0.3
    np.testing.assert_allclose(X.translation(), X_GO.translation(), atol=1e-3)
    assert chi2 < 2.0 and 0.0 < sigma < np.radians(0.5)


def test_without_the_depth_the_level_fit_misplaces_the_tilted_rod():
    X_GO = _tilted(np.radians(87.0), np.radians(20.0))
    X, _, chi2 = _fit(X_GO, hole_z=None)[0]
    assert abs(_elevation_deg(X)) < 1e-9  # tilt not modelled
    assert np.linalg.norm(X.translation() - X_GO.translation()) > 0.005
    assert chi2 > 100.0  # and the data say so


def test_a_level_rod_stays_level_with_the_depth_prior():
    X_GO = _tilted(np.radians(30.0), 0.0, hole=(0.0, 0.0005, -0.006))
    X, _, _ = _fit(X_GO, hole_z=-0.006)[0]
    assert abs(_elevation_deg(X)) < 0.2
    np.testing.assert_allclose(X.translation(), X_GO.translation(), atol=2e-4)


def test_a_bad_depth_prior_is_named():
    X_GO = _tilted(0.3, 0.1)
    phi = rod_phi_S(X_SG @ X_GO)
    with pytest.raises(ValueError, match="hole_z"):
        inner_pose_fit(X_GO, phi, SIGMA, X_SG.inverse(), ROD.p_OC, ROD.I_C_O / ROD.mass,
                       np.zeros(3), 0.00015, 0.0012, hole_z=float("nan"))


def test_estimate_grasp_pose_uses_the_jaw_insertion_and_the_supervisor_keeps_its_tilt():
    model = ObjectModel.from_inertia(ROD.p_OC, ROD.I_C_O, rod_solid_points(spacing=0.003),
                                     0.003**3, mass=ROD.mass,
                                     hole_centers_O=[(0, 0, 0), (0.110, 0, 0)],
                                     hole_diameters=[0.036, 0.014])
    geo = GraspGeometry(0.036 - 2 * GRIPPER.jaw_size[0], GraspType.INNER)
    params = DisambiguationParams(hole_offset_sigma_y=0.0012, hole_face_offset=0.010)
    X_GO = _tilted(np.radians(87.0), np.radians(15.0), hole=(0.0, -0.0005, -0.012))
    phi = rod_phi_S(X_SG @ X_GO)
    # the jaw tips 22 mm beyond the ring's top face: its centre at z_G = -22 + 10 mm
    res = estimate_grasp_pose(phi, model, geo, X_SG, params=params, Sigma_phi=SIGMA,
                              jaw_insertion=0.022)
    assert res.tilt_fitted and res.status is not PoseStatus.INVALID_INPUT
    assert abs(_elevation_deg(res.X_GO) - 15.0) < 1.0
    np.testing.assert_allclose(res.X_GO.translation(), X_GO.translation(), atol=1e-3)
    np.testing.assert_array_equal(with_estimated_pitch(res, ROD.p_OC),
                                  res.X_GO.GetAsMatrix4())
    # no insertion known (the rig): the level fit as before, no tilt claimed
    res0 = estimate_grasp_pose(phi, model, geo, X_SG, params=params, Sigma_phi=SIGMA)
    assert not res0.tilt_fitted and abs(_elevation_deg(res0.X_GO)) < 1e-9
    assert isinstance(res0, PoseResult)


def test_the_pose_system_takes_the_jaw_insertion_from_its_port():
    from systems.inertial.estimator_system import EstimateStatus
    from systems.inertial.pose_system import InertialPose

    model = ObjectModel.from_inertia(ROD.p_OC, ROD.I_C_O, rod_solid_points(spacing=0.003),
                                     0.003**3, mass=ROD.mass,
                                     hole_centers_O=[(0, 0, 0), (0.110, 0, 0)],
                                     hole_diameters=[0.036, 0.014])
    params = DisambiguationParams(hole_offset_sigma_y=0.0012, hole_face_offset=0.010)
    sys = InertialPose(model, GraspType.INNER, X_SG=X_SG, params=params)
    ctx = sys.CreateDefaultContext()
    X_GO = _tilted(np.radians(80.0), np.radians(12.0), hole=(0.0, 0.0003, -0.009))
    sys.phi_input.FixValue(ctx, rod_phi_S(X_SG @ X_GO))
    sys.Sigma_input.FixValue(ctx, SIGMA.ravel())
    sys.status_input.FixValue(ctx, [float(EstimateStatus.CONSISTENT)])
    sys.jaw_opening_input.FixValue(ctx, [0.036 - 2 * GRIPPER.jaw_size[0]])
    assert not sys.pose_result_output.Eval(ctx).tilt_fitted  # port unconnected: level fit
    sys.jaw_insertion_input.FixValue(ctx, [float("nan")])  # nothing planned: level fit
    assert not sys.pose_result_output.Eval(ctx).tilt_fitted
    sys.jaw_insertion_input.FixValue(ctx, [0.019])
    res = sys.pose_result_output.Eval(ctx)
    assert res.tilt_fitted and abs(_elevation_deg(res.X_GO) - _elevation_deg(X_GO)) < 1.0
