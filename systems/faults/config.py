"""Named faults, their rates and the seeded schedule they are drawn from."""

import zlib
from dataclasses import dataclass, field

import numpy as np


class FaultConfigError(ValueError):
    """A fault name, rate or path is unknown or out of range."""


class FaultTypeError(TypeError):
    """A fault parameter or port has the wrong type."""


# name -> (default rate, what the rate means)
SIGNAL_FAULTS = {
    "dropped_frames": (0.2, "probability that a depth frame (1/30 s) is lost (all NaN)"),
    "depth_spikes": (0.3, "probability that a depth frame carries spikes"),
    "ft_spikes": (0.002, "probability per F/T sample (2 ms) of a wrench spike"),
    "unreachable": (0.1, "probability per plan that the pose is moved out of reach"),
    "no_candidate": (0.1, "probability per plan that the planner reports no candidate"),
}
RUNNER_FAULTS = {
    "slip": (0.5, "hazard while transferring a held part [1/s]: the part slips out"),
    "knock_out": (0.02, "hazard while running [1/s]: a part is knocked out of the bin"),
}
FAULT_NAMES = tuple(SIGNAL_FAULTS) + tuple(RUNNER_FAULTS)


@dataclass
class FaultConfig:
    """Which faults to inject and how often (see ``SIGNAL_FAULTS``/``RUNNER_FAULTS``)."""

    names: list[str] = field(default_factory=list)  # subset of FAULT_NAMES
    rates: dict[str, float] = field(default_factory=dict)  # overrides of the default rates
    random_seed: int = 0  # seeds every fault schedule
    spike_fraction: float = 0.002  # depth_spikes: fraction of pixels hit in a spiked frame [-]
    spike_depth: float = 0.3  # depth_spikes: largest spike, either sign [m]
    ft_spike_force: float = 80.0  # ft_spikes: force spike magnitude [N]
    ft_spike_torque: float = 4.0  # ft_spikes: torque spike magnitude [N m]
    unreachable_offset: float = 2.0  # unreachable: pose moved this far along W_x [m]

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        if not isinstance(self.names, list | tuple) or not all(
                isinstance(n, str) for n in self.names):
            raise FaultTypeError(f"faults.names must be a list of str, got {self.names!r}")
        for n in list(self.names) + list(self.rates):
            if n not in FAULT_NAMES:
                raise FaultConfigError(f"fault name must be one of {FAULT_NAMES}, got {n!r}")
        for n, r in self.rates.items():
            if not isinstance(r, int | float) or not np.isfinite(r) or r < 0:
                raise FaultConfigError(f"faults.rates[{n!r}] must be a finite number >= 0, "
                                       f"got {r!r}")
            if n in SIGNAL_FAULTS and r > 1:
                raise FaultConfigError(f"faults.rates[{n!r}] is a probability in [0, 1], "
                                       f"got {r}")
        if isinstance(self.random_seed, bool) or not isinstance(self.random_seed, int) \
                or self.random_seed < 0:
            raise FaultConfigError(f"faults.random_seed must be an int >= 0, "
                                   f"got {self.random_seed!r}")
        if not 0 <= self.spike_fraction <= 1:
            raise FaultConfigError(f"faults.spike_fraction must be in [0, 1], "
                                   f"got {self.spike_fraction}")
        for name in ("spike_depth", "ft_spike_force", "ft_spike_torque", "unreachable_offset"):
            if not getattr(self, name) > 0:
                raise FaultConfigError(f"faults.{name} must be > 0, got {getattr(self, name)}")

    def enabled(self, name: str) -> bool:
        if name not in FAULT_NAMES:
            raise FaultConfigError(f"fault name must be one of {FAULT_NAMES}, got {name!r}")
        return name in self.names

    def rate(self, name: str) -> float:
        """The rate of ``name`` (0 when it is not enabled)."""
        if not self.enabled(name):
            return 0.0
        default = {**SIGNAL_FAULTS, **RUNNER_FAULTS}[name][0]
        return float(self.rates.get(name, default))

    @staticmethod
    def parse(text: str, random_seed: int = 0) -> "FaultConfig":
        """``"dropped_frames,slip=0.3"`` -> FaultConfig (a rate after ``=``)."""
        names, rates = [], {}
        for item in (s.strip() for s in text.split(",")):
            if not item:
                continue
            name, _, rate = item.partition("=")
            names.append(name.strip())
            if rate:
                try:
                    rates[name.strip()] = float(rate)
                except ValueError:
                    raise FaultConfigError(f"fault rate of {name!r} must be a number, "
                                           f"got {rate!r}") from None
        return FaultConfig(names=names, rates=rates, random_seed=random_seed)


def schedule_rng(random_seed: int, stream: str, key: int) -> np.random.Generator:
    """The generator of event ``key`` (a frame, sample or request index) in ``stream``: a
    pure function of its arguments, so a fault schedule needs no state and replays exactly."""
    return np.random.default_rng([random_seed, zlib.crc32(stream.encode()), int(key)])
