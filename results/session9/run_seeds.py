"""Session 8's run_seeds.py plus planner overrides (session 9 experiments).

    EPS_P=0.010 python results/session9/run_seeds.py EXPERIMENT OUT.jsonl SEED [SEED ...]

EPS_P [m]: the outer grasps' epsilon_p (GRIPPER.epsilon_p, the minimum approach depth d_a
of a valid pose; default 0.015).  The other environment variables as in session 8's script
(PATCH, SUPCFG, STANDBY)."""

import dataclasses
import os
import runpy
import sys
from pathlib import Path

import diagrams.station as station

if os.environ.get("EPS_P"):
    station.GRIPPER = dataclasses.replace(station.GRIPPER, epsilon_p=float(os.environ["EPS_P"]))

sys.argv[0] = str(Path(__file__).parents[1] / "session8" / "run_seeds.py")
runpy.run_path(sys.argv[0], run_name="__main__")
