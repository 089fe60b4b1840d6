"""Diagnosis (session 14): what the held part touches after the grasp.

    python results/session14/held_contacts.py SEED [EXPERIMENT] [EVERY]

Runs the campaign's trial SEED (unknown-objects by default) as the campaign does, with a
simulator monitor (it does not change the run) that, every EVERY (default 10) steps while
the supervisor is in grasp, depart, transfer or place, prints G's height, every contact
above 0.5 N of a part that touches a jaw (the held parts) with anything that is not a
jaw, and the held parts' positions in G.  Each phase change and closed record is printed."""

import sys

import numpy as np
from pydrake.systems.framework import EventStatus
from watch import run_watched  # (this directory: the script's own, first on sys.path)

from systems.motion.kinematics import fk_gripper

PHASES = ("grasp", "depart", "transfer", "place")


def main(seed: int, experiment: str, every: int) -> None:
    last = [None, 0]
    count = [0]

    def make_monitor(cell):
        plant = cell.plant
        parts = {int(i) for i in cell.part_instances}

        def monitor(ctx):
            state = cell.supervisor.get_state(cell.supervisor.GetMyContextFromRoot(ctx))
            t = ctx.get_time()
            if (state.phase, len(state.records)) != tuple(last):
                if len(state.records) != last[1]:
                    r = state.records[-1]
                    print(f"  record: success={r.success} failure={r.failure!r} part={r.part}")
                print(f"{t:.3f} {state.phase.value}", flush=True)
                last[:] = [state.phase, len(state.records)]
                count[0] = 0
            if state.phase.value not in PHASES:
                return EventStatus.Succeeded()
            count[0] += 1
            if count[0] % every:
                return EventStatus.Succeeded()
            pc = plant.GetMyContextFromRoot(ctx)
            inspector = plant.get_geometry_query_input_port().Eval(pc).inspector()

            def body_of(gid):
                return plant.GetBodyFromFrameId(inspector.GetFrameId(gid))

            X_WG = fk_gripper(plant.GetPositions(pc, cell.robot.rx60)[:6])
            res = plant.get_contact_results_output_port().Eval(pc)
            rows = []
            for i in range(res.num_hydroelastic_contacts()):
                info = res.hydroelastic_contact_info(i)
                s = info.contact_surface()
                rows.append((body_of(s.id_M()), body_of(s.id_N()),
                             float(np.linalg.norm(info.F_Ac_W().translational())), s.centroid()))
            for i in range(res.num_point_pair_contacts()):
                info = res.point_pair_contact_info(i)
                pp = info.point_pair()
                rows.append((body_of(pp.id_A), body_of(pp.id_B),
                             float(np.linalg.norm(info.contact_force())), info.contact_point()))

            def is_part(b):
                return int(b.model_instance()) in parts

            def is_jaw(b):
                return "jaw" in b.name() or "finger" in b.name()

            held = {b.index(): b for r in rows for b, o in ((r[0], r[1]), (r[1], r[0]))
                    if is_part(b) and is_jaw(o) and r[2] > 0.5}
            line = f"   {t:.3f} z_G={X_WG[2, 3]:.3f}"
            for b in held.values():
                X = plant.EvalBodyPoseInWorld(pc, b)
                p_G = X_WG[:3, :3].T @ (X.translation() - X_WG[:3, 3])
                line += f" | held {plant.GetModelInstanceName(b.model_instance())} " \
                        f"p_G {np.round(1e3 * p_G, 1)}"
            print(line, flush=True)
            for b1, b2, f, p in rows:
                if f <= 0.5:
                    continue
                if (b1.index() in held and not is_jaw(b2)) or \
                        (b2.index() in held and not is_jaw(b1)):
                    n1 = plant.GetModelInstanceName(b1.model_instance()) + "::" + b1.name()
                    n2 = plant.GetModelInstanceName(b2.model_instance()) + "::" + b2.name()
                    print(f"      {n1} | {n2} {f:.2f} N at {np.round(1e3 * np.asarray(p), 1)}")
            return EventStatus.Succeeded()

        return monitor

    print("end", run_watched(experiment, seed, make_monitor).state.end.value)


if __name__ == "__main__":
    main(int(sys.argv[1]), sys.argv[2] if len(sys.argv) > 2 else "unknown-objects",
         int(sys.argv[3]) if len(sys.argv) > 3 else 10)
