"""InertialParameterEstimator: the LeafSystem around :mod:`.estimators` (paper Sec. III-A).

Per 500 Hz sample, in mode ESTIMATE:
  * regressor  V = V(accel - b_a, gyro - b_g, alpha)  with alpha the backward difference
    of the bias-corrected gyroscope (IMU signals; ``accel`` is proper, g is not re-added);
  * instrument Z = V(a, g, omega, alpha) from the Kalman-filtered encoders through the
    robot kinematics (``kinematics_S``);
  * y = wrench_S - offset - V phi_gripper(opening)   (Eq. 4 on the measurement side, at the
    current jaw opening; equal to subtracting phi_gripper from phi_total);
  * y, V and Z pass through the same low-pass (:mod:`.prefilter`), then one RIV / RLS /
    RTLS step.
In mode CALIBRATE (gripper still and empty, before the part loads it) the sensor offsets
are averaged: F/T offset = wrench - Z phi_gripper, gyro bias = gyro - omega_enc, accel bias
= accel - (a_enc - g_enc).  Entering ESTIMATE resets the estimate and the filter.
"""

from __future__ import annotations

import enum
import functools
import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from models.specs import FT_SENSOR, IMU
from systems.inertial.consistency import EstimateStatus, ObservabilityBounds, classify
from systems.inertial.data_matrix import data_matrix_unchecked
from systems.inertial.estimators import (
    EstimatorMethod,
    EstimatorState,
    covariance,
    init_state,
    regressor_column_noise,
    update,
)
from systems.inertial.prefilter import Prefilter, correlation_factor
from systems.inertial.reference import gripper_phi_S
from systems.sensors.ft_sensor import ft_sigmas
from systems.sensors.imu import gyro_sigma


class EstimatorMode(enum.IntEnum):
    IDLE = 0
    CALIBRATE = 1
    ESTIMATE = 2


class EstimatorConfigError(ValueError):
    """Bad rate, prior or prefilter of the InertialParameterEstimator."""


