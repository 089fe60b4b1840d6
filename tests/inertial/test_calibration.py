"""InertialParameterEstimator, mode CALIBRATE: the sensor offsets from the still samples.

The estimator is driven directly (fixed input ports in its own Context, one periodic update
per ``AdvanceTo(t + dt)``).  The sensor frame S carries the gripper only (phi_gripper is
known); the F/T sensor has a known offset, the IMU known biases.  Still samples follow
gravity-only encoder kinematics (a = omega = alpha = 0, g of some direction); "moving"
samples break one of the still thresholds and carry a deliberately wrong wrench, so any
use of them shows in the offsets.
"""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from systems.inertial.data_matrix import data_matrix
from systems.inertial.estimator_system import (
    EstimatorConfig,
    EstimatorConfigError,
    EstimatorMode,
    InertialParameterEstimator,
)
from tests.inertial.helpers import random_rotation

PHI_GRIPPER = np.array([1.0, 0.0, 0.0, 0.05, 4e-3, 0.0, 0.0, 4e-3, 0.0, 1e-3])
FT_OFFSET = np.array([0.8, -0.5, 1.2, 0.03, -0.02, 0.01])  # [N x3, N m x3]
GYRO_BIAS = np.array([0.004, -0.003, 0.002])  # [rad/s]
ACCEL_BIAS = np.array([0.05, -0.04, 0.03])  # [m/s^2]
WRONG_WRENCH = np.array([0.5, -0.3, 0.4, 0.02, 0.01, -0.02])  # added to moving samples
OPENING = 0.012  # [m]


class _Rig:
    """The estimator in a Context, fed one sample per update; keeps the samples it fed."""

    def __init__(self, **config):
        self.cfg = EstimatorConfig(**config)
        self.est = InertialParameterEstimator(self.cfg, gripper_phi=lambda o: PHI_GRIPPER)
        self.ctx = self.est.CreateDefaultContext()
        self.sim = Simulator(self.est, self.ctx)
        self.dt = 1.0 / self.cfg.rate_hz
        self.rng = np.random.default_rng(7)
        self.fed = []  # (kind, the offsets sample as the estimator should compute it)
        self.k = 0  # updates so far (the k-th update is the periodic event at (k-1) dt)

    def feed(self, kind: str, mode=EstimatorMode.CALIBRATE, offset=FT_OFFSET,
             g_dir=None, noise=1e-3):
        """One sample of ``kind``: 'still', 'accel', 'omega', 'alpha' (each breaks one
        still threshold: 2x it), 'no_wrench' / 'no_accel' (that sensor not yet sampled)."""
        cfg, rng = self.cfg, self.rng
        R = random_rotation(rng) if g_dir is None else g_dir
        g = R @ np.array([0.0, 0.0, -9.81])
        a, w, al = np.zeros(3), np.zeros(3), np.zeros(3)
        unit = rng.normal(size=3)
        unit /= np.linalg.norm(unit)
        if kind == "accel":
            a = 2.0 * cfg.still_accel * unit
        elif kind == "omega":
            w = 2.0 * cfg.still_omega * unit
        elif kind == "alpha":
            al = 2.0 * cfg.still_alpha * unit
        wrench = (data_matrix(a, g, w, al) @ PHI_GRIPPER + offset
                  + noise * rng.normal(size=6))
        if kind in ("accel", "omega", "alpha"):
            wrench = wrench + WRONG_WRENCH
        gyro = w + GYRO_BIAS + 1e-4 * rng.normal(size=3)
        accel = a - g + ACCEL_BIAS + 1e-3 * rng.normal(size=3)
        if kind == "no_wrench":
            wrench = np.zeros(6)
        if kind == "no_accel":
            accel = np.zeros(3)
        est, ctx = self.est, self.ctx
        est.wrench_input.FixValue(ctx, wrench)
        est.gyro_input.FixValue(ctx, gyro)
        est.accel_input.FixValue(ctx, accel)
        est.kinematics_input.FixValue(ctx, np.concatenate([a, g, w, al]))
        est.jaw_opening_input.FixValue(ctx, [OPENING])
        est.mode_input.FixValue(ctx, [float(mode)])
        # to just before the next event (k dt, as Drake computes it): exactly one update
        self.k += 1
        self.sim.AdvanceTo(self.k * self.dt)
        # the estimator's sample, computed here from the definitions
        Z = data_matrix(a, g, w, al)
        sample = np.concatenate([wrench - Z @ PHI_GRIPPER, gyro - w, accel - (a - g)])
        self.fed.append((kind, mode, sample))
        return sample

    def offsets(self):
        return self.est.offsets(self.ctx)


