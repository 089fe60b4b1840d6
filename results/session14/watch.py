"""Run a campaign trial as the campaign does, with a simulator monitor that only reads
(the diagnosis scripts of sessions 13-14 share it)."""

import diagrams.cell_run as cr
from diagrams.campaign_trial import TrialSettings, cell_options_for


def run_watched(experiment: str, seed: int, make_monitor):
    """Trial SEED of EXPERIMENT with ``simulator.set_monitor(make_monitor(cell))``; the
    cell run's result."""
    start = cr.start_cell

    def start_and_watch(*args, **kwargs):
        cell, simulator, root = start(*args, **kwargs)
        simulator.set_monitor(make_monitor(cell))
        return cell, simulator, root

    cr.start_cell = start_and_watch
    try:
        return cr.run_cell(cell_options_for(experiment, seed, TrialSettings()), None,
                           max_time=TrialSettings().max_time, record=False)
    finally:
        cr.start_cell = start
