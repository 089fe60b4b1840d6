"""Pose hypotheses (Eqs. 5-6) and their disambiguation by gripper geometry and image clues."""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from scipy.spatial import cKDTree

from models.specs import GRIPPER, GripperSpec
from systems.inertial.pose import (
    DisambiguationParams,
    GraspGeometry,
    GraspType,
    ObjectModel,
    PoseArgumentError,
    PoseStatus,
    angle_about_approach,
    cloud_distance,
    estimate_grasp_pose,
    pose_hypotheses,
    principal_frame,
)
from systems.inertial.reference import rod_mass_properties, rod_solid_points
from tests.inertial.helpers import random_rotation, rod_phi_S

X_SG = RigidTransform(GRIPPER.p_SG)
THIN = GripperSpec(jaw_size=(0.004, 0.008, 0.060))  # fits the 14 mm small-end bore
ROD = rod_mass_properties()
MODEL = ObjectModel.from_inertia(ROD.p_OC, ROD.I_C_O, rod_solid_points(spacing=0.002),
                                 point_volume=0.002**3)


def _inner_grasp_X_GO(theta, y0, depth, small_end=False, flip=False):
    """Rod with its bore around the jaws: bore axis along z_G, long axis at theta."""
    R = RotationMatrix.MakeZRotation(theta)
    if flip:
        R = R @ RotationMatrix.MakeXRotation(np.pi)
    p_bore = np.array([0.0, y0, -depth])
    p_O = p_bore - (R @ np.array([0.110, 0.0, 0.0]) if small_end else 0.0)
    return RigidTransform(R, p_O)


def _same_cloud(X_a, X_b, tol=1e-4):
    """Same placement of the solid (up to the rod's own symmetry)."""
    pa = (X_a @ MODEL.points_O.T).T
    pb = (X_b @ MODEL.points_O.T).T
    return cloud_distance(pa, cKDTree(pb)) < tol


def test_one_hypothesis_is_the_true_pose():
    rng = np.random.default_rng(0)
    for _ in range(10):
        X_SO = RigidTransform(RotationMatrix(random_rotation(rng)), rng.normal(0, 0.1, 3))
        hyps = pose_hypotheses(rod_phi_S(X_SO))
        X_SP_true = X_SO @ MODEL.X_OP
        errs = [np.linalg.norm(h.GetAsMatrix4() - X_SP_true.GetAsMatrix4()) for h in hyps]
        assert min(errs) < 1e-8
        # the four differ by 180 deg turns about the principal axes
        assert sorted(errs)[1] > 1.0


def test_principal_frame_is_right_handed_and_sorted():
    phi = rod_phi_S(RigidTransform(RollPitchYaw(0.3, -0.2, 1.0), [0.01, 0.0, 0.15]))
    _, R, ev = principal_frame(phi)
    assert np.linalg.det(R) == pytest.approx(1.0)
    assert ev[0] < ev[1] < ev[2]


@pytest.mark.parametrize("small_end", [False, True])
@pytest.mark.parametrize("flip", [False, True])
def test_inner_grasp_at_either_end_picks_the_true_hypothesis(small_end, flip):
    rng = np.random.default_rng(1 + small_end + 2 * flip)
    bore = 0.014 if small_end else 0.036
    opening = bore - 2 * THIN.jaw_size[0]
    geo = GraspGeometry(opening, GraspType.INNER, THIN)
    for _ in range(6):
        X_GO = _inner_grasp_X_GO(rng.uniform(-np.pi, np.pi), rng.uniform(-0.002, 0.002),
                                 rng.uniform(0.012, 0.030), small_end, flip)
        phi = rod_phi_S(X_SG @ X_GO)
        res = estimate_grasp_pose(phi, MODEL, geo, X_SG)
        assert res.status == PoseStatus.UNIQUE
        assert _same_cloud(res.X_GO, X_GO)
        assert res.confidence > 0.5


def test_inner_grasp_with_the_spec_gripper_in_the_big_bore():
    rng = np.random.default_rng(5)
    opening = 0.036 - 2 * GRIPPER.jaw_size[0]
    geo = GraspGeometry(opening, GraspType.INNER, jaw_contact_width=0.010)
    for _ in range(6):
        X_GO = _inner_grasp_X_GO(rng.uniform(-np.pi, np.pi), 0.0, rng.uniform(0.012, 0.03))
        res = estimate_grasp_pose(rod_phi_S(X_SG @ X_GO), MODEL, geo, X_SG)
        assert res.status == PoseStatus.UNIQUE
        assert abs(angle_about_approach(res.X_GO, X_GO)) < 1e-6


