"""SkldSwitch: J_KL (Eq. 7) of the estimate against f_Q, and the latched switch signal."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.framework import LeafSystem

from models.specs import FT_SENSOR
from systems.inertial.consistency import EstimateStatus
from systems.inertial.reference import rod_f_Q
from systems.inertial.skld import (
    UnscentedParams,
    feature_distribution,
    floor_at_reference,
    reference_covariance,
    symmetric_kl,
)


class SkldConfigError(ValueError):
    """Non-positive threshold or a bad reference."""


@dataclass(frozen=True)
class SkldConfig:
    # Sigma_fQ = the widths the estimate has when its angle error has come down to 1 deg
    # (benchmarks.inertial_tuning on the rig's tuning seed 0, 10 trials, disjoint from the
    # evaluation seed 1: median over the trials of the features' sigmas at the first
    # consistent point from which the angle error stays <= 1 deg: m 1.87 g, I1..I3
    # 2.9e-4, 2.6e-4, 2.9e-4 kg m^2).  J_KL (Eq. 7) is smallest when the estimate is as
    # wide as the reference, so the switch fires when the estimate has that spread and
    # its features agree with f_Q.  (The old manufacturing tolerances, 2 % = 7.8 g on the
    # mass, were 4-16x wider than any estimate that good: tr(Sigma_o^-1 Sigma_Q) kept
    # J_KL above the threshold in the cell.)
    # threshold: J_KL of an estimate with exactly the reference widths whose four features
    # each lie 2.5 of those sigmas off f_Q (0.5 * 4 * 2.5^2 * 2 = 25); at the tuning
    # trials' 1-deg points J_KL was 3.3..17.3.  A 6-sigma mass error (36) or a 16x
    # narrower mass (127) stays above it.
    # Re-derived in session 3 (second-order alpha, the inner grasp's model fit; tuning seed
    # 0, 10 trials): target widths m 1.38 g, moments 3.1e-4 kg m^2; that reference and this
    # one switch the tuning trials at the same points (median 0.52 s, angle error mean
    # 0.43 deg): in the rig the switch comes with the first CONSISTENT estimate (the
    # observability bound on the inertia's std), J_KL is already below the threshold.
    # Later in session 3 (tuning seed 0, 20 trials, 19 held; benchmarks.inertial_tuning): target
    # widths per feature m 1.44 g, I1 3.7e-4, I2 2.1e-4, I3 3.1e-4 kg m^2 (each moment its
    # own floor).  Per trial the moments' widths scatter 3-7x about those medians (p10 of
    # I2: 5e-5): the grasp angle decides which moment the excitation observes best, and
    # Eq. 7 penalised the one estimate's 7-8x narrower moment, J_KL 35..50 until 0.64 s
    # with the angle already good.  So J_KL is evaluated with the estimate's variances
    # floored at the reference's (skld.floor_at_reference: "at least as precise as the
    # reference" is good enough); the mean term still catches a wrong estimate.  Seed 0
    # replay: max switch 0.65 -> 0.55 s, angle error mean 0.79 -> 0.78 deg.
    floor_estimate: bool = True  # False: Eq. 7 with Sigma_fo as estimated
    threshold: float = 25.0  # switch when J_KL falls below [-]
    rel_sigma_mass: float = 0.0037  # Sigma_fQ: sigma of m relative to m_Q [-]
    # the moments' relative part: the manufacturing tolerance (2 % of I3 = 2.2e-5 kg m^2),
    # far below the floors, which set the moments' sigmas
    rel_sigma_inertia: float = 0.02  # Sigma_fQ: relative sigma of I1..I3 [-]
    # Sigma_fQ: floor of the moments' sigmas, one per moment I1, I2, I3 (or one) [kg m^2]
    abs_sigma_inertia: float | tuple = (3.7e-4, 2.1e-4, 3.1e-4)
    rate_hz: float = FT_SENSOR.rate_hz  # evaluation rate [Hz]
    unscented: UnscentedParams = field(default_factory=UnscentedParams)

    def __post_init__(self):
        if not self.threshold > 0.0:
            raise SkldConfigError(f"threshold must be positive, got {self.threshold!r}")


class SkldSwitch(LeafSystem):
    """
    .. pydrake_system::

        name: SkldSwitch
        input_ports:
        - phi
        - Sigma_phi
        - status
        output_ports:
        - J_KL
        - switch
        - switch_time
        - features

    Args:
        config: threshold, Sigma_fQ tolerances, rate, unscented-transform parameters.
        f_Q: reference features [m, I1, I2, I3] (default: the piston rod's).

    ``phi`` (10) and ``Sigma_phi`` (100) from the estimator, ``status`` (1) its
    EstimateStatus.  J_KL is evaluated for CONSISTENT estimates only (else +inf);
    ``switch`` (1) latches to 1 the first time J_KL < threshold, ``switch_time`` (1) [s]
    (NaN before); ``features`` = [f_o (4), diag Sigma_fo (4)].  An estimator reset
    (status NOT_STARTED) clears the latch.
    """

    def __init__(self, config: SkldConfig = SkldConfig(), f_Q=None):
        super().__init__()
        self._cfg = config
        f_Q = rod_f_Q() if f_Q is None else np.asarray(f_Q, dtype=float)
        if f_Q.shape != (4,) or f_Q[0] <= 0.0:
            raise SkldConfigError("f_Q must be [m, I1, I2, I3] with m > 0")
        self._f_Q = f_Q
        self._S_Q = reference_covariance(f_Q, config.rel_sigma_mass, config.rel_sigma_inertia,
                                         config.abs_sigma_inertia)
        self.phi_input = self.DeclareVectorInputPort("phi", 10)
        self.Sigma_input = self.DeclareVectorInputPort("Sigma_phi", 100)
        self.status_input = self.DeclareVectorInputPort("status", 1)
        init = np.concatenate([[np.inf, 0.0, np.nan], np.full(8, np.nan)])
        self._memo = None  # (phi, Sigma_phi, evaluate's result), see _evaluate_memo
        self._state = self.DeclareDiscreteState(init)
        self.DeclarePeriodicDiscreteUpdateEvent(1.0 / config.rate_hz, 0.0, self._update)
        self.J_output = self.DeclareVectorOutputPort("J_KL", 1, self._out(0, 1))
        self.switch_output = self.DeclareVectorOutputPort("switch", 1, self._out(1, 2))
        self.switch_time_output = self.DeclareVectorOutputPort("switch_time", 1,
                                                               self._out(2, 3))
        self.features_output = self.DeclareVectorOutputPort("features", 8, self._out(3, 11))

    def _out(self, i, j):
        return lambda c, o: o.SetFromVector(c.get_discrete_state(self._state).value()[i:j])

    def evaluate(self, phi, Sigma_phi) -> tuple[float, np.ndarray, np.ndarray]:
        f_o, S_o = feature_distribution(phi, Sigma_phi, self._cfg.unscented)
        S_o = 0.5 * (S_o + S_o.T) + 1e-30 * np.eye(4)
        S_J = floor_at_reference(S_o, self._S_Q) if self._cfg.floor_estimate else S_o
        return symmetric_kl(f_o, S_J, self._f_Q, self._S_Q), f_o, S_o

    def _evaluate_memo(self, phi, Sigma_flat):
        """``evaluate`` (inf / NaN when it fails), reused while the estimate is unchanged
        (e.g. held after the transfer: the unscented transform costs ~0.5 ms)."""
        memo = self._memo
        if memo is not None and np.array_equal(memo[0], phi) \
                and np.array_equal(memo[1], Sigma_flat):
            return memo[2]
        try:
            result = self.evaluate(phi, Sigma_flat.reshape(10, 10))
        except (np.linalg.LinAlgError, ValueError):
            result = np.inf, np.full(4, np.nan), np.full((4, 4), np.nan)
        self._memo = (np.array(phi), np.array(Sigma_flat), result)
        return result

    def _update(self, context, discrete_state):
        x = context.get_discrete_state(self._state).value().copy()
        status = int(round(self.status_input.Eval(context)[0]))
        if status == EstimateStatus.NOT_STARTED:
            x[:] = np.concatenate([[np.inf, 0.0, np.nan], np.full(8, np.nan)])
        elif status == EstimateStatus.CONSISTENT:
            J, f_o, S_o = self._evaluate_memo(self.phi_input.Eval(context),
                                              self.Sigma_input.Eval(context))
            x[0] = J
            x[3:11] = np.concatenate([f_o, np.diag(S_o)])
            if x[1] == 0.0 and J < self._cfg.threshold:
                x[1] = 1.0
                x[2] = context.get_time()
        else:
            x[0] = np.inf
        discrete_state.get_mutable_vector(self._state).SetFromVector(x)
