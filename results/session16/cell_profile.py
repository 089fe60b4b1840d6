"""cProfile of one bin-picking trial (seed 0) for SIM simulated seconds, the 30 functions
with the most own time (C++ time counts to the Python caller: ``run_cell`` holds
``Simulator.AdvanceTo``):

    PYTHONPATH=. python results/session16/cell_profile.py 5.0
"""

import cProfile
import pstats
import sys

from diagrams.campaign_trial import TrialSettings, cell_options_for
from diagrams.cell_run import run_cell

options = cell_options_for("bin-picking", 0, TrialSettings())
profile = cProfile.Profile()
profile.enable()
run_cell(options, None, max_time=float(sys.argv[1]), record=False)
profile.disable()
pstats.Stats(profile).sort_stats("tottime").print_stats(30)
