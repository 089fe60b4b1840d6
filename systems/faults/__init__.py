"""Fault injection for campaigns (issue 7): signal-path LeafSystems and runner events.

* ``FaultConfig``: which named faults, their rates, one ``random_seed``.
* Signal faults (seeded schedules, stateless given the seed): ``FrameDropper`` and
  ``DepthSpikes`` on the depth image, ``FtSpikes`` on the F/T wrench, ``PlanSabotage``
  on the planner's ``best_pose``; ``insert_faults`` puts them on named paths.
* Runner events between simulation chunks: ``slip_part``, ``knock_out_part``,
  ``apply_runner_faults``.
"""

from systems.faults.config import (
    FAULT_NAMES,
    RUNNER_FAULTS,
    SIGNAL_FAULTS,
    FaultConfig,
    FaultConfigError,
    FaultTypeError,
    schedule_rng,
)
from systems.faults.depth_faults import DepthSpikes, FrameDropper
from systems.faults.ft_spikes import FtSpikes
from systems.faults.insert import FAULT_PATHS, insert_faults
from systems.faults.plan_sabotage import PlanSabotage, sabotage_pose
from systems.faults.runner import apply_runner_faults, knock_out_part, slip_part

__all__ = ["FAULT_NAMES", "FAULT_PATHS", "RUNNER_FAULTS", "SIGNAL_FAULTS", "DepthSpikes",
           "FaultConfig", "FaultConfigError", "FaultTypeError", "FrameDropper", "FtSpikes",
           "PlanSabotage", "apply_runner_faults", "insert_faults", "knock_out_part",
           "sabotage_pose", "schedule_rng", "slip_part"]