def test_outer_grasp_across_the_shank():
    # jaws closed on the shank (14 mm wide) 25 mm beyond the COM towards the small end
    geo = GraspGeometry(0.014, GraspType.OUTER)
    for theta_sign in (1.0, -1.0):
        R = RotationMatrix.MakeZRotation(theta_sign * np.pi / 2)  # rod axis along +-y_G
        X_GO = RigidTransform(R, -(R @ np.array([0.060, 0.0, 0.0])) + [0, 0, -0.02])
        res = estimate_grasp_pose(rod_phi_S(X_SG @ X_GO), MODEL, geo, X_SG)
        assert res.status == PoseStatus.UNIQUE
        assert _same_cloud(res.X_GO, X_GO)


def test_noisy_estimate_keeps_the_right_hypothesis_and_a_small_angle_error():
    rng = np.random.default_rng(6)
    geo = GraspGeometry(0.036 - 2 * GRIPPER.jaw_size[0], GraspType.INNER,
                        jaw_contact_width=0.010)
    X_GO = _inner_grasp_X_GO(0.8, 0.001, 0.02)
    phi = rod_phi_S(X_SG @ X_GO)
    noisy = phi + rng.normal(size=10) * np.array([1e-3] + [2e-5] * 3 + [2e-6] * 6)
    res = estimate_grasp_pose(noisy, MODEL, geo, X_SG)
    assert res.status == PoseStatus.UNIQUE
    assert abs(np.degrees(angle_about_approach(res.X_GO, X_GO))) < 1.0
    # the snapped pose keeps the bore axis on the approach axis
    assert abs(res.X_GO.rotation().matrix()[2, 2]) == pytest.approx(1.0)


def test_remaining_ambiguity_is_resolved_by_the_image_clue():
    geo = GraspGeometry(0.036 - 2 * GRIPPER.jaw_size[0], GraspType.INNER,
                        jaw_contact_width=0.010)
    X_GO = _inner_grasp_X_GO(0.3, 0.0, 0.02)
    phi = rod_phi_S(X_SG @ X_GO)
    forced = DisambiguationParams(ambiguity_margin=10.0)  # geometry deemed inconclusive
    res = estimate_grasp_pose(phi, MODEL, geo, X_SG, params=forced)
    assert res.status == PoseStatus.AMBIGUOUS and res.confidence <= 0.5
    clue = (X_GO @ MODEL.points_O.T).T[::7, :2]  # object pixels seen around the grasp
    res = estimate_grasp_pose(phi, MODEL, geo, X_SG, clue_points_G=clue, params=forced)
    assert res.status == PoseStatus.RESOLVED_BY_IMAGE
    assert _same_cloud(res.X_GO, X_GO)


def test_invalid_phi_and_bad_arguments():
    geo = GraspGeometry(0.012, GraspType.INNER)
    bad = np.zeros(10)
    assert estimate_grasp_pose(bad, MODEL, geo).status == PoseStatus.INVALID_INPUT
    with pytest.raises(PoseArgumentError, match="opening"):
        GraspGeometry(0.2, GraspType.INNER)
    with pytest.raises(PoseArgumentError, match="points_O"):
        ObjectModel.from_inertia(np.zeros(3), np.eye(3), np.zeros((2, 3)), 1e-9)
    with pytest.raises(PoseArgumentError, match="point_volume"):
        ObjectModel.from_inertia(np.zeros(3), np.eye(3), np.zeros((5, 3)), 0.0)


def test_jaw_constraint_refines_noisy_inner_grasp_angles():
    """COM + jaw centring (inner_refine) beat the noisy principal axes, and never flip."""
    rng = np.random.default_rng(9)
    model = ObjectModel.from_inertia(ROD.p_OC, ROD.I_C_O, rod_solid_points(spacing=0.003),
                                     0.003**3, [(0, 0, 0), (0.110, 0, 0)], [0.036, 0.014])
    geo = GraspGeometry(0.036 - 2 * GRIPPER.jaw_size[0], GraspType.INNER,
                        jaw_contact_width=0.010)
    sd = np.array([3e-3] + [1e-4] * 3 + [6e-5] * 6)  # typical of a 0.5 s estimate
    errs_raw, errs = [], []
    for _ in range(8):
        X_GO = _inner_grasp_X_GO(rng.uniform(-np.pi, np.pi), 0.0, rng.uniform(0.012, 0.02),
                                 flip=bool(rng.integers(2)))
        phi = rod_phi_S(X_SG @ X_GO) + rng.normal(size=10) * sd
        raw = estimate_grasp_pose(phi, model, geo, X_SG)
        res = estimate_grasp_pose(phi, model, geo, X_SG, Sigma_phi=np.diag(sd**2))
        errs_raw.append(abs(np.degrees(angle_about_approach(raw.X_GO, X_GO))))
        errs.append(abs(np.degrees(angle_about_approach(res.X_GO, X_GO))))
        assert np.isfinite(res.angle_sigma)
    assert max(errs) < 90.0  # no flipped rod
    assert np.mean(errs) < np.mean(errs_raw)
    assert np.mean(errs) < 3.0
