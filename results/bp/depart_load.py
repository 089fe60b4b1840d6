"""The load the F/T sensor carries at the depart's end (arm at rest; the supervisor's
drop_shift_from_wrench reads the same wrench) against one rod's weight, and which parts are
off the pile then (ground truth, log only): is more than one rod lifted?

    python results/bp/depart_load.py 7 23 0 1 2
    python results/bp/depart_load.py --max-time 2.0 $(seq 0 49)   # the first depart only

The cell's entangled check (station.ENTANGLED_CHECK) is turned off here, so that every
depart's load is logged (with it on, an entangled depart aborts before the wrench is read
for the drop shift).
"""
import json
import sys

import numpy as np
from pydrake.multibody.tree import ModelInstanceIndex

import diagrams.station as station
import systems.supervisor.logic as logic
from benchmarks.binpick_phi import run_monitored_trial
from benchmarks.binpick_plans import _Context
from diagrams.campaign_trial import TrialSettings
from diagrams.pile import part_body

G = 9.81
station.ENTANGLED_CHECK = False
orig = logic.drop_shift_from_wrench
args = sys.argv[1:]
settings = TrialSettings()
if args and args[0] == "--max-time":
    settings, args = TrialSettings(max_time=float(args[1])), args[2:]
for seed in map(int, args):
    mon, rows = _Context(), []

    def drop(wrench_ref, inp, mon=mon, rows=rows):
        if wrench_ref is not None:
            dF = np.asarray(inp.f_S, float) - wrench_ref[:3]
            plant = mon.cell.plant
            pc = plant.GetMyContextFromRoot(mon.ctx)
            z = {}
            for m in range(plant.num_model_instances()):
                name = plant.GetModelInstanceName(ModelInstanceIndex(m))
                if name.startswith("part_"):
                    z[name[5:7]] = round(1e3 * plant.EvalBodyPoseInWorld(
                        pc, part_body(plant, ModelInstanceIndex(m))).translation()[2])
            rows.append({"t": round(inp.t, 3), "load_kg": round(float(np.linalg.norm(dF)) / G, 4),
                         "z_W_mm": z})
        return orig(wrench_ref, inp)

    logic.drop_shift_from_wrench = drop
    run_ = run_monitored_trial(seed, mon, settings)
    logic.drop_shift_from_wrench = orig
    print(json.dumps({"seed": seed, "failures": [r.failure for r in run_.state.records],
                      "departs": rows}), flush=True)