@dataclass(frozen=True)
class EstimatorConfig:
    method: EstimatorMethod = EstimatorMethod.RIV
    rate_hz: float = FT_SENSOR.rate_hz  # sample rate of the sensors [Hz]
    # both-sides low-pass [Hz]; 5 Hz on the rig's tuning seed 0 (10 trials): angle error
    # mean 0.80 vs 0.73 deg, switch median 0.61 vs 0.56 s (the residuals' correlation
    # time doubles and the estimate becomes observable later)
    prefilter_cutoff_hz: float = 10.0
    prefilter_order: int = 4
    # prior variances of phi [kg^2, (kg m)^2 x3, (kg m^2)^2 x6]
    P0_diag: tuple = (1.0,) + (1e-2,) * 3 + (1e-4,) * 6
    bounds: ObservabilityBounds = field(default_factory=ObservabilityBounds)
    ft_sigma: tuple = tuple(ft_sigmas(FT_SENSOR))  # [N x3, N m x3]
    # CALIBRATE uses only samples at which the encoders say the sensor frame is still:
    # while it moves, the Kalman filter's acceleration lags and the gripper's own inertial
    # load Z phi_gripper is wrong by up to ~0.1 N (a bias of ~10 g on the rod's mass).
    still_accel: float = 0.05  # |a - g| of S below this [m/s^2]
    still_omega: float = 0.02  # |omega| below this [rad/s]
    still_alpha: float = 0.3  # |alpha| below this [rad/s^2]
    min_still_samples: int = 10  # fewer still samples: the mean over all samples is used
    # a still calibration whose F/T force offset differs from the last accepted one by
    # more than this [N] (None: never) is refused and the last offsets kept: the sensor's
    # offset drifts by far less between two grasps, and a jump of a part's weight means
    # the gripper was not empty (e.g. a rod left hanging on the closed jaws after an
    # abort, bin-picking seed 133 with 3 MPa pads, results/session18: a 3.8 N jump, and
    # every later estimate of that trial came out near zero mass).  The still mean's own
    # error is ~0.01 N (noise) plus ~0.1 N (the gripper's load while it moves); the part
    # the known mode estimates, the piston rod, weighs 3.8 N.
    max_offset_jump: float | None = 1.0
    # grasp change (a part that pivots or slides in the jaws while it is estimated): the
    # a-priori torque residual of the filtered data against the current estimate,
    # whitened by the filtered torque noise and averaged over ``change_tau`` [s], is the
    # statistic ``change_stat``; above ``change_threshold`` (None: never) after at least
    # ``change_min_samples`` samples the estimate restarts on the data that follow (the
    # data of the old grasp would bias it: a mixture of two poses)
    change_threshold: float | None = None
    change_tau: float = 0.02
    change_min_samples: int = 50
    # "restart": estimate again on the data that follow; "hold": keep the estimate of the
    # data before the change (the window's last estimate of the grasp as it was)
    change_action: str = "restart"
    # the angular acceleration alpha from the bias-corrected gyroscope: "second" (the
    # second-order backward difference, alpha at the sample: for a continuous motion
    # sampled at an instant) or "first" ((w_k - w_k-1) / dt, the step's mean: for sensors
    # that report one discrete plant step, as the cell's do with the IMU in the step-start
    # frame; the cell uses it, diagrams.inertial_chain.cell_estimator_config, session 10).
    alpha_difference: str = "second"

    def __post_init__(self):
        if not self.rate_hz > 0.0:
            raise EstimatorConfigError(f"rate_hz must be positive [Hz], got {self.rate_hz}")
        if len(self.P0_diag) != 10 or min(self.P0_diag) <= 0.0:
            raise EstimatorConfigError("P0_diag must be ten positive prior variances")
        for k in ("still_accel", "still_omega", "still_alpha"):
            if not getattr(self, k) > 0.0:
                raise EstimatorConfigError(f"{k} must be positive, got {getattr(self, k)!r}")
        if self.change_threshold is not None and not self.change_threshold > 0.0:
            raise EstimatorConfigError(
                f"change_threshold must be positive or None, got {self.change_threshold!r}")
        if self.change_action not in ("restart", "hold"):
            raise EstimatorConfigError(
                f"change_action must be 'restart' or 'hold', got {self.change_action!r}")
        if self.alpha_difference not in ("first", "second"):
            raise EstimatorConfigError(
                f"alpha_difference must be 'first' or 'second', got {self.alpha_difference!r}")
        if not self.change_tau > 0.0:
            raise EstimatorConfigError(f"change_tau must be positive [s], got {self.change_tau!r}")
        if self.max_offset_jump is not None and not self.max_offset_jump > 0.0:
            raise EstimatorConfigError(
                f"max_offset_jump must be positive [N] or None, got {self.max_offset_jump!r}")
        if not (isinstance(self.min_still_samples, int) and self.min_still_samples >= 1):
            raise EstimatorConfigError(
                f"min_still_samples must be an int >= 1, got {self.min_still_samples!r}")


def prefilter_noise_gain(config: EstimatorConfig) -> float:
    """How the low-pass scales white noise's sigma: sqrt(cutoff / Nyquist) [-]; the F/T
    sigmas the estimator weights its filtered samples with are ``config.ft_sigma`` times
    this."""
    return float(np.sqrt(config.prefilter_cutoff_hz / (0.5 * config.rate_hz)))


@dataclass(frozen=True)
class _State:
    est: EstimatorState
    zf: np.ndarray  # prefilter state (order, 126)
    mode: int
    calib_sum: np.ndarray  # (12,) ft offset, gyro bias, accel bias sums (all samples)
    calib_n: int
    still_sum: np.ndarray  # (12,) the same over the still samples only
    still_n: int
    offsets: np.ndarray  # (12,)
    omega_prev: np.ndarray | None  # (2, 3): the gyro's last two samples (bias-corrected)
    offsets_still: bool = False  # the offsets come from still samples
    change_ewma: np.ndarray | None = None  # (3,) the averaged whitened torque residual
    change_stat: float = 0.0  # |change_ewma|
    changes: int = 0  # restarts on a grasp change in this estimation window
    offsets_ref: np.ndarray | None = None  # the still offsets accepted before this window
    calib_refused: int = 0  # calibration windows refused (EstimatorConfig.max_offset_jump)
    window_refused: bool = False  # this calibration window has been refused

    def __deepcopy__(self, memo):  # immutable (only ever replaced): no copy needed
        return self


