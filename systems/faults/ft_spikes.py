"""F/T wrench spikes (impulsive outliers) on the 6-vector [tau; f] or [f; tau]."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from models.specs import FT_SENSOR
from systems.faults.config import FaultConfigError, schedule_rng
from systems.faults.depth_faults import frame_index


def spike(rng: np.random.Generator, force: float, torque: float,
          force_first: bool = True) -> np.ndarray:
    """A wrench spike: a random direction with |f| = force [N] and |tau| = torque [N m]."""
    f = rng.normal(size=3)
    tau = rng.normal(size=3)
    f *= force / np.linalg.norm(f)
    tau *= torque / np.linalg.norm(tau)
    return np.concatenate([f, tau] if force_first else [tau, f])


class FtSpikes(LeafSystem):
    """Adds seeded wrench spikes to single F/T samples (a faulty sensor or a loose cable).

    .. pydrake_system::

        name: FtSpikes
        input_ports:
        - wrench
        output_ports:
        - wrench
        - faulted

    Args:
        rate: probability per sample that it carries a spike [-].
        force: force spike magnitude [N]; torque: torque spike magnitude [N m].
        random_seed: seeds the schedule (sample k = floor(t rate_hz) is decided alone).
        rate_hz: the sensor's sample rate [Hz].
        force_first: the wrench's layout, [f; tau] (True) or [tau; f] (False).
    """

    def __init__(self, rate: float, force: float, torque: float, random_seed: int = 0,
                 rate_hz: float = FT_SENSOR.rate_hz, force_first: bool = True):
        super().__init__()
        if not isinstance(rate, int | float) or not 0 <= rate <= 1:
            raise FaultConfigError(f"ft_spikes rate must be a probability in [0, 1], "
                                   f"got {rate!r}")
        for name, v in (("force", force), ("torque", torque), ("rate_hz", rate_hz)):
            if not v > 0:
                raise FaultConfigError(f"ft_spikes {name} must be > 0, got {v}")
        self._rate, self._force, self._torque = float(rate), float(force), float(torque)
        self._seed, self._rate_hz, self._force_first = int(random_seed), float(rate_hz), \
            bool(force_first)
        self.wrench_input = self.DeclareVectorInputPort("wrench", 6)
        self.wrench_output = self.DeclareVectorOutputPort("wrench", 6, self._calc)
        self.faulted_output = self.DeclareVectorOutputPort("faulted", 1, self._calc_faulted)

    def spike_at(self, t: float) -> np.ndarray:
        """The spike added at time ``t`` [s] (zeros when that sample is clean)."""
        rng = schedule_rng(self._seed, "ft_spikes", frame_index(t, self._rate_hz))
        if rng.random() >= self._rate:
            return np.zeros(6)
        return spike(rng, self._force, self._torque, self._force_first)

    def _calc(self, context, output):
        w = self.wrench_input.Eval(context)
        output.SetFromVector(np.asarray(w) + self.spike_at(context.get_time()))

    def _calc_faulted(self, context, output):
        output.SetAtIndex(0, float(np.any(self.spike_at(context.get_time()))))
