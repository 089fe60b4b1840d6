"""Session 26 probe: the rods' poses in an unknown-objects trial (rod pile) at given
times, with and without ring meshes: origin [mm], the rod axis' tilt from horizontal and
the angle about its own axis [deg], and whether the sleeper has it asleep; and the
planner's latest result (status, the verdicts of its hypotheses).

    python results/session26/probes/rod_poses.py SEED T1 [T2 ...]
"""

import collections
import dataclasses
import sys

import numpy as np

from diagrams.campaign_trial import TrialSettings, cell_options_for
from diagrams.cell_run import start_cell
from diagrams.station import part_body


def poses(seed: int, times: list[float], ring: bool) -> None:
    options = cell_options_for("unknown-objects", seed, TrialSettings(ring_meshes=ring))
    options = dataclasses.replace(options, ring_meshes=ring)
    cell, sim, ctx = start_cell(options)
    plant = cell.plant
    pc = plant.GetMyMutableContextFromRoot(ctx)
    t = 0.0
    for t_end in times:
        while t < t_end - 1e-9:
            t = round(t + options.sleep.period, 9)
            sim.AdvanceTo(t)
            cell.sleeper.update(ctx)
        print(f"ring={ring} t={t}")
        for i, m in enumerate(cell.part_instances):
            X = plant.EvalBodyPoseInWorld(pc, part_body(plant, m))
            R = X.rotation().matrix()
            tilt = np.degrees(np.arcsin(np.clip(abs(R[2, 0]), 0, 1)))  # body x = rod axis
            roll = np.degrees(np.arctan2(R[2, 1], R[2, 2]))
            p = 1e3 * X.translation()
            print(f"  {plant.GetModelInstanceName(m)}: p=({p[0]:7.1f},{p[1]:7.1f},{p[2]:6.1f}) "
                  f"tilt {tilt:5.1f} roll {roll:7.1f} asleep {bool(cell.sleeper.asleep[i])}")
        result = cell.planner.latest_result(
            cell.planner.GetMyContextFromRoot(ctx))
        verdicts = collections.Counter(h.verdict.value for h in result.hypotheses)
        print(f"  planner: request {result.request_seq} {result.status.value} "
              f"{result.message!r} {dict(verdicts)}")
        for h in result.hypotheses:
            print(f"    ({h.u:6.1f},{h.v:6.1f}) score {1e3 * h.score:6.1f} mm "
                  f"d_a {1e3 * h.d_a:6.1f} mm {h.verdict.value}")


if __name__ == "__main__":
    seed, times = int(sys.argv[1]), [float(x) for x in sys.argv[2:]]
    for ring in (False, True):
        poses(seed, times, ring)