class InertialParameterEstimator(LeafSystem):
    """
    .. pydrake_system::

        name: InertialParameterEstimator
        input_ports:
        - wrench_S
        - gyro
        - accel
        - kinematics_S
        - jaw_opening
        - mode
        output_ports:
        - phi
        - Sigma_phi
        - status
        - n_samples
        - grasp_change

    Args:
        config: method, rate, prefilter, prior, observability bounds, F/T sigmas.
        gripper_phi: phi of the gripper as a function of the jaw opening [m].

    ``wrench_S`` (6) [N, N m], ``gyro`` (3) [rad/s], ``accel`` (3, proper) [m/s^2],
    ``kinematics_S`` (12) = [a, g, omega, alpha] from the encoders, ``jaw_opening`` (1)
    [m], ``mode`` (1) an :class:`EstimatorMode`.  ``phi`` (10) is the object's estimate,
    ``Sigma_phi`` (100, row-major), ``status`` (1) an EstimateStatus, ``n_samples`` (1).
    """

    def __init__(self, config: EstimatorConfig = EstimatorConfig(),
                 gripper_phi: Callable[[float], np.ndarray] = gripper_phi_S):
        super().__init__()
        self._cfg = config
        self._alpha_second = config.alpha_difference == "second"  # (read every sample)
        self._dt = 1.0 / config.rate_hz
        self._gripper_phi = functools.lru_cache(maxsize=4096)(
            lambda o_um: np.asarray(gripper_phi(o_um * 1e-6), dtype=float))
        self._filter = Prefilter.butterworth(config.prefilter_cutoff_hz, config.rate_hz,
                                             config.prefilter_order)
        self._kcorr = correlation_factor(config.prefilter_cutoff_hz, config.rate_hz)
        bw = prefilter_noise_gain(config)
        self._sigma = np.asarray(config.ft_sigma) * bw
        sg = gyro_sigma(IMU)
        self._col_noise = regressor_column_noise(
            self._sigma, IMU.accel_noise_sigma * bw, sg * bw,
            np.sqrt(2.0) * sg / self._dt * bw**3)
        self.wrench_input = self.DeclareVectorInputPort("wrench_S", 6)
        self.gyro_input = self.DeclareVectorInputPort("gyro", 3)
        self.accel_input = self.DeclareVectorInputPort("accel", 3)
        self.kinematics_input = self.DeclareVectorInputPort("kinematics_S", 12)
        self.jaw_opening_input = self.DeclareVectorInputPort("jaw_opening", 1)
        self.mode_input = self.DeclareVectorInputPort("mode", 1)
        self._memo = None  # (EstimatorState, Sigma_phi, status), see _derived
        self._state = self.DeclareAbstractState(AbstractValue.Make(self._fresh()))
        self.DeclarePeriodicUnrestrictedUpdateEvent(self._dt, 0.0, self._update)
        self.phi_output = self.DeclareVectorOutputPort(
            "phi", 10, lambda c, o: o.SetFromVector(self._st(c).est.phi))
        self.Sigma_output = self.DeclareVectorOutputPort(
            "Sigma_phi", 100, lambda c, o: o.SetFromVector(self._derived(c)[0].ravel()))
        self.status_output = self.DeclareVectorOutputPort(
            "status", 1, lambda c, o: o.SetFromVector([float(self.status(c))]))
        self.n_samples_output = self.DeclareVectorOutputPort(
            "n_samples", 1, lambda c, o: o.SetFromVector([float(self._st(c).est.n)]))
        self.grasp_change_output = self.DeclareVectorOutputPort(
            "grasp_change", 2, lambda c, o: o.SetFromVector(
                [self._st(c).change_stat, float(self._st(c).changes)]))

    def _fresh(self) -> _State:
        return _State(self._fresh_est(), self._filter.initial_state(126), 0,
                      np.zeros(12), 0, np.zeros(12), 0, np.zeros(12), None)

    def _fresh_est(self) -> EstimatorState:
        return init_state(self._cfg.method, np.zeros(10), np.asarray(self._cfg.P0_diag),
                          column_noise=self._col_noise)

    def _st(self, context) -> _State:
        return context.get_abstract_state(self._state).get_value()

    def _derived(self, context) -> tuple[np.ndarray, EstimateStatus]:
        """(Sigma_phi, status) of the context's estimate, computed once per estimate: an
        EstimatorState is immutable and replaced by every update, so the last one computed
        (held, and compared by identity) is reused while no new sample has arrived (Drake's
        output caches are invalidated by every 2 ms update, estimating or not)."""
        est = self._st(context).est
        memo = self._memo
        if memo is None or memo[0] is not est:
            Sigma = covariance(est) * self._kcorr
            Sigma.setflags(write=False)
            memo = self._memo = (est, Sigma, classify(est.phi, Sigma, est.n, self._cfg.bounds))
        return memo[1], memo[2]

    def sigma_phi(self, context) -> np.ndarray:
        return self._derived(context)[0].copy()

    def status(self, context) -> EstimateStatus:
        return self._derived(context)[1]

    def offsets(self, context) -> np.ndarray:
        """[F/T offset (6), gyro bias (3), accel bias (3)] from the calibration."""
        return self._st(context).offsets.copy()

    def calibrations_refused(self, context) -> int:
        """How many calibration windows were refused (``EstimatorConfig.max_offset_jump``:
        the F/T read a load when the gripper should have been empty)."""
        return int(self._st(context).calib_refused)

    def _update(self, context, state):
        st = self._st(context)
        mode = int(round(self.mode_input.Eval(context)[0]))
        if mode == EstimatorMode.IDLE:  # nothing to do: no sensor input is read
            if st.mode != mode:
                state.get_mutable_abstract_state(self._state).set_value(replace(st, mode=mode))
            return
        y_raw = self.wrench_input.Eval(context)
        gyro = self.gyro_input.Eval(context)
        accel = self.accel_input.Eval(context)
        kin = self.kinematics_input.Eval(context)
        opening = float(self.jaw_opening_input.Eval(context)[0])
        a_e, g_e, w_e, al_e = kin[0:3], kin[3:6], kin[6:9], kin[9:12]
        Z = data_matrix_unchecked(a_e - g_e, w_e, al_e)
        phi_g = self._gripper_phi(int(round(opening * 1e6)))  # cached per micrometre
        if mode == EstimatorMode.CALIBRATE:
            sample = np.concatenate([y_raw - Z @ phi_g, gyro - w_e, accel - (a_e - g_e)])
            cfg = self._cfg
            # (before the sensors' first sample their outputs are zero: not a reading)
            reading = bool(np.any(y_raw != 0.0) and np.any(accel != 0.0))
            # (|x| as np.linalg.norm computes it for a real vector: sqrt(x . x))
            still = (reading and math.sqrt(a_e.dot(a_e)) < cfg.still_accel
                     and math.sqrt(w_e.dot(w_e)) < cfg.still_omega
                     and math.sqrt(al_e.dot(al_e)) < cfg.still_alpha)
            if st.mode != EstimatorMode.CALIBRATE:  # a new calibration window
                calib_sum, calib_n, still_sum, still_n = np.zeros(12), 0, np.zeros(12), 0
                ref = st.offsets if st.offsets_still else None
                refused = False
            else:
                calib_sum, calib_n, still_sum, still_n = (st.calib_sum, st.calib_n,
                                                          st.still_sum, st.still_n)
                ref, refused = st.offsets_ref, st.window_refused
            if reading:
                calib_sum, calib_n = calib_sum + sample, calib_n + 1
            if still:
                still_sum, still_n = still_sum + sample, still_n + 1
            offsets, offsets_still = st.offsets, st.offsets_still
            n_refused = st.calib_refused
            if still_n >= cfg.min_still_samples:
                offsets, offsets_still = still_sum / still_n, True
                if ref is not None and cfg.max_offset_jump is not None:
                    d = offsets[:3] - ref[:3]
                    if math.sqrt(d.dot(d)) > cfg.max_offset_jump:  # not an empty gripper
                        offsets = ref
                        n_refused += 0 if refused else 1
                        refused = True
            elif not offsets_still and calib_n > 0:
                offsets = calib_sum / calib_n
            # one replace (each costs a dataclass __init__)
            st = replace(st, mode=mode, calib_sum=calib_sum, calib_n=calib_n,
                         still_sum=still_sum, still_n=still_n, offsets=offsets,
                         offsets_still=offsets_still, offsets_ref=ref,
                         calib_refused=n_refused, window_refused=refused)
        elif mode == EstimatorMode.ESTIMATE:
            w = gyro - st.offsets[6:9]
            acc = accel - st.offsets[9:12]
            start = st.mode != EstimatorMode.ESTIMATE or st.omega_prev is None
            if start:
                st = replace(st, est=self._fresh_est(), omega_prev=np.array([w, w]),
                             change_ewma=None, change_stat=0.0, changes=0)
            # "second": the second-order backward difference, alpha at this sample, like a,
            # omega and the wrench of a continuous motion sampled at an instant (the first
            # difference is then alpha half a sample earlier: with the rig's 400 rad/s^3
            # jerk times I_S ~10 sigma of the filtered torque noise); "first": the step's
            # own alpha, for sensors that report one discrete plant step (the cell's)
            w1, w2 = st.omega_prev
            if self._alpha_second:
                alpha = (1.5 * w - 2.0 * w1 + 0.5 * w2) / self._dt
            else:
                alpha = (w - w1) / self._dt
            V = data_matrix_unchecked(acc, w, alpha)
            y = y_raw - st.offsets[:6] - V @ phi_g
            x = np.concatenate([y, V.ravel(), Z.ravel()])
            # the filter starts from zero: the data are switched on at the start, and
            # h * (y 1[t >= t0]) = (h * (V 1[t >= t0])) phi holds exactly
            zf0 = self._filter.initial_state(126) if start else st.zf
            zf, out = self._filter.step(zf0, x)
            Vf = out[6:66].reshape(6, 10)
            ewma, stat, changes, est0 = st.change_ewma, st.change_stat, st.changes, st.est
            if changes and self._cfg.change_action == "hold":  # the estimate is kept
                state.get_mutable_abstract_state(self._state).set_value(
                    replace(st, zf=zf, omega_prev=np.array([w, w1]), mode=mode))
                return
            if est0.n >= self._cfg.change_min_samples:
                r = (out[3:6] - Vf[3:6] @ est0.phi) / self._sigma[3:6]
                k = min(1.0, self._dt / self._cfg.change_tau)
                ewma = r if ewma is None else ewma + k * (r - ewma)
                stat = math.sqrt(float(ewma @ ewma))
                thr = self._cfg.change_threshold
                if thr is not None and stat > thr and self._cfg.change_action == "hold":
                    state.get_mutable_abstract_state(self._state).set_value(
                        replace(st, zf=zf, omega_prev=np.array([w, w1]), mode=mode,
                                change_ewma=ewma, change_stat=stat, changes=changes + 1))
                    return
                if thr is not None and stat > thr:  # restart on the data that follow
                    zf, out = self._filter.step(self._filter.initial_state(126), x)
                    Vf = out[6:66].reshape(6, 10)
                    est0, ewma, stat, changes = self._fresh_est(), None, 0.0, changes + 1
            est = update(est0, Vf,
                         out[66:].reshape(6, 10) if self._cfg.method == EstimatorMethod.RIV
                         else None, out[:6], self._sigma)
            st = replace(st, est=est, zf=zf, omega_prev=np.array([w, w1]), mode=mode,
                         change_ewma=ewma, change_stat=stat, changes=changes)
        else:  # an unknown mode value: held like IDLE
            st = replace(st, mode=mode)
        state.get_mutable_abstract_state(self._state).set_value(st)
