"""An unknown-objects trial run to its SAP failure, and the plant's state there:

    PYTHONPATH=WORKTREE python results/session18/sap_state.py [SEED]   (default 72)

Prints the error, then each model instance's positions, velocities and actuation."""

import sys

import numpy as np
from capture import captured_cell  # (this directory)
from pydrake.multibody.tree import ModelInstanceIndex

import diagrams.cell_run as cell_run
from diagrams.campaign_trial import TrialSettings, cell_options_for


def main(seed: int) -> None:
    settings = TrialSettings(n_parts=6)
    options = cell_options_for("unknown-objects", seed, settings)
    with captured_cell() as cap:
        try:
            cell_run.run_cell(options, None, max_time=settings.max_time, record=False)
            print("no error")
        except RuntimeError as error:
            print("error:", str(error)[:200])
    plant = cap["cell"].plant
    pc = plant.GetMyContextFromRoot(cap["ctx"])
    np.set_printoptions(precision=4, suppress=True, linewidth=200)
    print("t", cap["ctx"].get_time())
    for i in range(plant.num_model_instances()):
        m = ModelInstanceIndex(i)
        if plant.num_velocities(m) == 0:
            continue
        print(plant.GetModelInstanceName(m), "q", plant.GetPositions(pc, m),
              "v", plant.GetVelocities(pc, m))
        if plant.num_actuated_dofs(m) > 0:
            print("   u", plant.get_actuation_input_port(m).Eval(pc))


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 72)
