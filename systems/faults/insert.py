"""``insert_faults``: put the configured fault systems on named signal paths."""

from __future__ import annotations

from pydrake.systems.framework import DiagramBuilder

from systems.faults.config import FaultConfig, FaultConfigError, FaultTypeError
from systems.faults.depth_faults import depth_faults_from_config
from systems.faults.ft_spikes import FtSpikes
from systems.faults.plan_sabotage import plan_sabotage_from_config

FAULT_PATHS = ("depth", "ft", "plan")  # depth image -> planner, F/T -> estimator, plan -> sup.


def _systems_for(path: str, config: FaultConfig) -> list:
    if path == "depth":
        return depth_faults_from_config(config)
    if path == "ft":
        if not config.enabled("ft_spikes"):
            return []
        return [FtSpikes(config.rate("ft_spikes"), config.ft_spike_force,
                         config.ft_spike_torque, config.random_seed)]
    sabotage = plan_sabotage_from_config(config)
    return [] if sabotage is None else [sabotage]


def insert_faults(builder: DiagramBuilder, paths: dict, config: FaultConfig | None) -> None:
    """For each ``paths[name] = (source OutputPort, sink InputPort)`` with name in
    ``FAULT_PATHS``: connect source -> fault system(s) -> sink when ``config`` names a fault
    of that path, else source -> sink directly.  The systems are named ``fault_<path>_<i>``.
    """
    if config is not None and not isinstance(config, FaultConfig):
        raise FaultTypeError(f"config must be a FaultConfig or None, got {type(config).__name__}")
    if not isinstance(paths, dict):
        raise FaultTypeError(f"paths must be a dict name -> (OutputPort, InputPort), "
                             f"got {type(paths).__name__}")
    for name, ends in paths.items():
        if name not in FAULT_PATHS:
            raise FaultConfigError(f"fault path must be one of {FAULT_PATHS}, got {name!r}")
        if not isinstance(ends, tuple) or len(ends) != 2:
            raise FaultTypeError(f"paths[{name!r}] must be a tuple (OutputPort, InputPort)")
        source, sink = ends
        systems = [] if config is None else _systems_for(name, config)
        for i, system in enumerate(systems):
            builder.AddNamedSystem(f"fault_{name}_{i}", system)
            inp, out = system.get_input_port(0), system.get_output_port(0)
            builder.Connect(source, inp)
            source = out
        builder.Connect(source, sink)
