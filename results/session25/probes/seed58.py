"""Session 25 probe: bin picking seed 58 with ring meshes (``--set ring_meshes=true``)
misplaced its rods.  Runs the trial's cell (``cell_options_for``) with a probe every 0.1 s
that prints the supervisor's phase and each rod's height above the bin floor and speed,
until the first attempt's record is closed.

    python results/session25/probes/seed58.py [ring|default]
"""

import sys

import numpy as np

from diagrams.campaign_trial import TrialSettings, cell_options_for
from diagrams.cell_run import run_cell
from diagrams.pile import part_body
from models.bins import bin_interior_bounds

KIND = sys.argv[1] if len(sys.argv) > 1 else "ring"
settings = TrialSettings(cell_set=("ring_meshes=true",) if KIND == "ring" else ())
floor = bin_interior_bounds()[0][2]


def probe(t, cell, ctx):
    plant = cell.plant
    pc = plant.GetMyContextFromRoot(ctx)
    st = cell.supervisor.get_state(cell.supervisor.GetMyContextFromRoot(ctx))
    rows = []
    for m in cell.part_instances:
        b = part_body(plant, m)
        z = plant.EvalBodyPoseInWorld(pc, b).translation()[2] - floor
        v = np.linalg.norm(plant.EvalBodySpatialVelocityInWorld(pc, b).translational())
        rows.append(f"{1e3 * z:6.1f}mm/{v:5.2f}")
    print(f"t={t:5.2f} {st.phase.value:9s} records {len(st.records)} | " + " ".join(rows),
          flush=True)
    if len(st.records) >= 2:
        raise SystemExit(0)


run_cell(cell_options_for("bin-picking", 58, settings), None, max_time=20.0, record=False,
         probe=probe)