def _mean(samples):
    return np.mean(np.array(samples), axis=0)


def test_offsets_are_the_mean_of_the_still_samples_only():
    rig = _Rig(min_still_samples=10)
    for kind in ("no_wrench", "no_accel", "no_wrench"):  # before the sensors' first sample
        rig.feed(kind)
    still, everything = [], []
    kinds = ["still", "accel", "still", "omega", "alpha", "still", "no_wrench"] * 6
    for kind in kinds:
        s = rig.feed(kind)
        everything.append(s)
        if kind == "still":
            still.append(s)
    assert len(still) >= 10
    off = rig.offsets()
    np.testing.assert_allclose(off, _mean(still), rtol=0.0, atol=1e-9)
    # and that mean is the truth (to the noise): the moving samples' wrong wrench is out
    np.testing.assert_allclose(off[:6], FT_OFFSET, atol=1e-3)
    np.testing.assert_allclose(off[6:9], GYRO_BIAS, atol=1e-4)
    np.testing.assert_allclose(off[9:], ACCEL_BIAS, atol=1e-3)
    # (the test discriminates: the mean of all samples is far from it)
    assert np.max(np.abs(_mean(everything) - off)) > 0.1


@pytest.mark.parametrize("kind", ["accel", "omega", "alpha", "no_wrench", "no_accel"])
def test_each_not_still_kind_is_left_out(kind):
    """One threshold (or one unsampled sensor) at a time: a sample of that kind never
    enters the still mean."""
    rig = _Rig(min_still_samples=5)
    still = [rig.feed("still") for _ in range(5)]
    for _ in range(5):
        rig.feed(kind)
        still.append(rig.feed("still"))
    np.testing.assert_allclose(rig.offsets(), _mean(still), rtol=0.0, atol=1e-9)


def test_with_too_few_still_samples_the_offsets_are_the_mean_of_all():
    rig = _Rig(min_still_samples=10)
    samples = []
    for kind in ["still", "accel", "omega", "still", "alpha"] * 3:  # 6 still of 15
        samples.append(rig.feed(kind))
        np.testing.assert_allclose(rig.offsets(), _mean(samples), rtol=0.0, atol=1e-9)
    # the 10th still sample switches to the still mean
    still = [s for (k, _, s) in rig.fed if k == "still"]
    while len(still) < 10:
        still.append(rig.feed("still"))
    np.testing.assert_allclose(rig.offsets(), _mean(still), rtol=0.0, atol=1e-9)


def test_the_fallback_mean_leaves_out_unsampled_readings():
    # 2 readings before the sensors' first sample (zero outputs) and 5 still samples, fewer
    # than min_still_samples: the offsets are the mean of the 5 real readings
    rig = _Rig(min_still_samples=10)
    rig.feed("no_wrench")
    rig.feed("no_accel")
    real = [rig.feed("still") for _ in range(5)]
    np.testing.assert_allclose(rig.offsets(), _mean(real), rtol=0.0, atol=1e-9)
    np.testing.assert_allclose(rig.offsets()[:6], FT_OFFSET, atol=5e-3)


