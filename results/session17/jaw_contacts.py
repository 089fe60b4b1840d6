"""The jaws' hydroelastic contacts before unknown-objects seed 72's SAP divergence (3 MPa
pads). Run it from a worktree with pads_3e6.patch applied:

    PYTHONPATH=WORKTREE python results/session17/jaw_contacts.py

The run loop is run_cell's up to 1.6 s (the part sleeper updated every 0.1 s), then
plain steps. At each time it prints the jaw joints' positions [m] and, for each jaw-part
contact surface, the two geometries, the polygon count, the force [N] and the area [mm^2]."""

import numpy as np
from pydrake.geometry import SceneGraph

from diagrams.campaign_trial import TrialSettings, cell_options_for
from diagrams.cell_run import start_cell

TIMES = (1.61, 1.62, 1.63, 1.632, 1.634, 1.636, 1.637, 1.64)


def main() -> None:
    options = cell_options_for("unknown-objects", 72, TrialSettings(n_parts=6))
    cell, simulator, context = start_cell(options, None, record=False)
    plant = cell.plant
    plant_context = plant.GetMyContextFromRoot(context)
    # the plant's SceneGraph (the Kinect's render-only one comes later)
    scene_graph = next(s for s in cell.diagram.GetSystems() if isinstance(s, SceneGraph))
    inspector = scene_graph.model_inspector()
    gripper = plant.GetModelInstanceByName("gripper")
    for k in range(1, 17):  # as diagrams.cell_run.run_cell: 0.1 s chunks, the sleeper after each
        simulator.AdvanceTo(0.1 * k)
        cell.sleeper.update(context)
    for t in TIMES:
        try:
            simulator.AdvanceTo(t)
        except RuntimeError as error:
            print(f"{t}: {str(error)[:100]}")
            break
        results = plant.get_contact_results_output_port().Eval(plant_context)
        rows = []
        for i in range(results.num_hydroelastic_contacts()):
            info = results.hydroelastic_contact_info(i)
            surface = info.contact_surface()
            names = [inspector.GetName(g) for g in (surface.id_M(), surface.id_N())]
            if any("jaw" in n for n in names):
                force = float(np.linalg.norm(info.F_Ac_W().translational()))
                rows.append((names, surface.num_faces(), round(force, 1),
                             round(surface.total_area() * 1e6, 1)))
        print(t, "jaws", np.round(plant.GetPositions(plant_context, gripper), 4), rows)


if __name__ == "__main__":
    main()
