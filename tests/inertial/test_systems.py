"""The LeafSystems: InertialParameterEstimator, SkldSwitch, InertialPose."""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem

from models.specs import GRIPPER
from systems.inertial.consistency import EstimateStatus
from systems.inertial.data_matrix import data_matrix
from systems.inertial.estimator_system import (
    EstimatorConfig,
    EstimatorConfigError,
    EstimatorMode,
    InertialParameterEstimator,
)
from systems.inertial.estimators import EstimatorMethod
from systems.inertial.pose import GraspType, ObjectModel, PoseStatus, angle_about_approach
from systems.inertial.pose_system import InertialPose
from systems.inertial.reference import rod_f_Q, rod_mass_properties, rod_solid_points
from systems.inertial.skld import reference_covariance
from systems.inertial.skld_system import SkldConfig, SkldConfigError, SkldSwitch
from tests.inertial.helpers import rod_phi_S

X_SG = RigidTransform(GRIPPER.p_SG)
X_GO = RigidTransform(RotationMatrix.MakeZRotation(0.9), [0.0, 0.0005, -0.008])
PHI_ROD = rod_phi_S(X_SG @ X_GO)
PHI_GRIPPER = np.array([1.0, 0.0, 0.0, 0.05, 4e-3, 0.0, 0.0, 4e-3, 0.0, 1e-3])
OFFSET = np.array([0.8, -0.5, 1.2, 0.03, -0.02, 0.01])


class _Signals(LeafSystem):
    """Noise-free sensor signals of a body (gripper + rod) moving with a known motion."""

    def __init__(self, t_excite: float, excite: bool = True):
        super().__init__()
        self._t0, self._excite = t_excite, excite
        self.DeclareVectorOutputPort("wrench", 6, lambda c, o: o.SetFromVector(
            data_matrix(*self._kin(c.get_time())) @ self._load(c.get_time()) + OFFSET))
        self.DeclareVectorOutputPort("gyro", 3, lambda c, o: o.SetFromVector(
            self._kin(c.get_time())[2]))
        self.DeclareVectorOutputPort("accel", 3, lambda c, o: o.SetFromVector(
            self._kin(c.get_time())[0] - self._kin(c.get_time())[1]))
        self.DeclareVectorOutputPort("kin", 12, lambda c, o: o.SetFromVector(
            np.concatenate(self._kin(c.get_time()))))
        self.DeclareVectorOutputPort("mode", 1, lambda c, o: o.SetFromVector(
            [EstimatorMode.CALIBRATE if c.get_time() < self._t0 else EstimatorMode.ESTIMATE]))
        self.DeclareVectorOutputPort("opening", 1, lambda c, o: o.SetFromVector([0.012]))

    def _load(self, t):
        """The gripper alone while calibrating; the part loads it at t_excite."""
        return PHI_GRIPPER + (PHI_ROD if t >= self._t0 else 0.0)

    def _kin(self, t):
        s = max(0.0, t - self._t0) if self._excite else 0.0
        f = np.array([9.0, 11.0, 14.0])
        A = np.array([0.3, 0.25, 0.3])
        w = A * f * np.cos(f * s) - A * f  # starts at rest
        al = -A * f * f * np.sin(f * s)
        ang = 0.5 * np.sin(3.0 * s)
        g = 9.81 * np.array([np.sin(ang), 0.2 * np.sin(2.0 * s), -np.cos(ang)])
        a = np.array([2.0 * np.sin(5.0 * s), -1.5 * np.sin(6.0 * s), np.sin(7.0 * s)])
        return a, g, w, al


def _run_estimator(method, T=2.0, excite=True, **config):
    builder = DiagramBuilder()
    sig = builder.AddSystem(_Signals(0.1, excite))
    est = builder.AddSystem(InertialParameterEstimator(EstimatorConfig(method=method, **config),
                                                       gripper_phi=lambda o: PHI_GRIPPER))
    for i, port in enumerate((est.wrench_input, est.gyro_input, est.accel_input,
                              est.kinematics_input, est.mode_input, est.jaw_opening_input)):
        builder.Connect(sig.get_output_port(i), port)
    diagram = builder.Build()
    sim = Simulator(diagram)
    sim.AdvanceTo(T)
    return est, est.GetMyContextFromRoot(sim.get_context())


@pytest.mark.parametrize("method", [EstimatorMethod.RIV, EstimatorMethod.RLS])
def test_estimator_calibrates_offsets_subtracts_the_gripper_and_converges(method):
    est, ctx = _run_estimator(method)
    np.testing.assert_allclose(est.offsets(ctx)[:6], OFFSET, atol=1e-9)
    phi = est.phi_output.Eval(ctx)
    # alpha comes from differencing the gyroscope: a small, known discretisation error
    np.testing.assert_allclose(phi[:4], PHI_ROD[:4], rtol=0.02, atol=2e-4)
    np.testing.assert_allclose(phi[4:], PHI_ROD[4:], rtol=0.03, atol=5e-5)
    assert EstimateStatus(int(est.status_output.Eval(ctx)[0])) == EstimateStatus.CONSISTENT
    assert est.n_samples_output.Eval(ctx)[0] == pytest.approx(950, abs=2)


def test_estimator_without_excitation_is_unobservable():
    est, ctx = _run_estimator(EstimatorMethod.RIV, T=1.0, excite=False)
    assert EstimateStatus(int(est.status_output.Eval(ctx)[0])) == EstimateStatus.UNOBSERVABLE


