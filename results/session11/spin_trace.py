"""Diagnosis (session 11): the fastest-spinning body of an unknown-objects trial every 0.1 s.

    python results/session11/spin_trace.py SEED

Runs the campaign's trial SEED through ``run_cell`` (as the campaign does) and prints each
phase change and, every 0.1 s, the body with the largest angular speed when it exceeds
20 rad/s.  At 06af7a5 seed 15 showed a steel shaft thrown onto the floor spinning up to
3e22 rad/s before the poses went NaN; since edbc597 the shaft is retired at 5.6 s."""

import sys

import numpy as np
from pydrake.multibody.tree import BodyIndex

import diagrams.cell_run as cr
from diagrams.campaign_trial import TrialSettings, cell_options_for


def main(seed: int) -> None:
    options = cell_options_for("unknown-objects", seed, TrialSettings())
    holder = {}
    start = cr.start_cell

    def start_and_keep(*args, **kwargs):
        holder["run"] = start(*args, **kwargs)
        return holder["run"]

    cr.start_cell = start_and_keep
    last = [None]

    def progress(t, state):
        cell, _, ctx = holder["run"]
        plant = cell.plant
        pc = plant.GetMyContextFromRoot(ctx)
        if state.phase != last[0]:
            print(round(t, 2), state.phase, len(state.records), flush=True)
            last[0] = state.phase
        speeds = [(float(np.linalg.norm(plant.EvalBodySpatialVelocityInWorld(
            pc, plant.get_body(BodyIndex(b))).rotational())), plant.get_body(BodyIndex(b)).name())
            for b in range(plant.num_bodies())]
        w, name = max(speeds)
        if w > 20.0:
            print(round(t, 2), f"fastest {name} {w:.3g} rad/s", flush=True)

    try:
        run = cr.run_cell(options, None, max_time=TrialSettings().max_time, progress=progress,
                          record=False)
        print("end", run.state.end.value, "floor parts", run.floor_parts)
    except RuntimeError as error:
        print("FAIL", str(error)[:100])


if __name__ == "__main__":
    main(int(sys.argv[1]))
