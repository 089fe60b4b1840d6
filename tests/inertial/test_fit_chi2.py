"""PoseResult.fit_chi2: the inner grasp's model-fit cost at the chosen pose (the switch's
consistency gate reads it).  An exact estimate fits to ~0; the same estimate with the rod
twice as heavy as the model, or with the bore 5 mm off the jaw axis (a prior 30 sigma
off), does not; an estimate without the model fit has none (NaN)."""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix

from models.specs import GRIPPER
from systems.inertial.pose import (
    DisambiguationParams,
    GraspGeometry,
    GraspType,
    ObjectModel,
    estimate_grasp_pose,
)
from systems.inertial.reference import rod_mass_properties, rod_solid_points
from tests.inertial.helpers import TIGHT_SIGMA_PHI, X_SG, rod_phi_S

ROD = rod_mass_properties()
SIGMA = TIGHT_SIGMA_PHI
GEO = GraspGeometry(0.036 - 2 * GRIPPER.jaw_size[0], GraspType.INNER)
PARAMS = DisambiguationParams(hole_offset_sigma_y=0.0012)


def _model(inertia=True):
    kw = dict(mass=ROD.mass) if inertia else {}
    return ObjectModel.from_inertia(ROD.p_OC, ROD.I_C_O, rod_solid_points(spacing=0.003),
                                    0.003**3, hole_centers_O=[(0, 0, 0), (0.110, 0, 0)],
                                    hole_diameters=[0.036, 0.014], **kw)


def _phi(hole=(0.0, 0.0, -0.012), theta=0.6):
    return rod_phi_S(X_SG @ RigidTransform(RotationMatrix.MakeZRotation(theta), list(hole)))


def test_an_exact_estimate_fits_with_a_small_chi2():
    res = estimate_grasp_pose(_phi(), _model(), GEO, X_SG, params=PARAMS, Sigma_phi=SIGMA)
    assert np.isfinite(res.fit_chi2) and res.fit_chi2 < 1.0


@pytest.mark.parametrize("case", ["bore_off_axis", "wrong_inertia"])
def test_an_estimate_the_model_cannot_explain_has_a_large_chi2(case):
    if case == "bore_off_axis":  # 5 mm along the jaw axis: the prior says 0.15 mm
        phi = _phi(hole=(0.005, 0.0, -0.012))
    else:  # the moments about S of a different part: the inertia terms cannot fit
        phi = _phi()
        phi[4:] *= 1.5
    res = estimate_grasp_pose(phi, _model(), GEO, X_SG, params=PARAMS, Sigma_phi=SIGMA)
    assert res.fit_chi2 > 100.0


def test_no_model_fit_no_chi2():
    res = estimate_grasp_pose(_phi(), _model(inertia=False), GEO, X_SG, params=PARAMS,
                              Sigma_phi=SIGMA)
    assert np.isnan(res.fit_chi2)
    res = estimate_grasp_pose(_phi(), _model(), GEO, X_SG, params=PARAMS)  # no Sigma
    assert np.isnan(res.fit_chi2)