@pytest.mark.parametrize("between", [EstimatorMode.IDLE, EstimatorMode.ESTIMATE])
def test_a_new_calibration_window_resets_the_sums(between):
    rig = _Rig(min_still_samples=5)
    R = random_rotation(np.random.default_rng(3))
    first = [rig.feed("still", g_dir=R) for _ in range(8)]
    np.testing.assert_allclose(rig.offsets(), _mean(first), rtol=0.0, atol=1e-9)
    for _ in range(4):
        rig.feed("still", mode=between, g_dir=R)
    offset2 = FT_OFFSET + np.array([0.3, 0.2, -0.4, 0.01, 0.02, -0.01])  # the offset drifted
    second = []
    for _ in range(8):
        second.append(rig.feed("still", offset=offset2))
        rig.feed("accel", offset=offset2)
        if len(second) < 5:  # too few yet: the last window's still offsets are kept
            np.testing.assert_allclose(rig.offsets(), _mean(first), rtol=0.0, atol=1e-9)
    off = rig.offsets()
    np.testing.assert_allclose(off, _mean(second), rtol=0.0, atol=1e-9)
    np.testing.assert_allclose(off[:6], offset2, atol=1e-3)


def _window(rig, n, R, **kw):
    """A new calibration window (one IDLE sample first) of ``n`` still samples."""
    rig.feed("still", mode=EstimatorMode.IDLE, g_dir=R)
    return [rig.feed("still", g_dir=R, **kw) for _ in range(n)]


ROD_WEIGHT_N = 0.389 * 9.81  # the piston rod hanging on the jaws [N]


@pytest.mark.parametrize("limit", [1.0, None])
def test_a_window_that_reads_a_load_is_refused(limit):
    """A rod left on the closed jaws after an abort adds its weight to the F/T reading: a
    still window then sees an offset that jumped by ~3.8 N from the last accepted one.  It
    is refused (the last offsets kept, counted) unless ``max_offset_jump`` is None; a
    later window with the gripper empty again is accepted."""
    rig = _Rig(min_still_samples=5, max_offset_jump=limit)
    R = random_rotation(np.random.default_rng(5))
    first = _window(rig, 8, R)
    np.testing.assert_allclose(rig.offsets(), _mean(first), rtol=0.0, atol=1e-9)
    g_S = R @ np.array([0.0, 0.0, -9.81])
    loaded = FT_OFFSET + np.concatenate([ROD_WEIGHT_N * g_S / 9.81, np.zeros(3)])
    second = _window(rig, 8, R, offset=loaded)
    if limit is None:
        np.testing.assert_allclose(rig.offsets(), _mean(second), rtol=0.0, atol=1e-9)
        assert rig.est.calibrations_refused(rig.ctx) == 0
        return
    np.testing.assert_allclose(rig.offsets(), _mean(first), rtol=0.0, atol=1e-9)
    assert rig.est.calibrations_refused(rig.ctx) == 1  # one window, counted once
    drifted = FT_OFFSET + np.array([0.3, 0.2, -0.4, 0.01, 0.02, -0.01])  # 0.54 N: a drift
    third = _window(rig, 8, R, offset=drifted)
    np.testing.assert_allclose(rig.offsets(), _mean(third), rtol=0.0, atol=1e-9)
    np.testing.assert_allclose(rig.offsets()[:6], drifted, atol=1e-3)
    assert rig.est.calibrations_refused(rig.ctx) == 1


@pytest.mark.parametrize("value", [0.0, -1.0, float("nan")])
def test_config_rejects_a_bad_offset_jump(value):
    with pytest.raises(EstimatorConfigError, match="max_offset_jump"):
        EstimatorConfig(max_offset_jump=value)


@pytest.mark.parametrize("field,value", [("still_accel", 0.0), ("still_omega", -0.1),
                                         ("still_alpha", 0.0), ("still_accel", float("nan")),
                                         ("min_still_samples", 0),
                                         ("min_still_samples", 2.5)])
def test_config_rejects_bad_still_thresholds(field, value):
    with pytest.raises(EstimatorConfigError, match=field):
        EstimatorConfig(**{field: value})
