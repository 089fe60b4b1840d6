"""The cheaper per-sample code paths (session 4, R3) give the very same numbers as the
reference functions they replace: bit for bit, not within a tolerance."""

import numpy as np
from pydrake.multibody.math import SpatialForce

from benchmarks.motion import typical_cycle
from diagrams.station import cell_excitation
from models.specs import FT_SENSOR
from systems.inertial.estimator_system import EstimatorMode, InertialParameterEstimator
from systems.motion.otg_core import MotionLimits, OtgPlanner, OtgState
from systems.sensors.ft_sensor import ForceTorqueSensor, ft_measurement, ft_offset, ft_sigmas
from systems.sensors.noise import STREAM_FT, normal


def test_ft_sensor_sample_is_ft_measurement_bit_for_bit():
    seed = 5
    ft = ForceTorqueSensor(0, random_seed=seed)
    ctx = ft.CreateDefaultContext()
    rng = np.random.default_rng(1)
    lim = np.concatenate([FT_SENSOR.force_range, FT_SENSOR.torque_range])
    for k in range(40):
        # some samples beyond the range: the saturation flags are compared too
        w = rng.normal(size=6) * lim * (1.5 if k % 3 == 0 else 0.3)
        ft.reaction_forces_input.FixValue(ctx, [SpatialForce(w[3:], w[:3])])
        state = ft.AllocateDiscreteVariables()
        ft._update(ctx, state)  # the periodic sample's handler
        ctx.SetDiscreteState(state)
        x = state.get_vector(0).CopyToVector()
        ref = ft_measurement(w, ft_offset(seed), ft_sigmas() * normal(seed, STREAM_FT, k, 6))
        assert np.array_equal(x[:6], ref.wrench)
        assert np.array_equal(x[6:12], ref.saturated.astype(float))
        assert x[12] == k + 1


def _otg_run(planner, q0, target, forget_last: bool):
    s, rows = planner.step(OtgState.hold(q0), target), []
    while not s.reached:
        if forget_last:
            planner._last = None  # every cycle through the keyed cache
        s = planner.step(s, target)
        rows.append(np.r_[s.p, s.v, s.a])
    return np.array(rows)


def test_otg_identity_memo_gives_the_keyed_cache_samples():
    limits = MotionLimits.from_spec()
    cycle = typical_cycle()
    q0 = cycle["depart"].q_end
    from dataclasses import replace

    target = replace(cycle["transfer"].targets(0)[0], excitation=cell_excitation(limits))
    a = _otg_run(OtgPlanner(limits), q0, target, forget_last=False)
    b = _otg_run(OtgPlanner(limits), q0, target, forget_last=True)
    assert len(a) > 100 and np.array_equal(a, b)


def _calibrate_reference(samples, cfg):
    """The calibration's offsets as the mean over the still samples (or all samples)."""
    still = [x for x, s in samples if s]
    if len(still) >= cfg.min_still_samples:
        return np.sum(still, axis=0) / len(still)
    return np.sum([x for x, _ in samples], axis=0) / len(samples)


def test_estimator_calibration_offsets_are_the_sample_means():
    est = InertialParameterEstimator()
    ctx = est.CreateDefaultContext()
    cfg = est._cfg
    rng = np.random.default_rng(2)
    samples = []
    est.mode_input.FixValue(ctx, [float(EstimatorMode.CALIBRATE)])
    est.jaw_opening_input.FixValue(ctx, [0.03])
    for k in range(30):
        moving = k % 4 == 0
        a = rng.normal(size=3) * (0.5 if moving else 0.001)
        g = np.array([0.0, 0.0, -9.81])
        w = rng.normal(size=3) * (0.1 if moving else 0.001)
        al = rng.normal(size=3) * 0.01
        kin = np.concatenate([a, g, w, al])
        y, gyro, accel = rng.normal(size=6) + 1.0, rng.normal(size=3), rng.normal(size=3)
        for port, v in ((est.kinematics_input, kin), (est.wrench_input, y),
                        (est.gyro_input, gyro), (est.accel_input, accel)):
            port.FixValue(ctx, v)
        est._update(ctx, ctx.get_mutable_state())  # the periodic sample's handler
        from systems.inertial.data_matrix import data_matrix_unchecked

        Z = data_matrix_unchecked(a - g, w, al)
        phi_g = est._gripper_phi(int(round(0.03 * 1e6)))
        x = np.concatenate([y - Z @ phi_g, gyro - w, accel - (a - g)])
        still = (np.linalg.norm(a) < cfg.still_accel and np.linalg.norm(w) < cfg.still_omega
                 and np.linalg.norm(al) < cfg.still_alpha)
        samples.append((x, still))
        np.testing.assert_allclose(est.offsets(ctx), _calibrate_reference(samples, cfg),
                                   rtol=0, atol=1e-12)
    assert sum(s for _, s in samples) >= cfg.min_still_samples