def test_alpha_from_the_second_order_difference_fits_sampled_continuous_motion_better():
    """The signals are a continuous motion sampled at 500 Hz: the second-order backward
    difference of the gyroscope is alpha at the sample to O(dt^2), the first-order one is
    alpha half a sample earlier (O(dt) times the jerk), so the inertia comes out closer."""
    errors = {}
    for kind in ("second", "first"):
        est, ctx = _run_estimator(EstimatorMethod.RIV, alpha_difference=kind)
        errors[kind] = np.abs(est.phi_output.Eval(ctx)[4:] - PHI_ROD[4:]).max()
    assert errors["second"] < 0.5 * errors["first"], errors


def test_estimator_config_errors():
    with pytest.raises(EstimatorConfigError, match="alpha_difference"):
        EstimatorConfig(alpha_difference="central")
    with pytest.raises(EstimatorConfigError, match="rate_hz"):
        EstimatorConfig(rate_hz=0.0)
    with pytest.raises(EstimatorConfigError, match="P0_diag"):
        EstimatorConfig(P0_diag=(1.0,) * 9)


def _skld_context(sigma_scale, status=EstimateStatus.CONSISTENT, f_Q=None):
    sw = SkldSwitch(SkldConfig(), f_Q=f_Q)
    ctx = sw.CreateDefaultContext()
    sw.phi_input.FixValue(ctx, PHI_ROD)
    sw.Sigma_input.FixValue(ctx, (np.eye(10) * sigma_scale).ravel())
    sw.status_input.FixValue(ctx, [float(status)])
    return sw, ctx


def test_skld_switch_latches_when_the_estimate_matches_the_reference():
    # an exact estimate whose feature spread is about the reference's: J_KL small
    sw = SkldSwitch()
    ctx = sw.CreateDefaultContext()
    sw.phi_input.FixValue(ctx, PHI_ROD)
    Sigma = np.diag([0.0078**2] + [1e-6**2] * 3 + [7e-5**2] * 6)
    J, f_o, S_o = sw.evaluate(PHI_ROD, Sigma)
    assert J < SkldConfig().threshold
    np.testing.assert_allclose(f_o, rod_f_Q(), rtol=0.01, atol=2e-4)  # UT mean shift
    S_Q = reference_covariance(rod_f_Q(), 0.02, 0.02, 1e-4)
    assert np.all(np.sqrt(np.diag(S_o)) < 3 * np.sqrt(np.diag(S_Q)))
    sw.Sigma_input.FixValue(ctx, Sigma.ravel())
    sw.status_input.FixValue(ctx, [float(EstimateStatus.CONSISTENT)])
    sim = Simulator(sw, ctx)
    sim.AdvanceTo(0.01)
    assert sw.switch_output.Eval(ctx)[0] == 1.0
    assert sw.switch_time_output.Eval(ctx)[0] == pytest.approx(0.0)
    assert sw.J_output.Eval(ctx)[0] == pytest.approx(J, rel=1e-6)
    sw.status_input.FixValue(ctx, [float(EstimateStatus.NOT_STARTED)])
    sim.AdvanceTo(0.02)
    assert sw.switch_output.Eval(ctx)[0] == 0.0


def test_skld_does_not_switch_on_uncertain_or_unobservable_estimates():
    sw, ctx = _skld_context(1e-4)  # far too uncertain: J_KL >> threshold
    Simulator(sw, ctx).AdvanceTo(0.01)
    assert sw.switch_output.Eval(ctx)[0] == 0.0 and sw.J_output.Eval(ctx)[0] > 40.0
    sw, ctx = _skld_context(1e-10, EstimateStatus.UNOBSERVABLE)
    Simulator(sw, ctx).AdvanceTo(0.01)
    assert sw.J_output.Eval(ctx)[0] == np.inf and sw.switch_output.Eval(ctx)[0] == 0.0
    with pytest.raises(SkldConfigError, match="threshold"):
        SkldConfig(threshold=0.0)
    with pytest.raises(SkldConfigError, match="f_Q"):
        SkldSwitch(f_Q=[1.0, 2.0])


def test_inertial_pose_system_recovers_the_grasp():
    mp = rod_mass_properties()
    model = ObjectModel.from_inertia(mp.p_OC, mp.I_C_O, rod_solid_points(spacing=0.003),
                                     0.003**3, [(0, 0, 0), (0.110, 0, 0)], [0.036, 0.014])
    sys = InertialPose(model, GraspType.INNER, jaw_contact_width=0.010)
    ctx = sys.CreateDefaultContext()
    sys.phi_input.FixValue(ctx, PHI_ROD)
    sys.Sigma_input.FixValue(ctx, (np.eye(10) * 1e-12).ravel())
    sys.status_input.FixValue(ctx, [float(EstimateStatus.CONSISTENT)])
    sys.jaw_opening_input.FixValue(ctx, [0.012])
    res = sys.pose_result_output.Eval(ctx)
    assert res.status == PoseStatus.UNIQUE and len(res.hypotheses_X_GO) == 4
    assert abs(angle_about_approach(sys.X_GO_output.Eval(ctx), X_GO)) < 1e-4
    assert sys.confidence_output.Eval(ctx)[0] > 0.5
    sys.status_input.FixValue(ctx, [float(EstimateStatus.INCONSISTENT)])
    assert sys.pose_result_output.Eval(ctx).status == PoseStatus.INVALID_INPUT
    assert sys.confidence_output.Eval(ctx)[0] == 0.0
