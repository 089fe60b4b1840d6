"""Diagnosis (session 8): which bodies touch a part, and how hard, every 20 ms.

    python results/session8/contact_trace.py SEED PART T0 T1

Unknown-objects trial SEED (the campaign's options, standby off: session 7's motion), from
T0 to T1 [s]: the supervisor phase and, per body pair involving PART (a substring of its
model instance name), the summed contact force [N] (point pairs and hydroelastic patches).
"""

import dataclasses
import sys

import numpy as np

from diagrams.campaign_trial import TrialSettings, cell_options_for
from diagrams.cell_run import start_cell


def main() -> None:
    seed, part = int(sys.argv[1]), sys.argv[2]
    t0, t1 = float(sys.argv[3]), float(sys.argv[4])
    options = dataclasses.replace(cell_options_for("unknown-objects", seed, TrialSettings()),
                                  standby=False)
    cell, sim, ctx = start_cell(options)
    plant = cell.plant
    pctx = plant.GetMyContextFromRoot(ctx)
    sup = cell.supervisor
    sc = sup.GetMyContextFromRoot(ctx)

    def instance(body_index) -> str:
        return plant.GetModelInstanceName(plant.get_body(body_index).model_instance())

    def body_of(geometry_id, inspector) -> str:
        return instance(plant.GetBodyFromFrameId(inspector.GetFrameId(geometry_id)).index())

    t, next_print = 0.0, t0
    while t < t1:
        t += options.sleep.period
        sim.AdvanceTo(t)
        cell.sleeper.update(ctx)
        if t + 1e-9 < next_print:
            continue
        next_print += 0.02
        results = plant.get_contact_results_output_port().Eval(pctx)
        inspector = plant.get_geometry_query_input_port().Eval(pctx).inspector()
        pairs: dict[tuple[str, str], float] = {}
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            key = tuple(sorted((instance(info.bodyA_index()), instance(info.bodyB_index()))))
            pairs[key] = pairs.get(key, 0.0) + float(np.linalg.norm(info.contact_force()))
        for i in range(results.num_hydroelastic_contacts()):
            info = results.hydroelastic_contact_info(i)
            surface = info.contact_surface()
            key = tuple(sorted((body_of(surface.id_M(), inspector),
                                body_of(surface.id_N(), inspector))))
            force = float(np.linalg.norm(info.F_Ac_W().translational()))
            pairs[key] = pairs.get(key, 0.0) + force
        shown = {f"{a}<->{b}": round(f, 2) for (a, b), f in pairs.items() if part in a + b}
        print(f"t={t:.3f} {sup.get_state(sc).phase.value:9s} {shown}", flush=True)


if __name__ == "__main__":
    main()
