"""Diagnosis (session 13): what the jaws touch during the approaches of a trial.

    python results/session13/approach_contacts.py SEED [EXPERIMENT]

Runs the campaign's trial SEED (unknown-objects by default) through ``run_cell`` as the
campaign does, with a simulator monitor (it does not change the run) that, at every 2 ms
step while the supervisor is in an approach, prints each contact of a robot geometry
(hydroelastic and point) above 1 N: both geometries, the force and where, and G's
height.  At each phase or vision change it prints the parts' positions and the pending
plan; at each approach's start the jaw footprints of its pose (``jaw_report``); and each
closed cycle record.  The logs in this directory are its output."""

import sys
from pathlib import Path

import numpy as np
from pydrake.systems.framework import EventStatus

from systems.motion.kinematics import fk_gripper

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "session14"))
from watch import run_watched  # noqa: E402 (results/session14/watch.py)


def jaw_report(cell, snap) -> None:
    """The jaw footprints of the pose the approach follows, on the image it was planned
    from: per open jaw the pixels with lo <= |x_G| <= hi, |y_G| <= jaw_y / 2, the share
    that is invalid, and the highest valid surface there as a height above the jaw tips'
    planned end (approach_depth below the reference surface): > 0 is an obstacle in the
    image.  An approximation of ``systems.planner.evaluate``'s footprints: pixel offsets
    at the reference depth (the planner back-projects each pixel at its own depth)."""
    from models.specs import GRIPPER

    pose, D = snap.get("pose"), snap.get("pose_D")
    if pose is None or D is None:
        return
    intr = cell.planner._intrinsics
    xc, yc, z_ref = (float(x) for x in pose.p_CG)
    v, u = np.mgrid[0:D.shape[0], 0:D.shape[1]]
    dX = (u - intr.cx) * z_ref / intr.fx - xc
    dY = (v - intr.cy) * z_ref / intr.fy - yc
    c, s = np.cos(pose.phi), np.sin(pose.phi)
    xg, yg = c * dX + s * dY, -s * dX + c * dY
    lo = GRIPPER.opening_max / 2
    hi = lo + GRIPPER.jaw_size[0]
    strip = np.abs(yg) <= GRIPPER.jaw_size[1] / 2
    out = []
    for side in (+1, -1):
        fp = strip & (side * xg >= lo) & (side * xg <= hi)
        vals = D[fp]
        ok = np.isfinite(vals)
        above = (z_ref + pose.approach_depth - vals[ok].min()) if ok.any() else float("nan")
        out.append(f"jaw {'+' if side > 0 else '-'}x_G: {fp.sum()} px, "
                   f"{100 * (1 - ok.mean()):.0f} % invalid, highest valid surface "
                   f"{1e3 * above:.1f} mm above the tips' end")
    print(f"   plan (image of t={snap['pose_t']:.3f}): width {1e3 * pose.width:.1f} mm, "
          f"approach {1e3 * pose.approach_depth:.1f} of d_a {1e3 * pose.d_a:.1f} mm; "
          + "; ".join(out), flush=True)


def main(seed: int, experiment: str) -> None:
    snap: dict = {}
    last = [None, 0, None]

    def make_monitor(cell):
        plant = cell.plant
        parts = {int(i) for i in cell.part_instances}

        def monitor(ctx):
            state = cell.supervisor.get_state(cell.supervisor.GetMyContextFromRoot(ctx))
            t = ctx.get_time()
            if (state.phase, len(state.records), state.vision) != tuple(last):
                if len(state.records) != last[1]:
                    r = state.records[-1]
                    print(f"  record: success={r.success} failure={r.failure!r} "
                          f"part={r.part}")
                print(f"{t:.3f} {state.phase.value} vision={state.vision.value}", flush=True)
                pose = getattr(state.plan, "pose", None)
                if pose is not None:
                    print(f"   plan: p_CG {np.round(1e3 * pose.p_CG, 1)} mm, width "
                          f"{1e3 * pose.width:.1f} mm, d_a {1e3 * pose.approach_depth:.1f} mm, "
                          f"d_a {1e3 * pose.d_a:.1f}, score {pose.score:.4g}, X_WG p "
                          f"{np.round(1e3 * pose.X_WG.translation(), 1)} mm, x_G "
                          f"{np.round(pose.X_WG.rotation().matrix()[:, 0], 3)}")
                pc = plant.GetMyContextFromRoot(ctx)
                for inst in cell.part_instances:
                    body = plant.GetBodyByName(plant.GetModelInstanceName(inst), inst) \
                        if plant.HasBodyNamed(plant.GetModelInstanceName(inst), inst) else \
                        plant.get_body(plant.GetBodyIndices(inst)[0])
                    X = plant.EvalBodyPoseInWorld(pc, body)
                    print(f"     {plant.GetModelInstanceName(inst)} "
                          f"{np.round(1e3 * X.translation(), 1)}")
                last[:] = [state.phase, len(state.records), state.vision]
            if state.vision.value == "plan" and snap.get("seq") != state.plan_request:
                planner = cell.planner
                pctx = planner.GetMyContextFromRoot(ctx)
                img = planner.get_input_port(0).Eval(pctx)
                snap.update(seq=state.plan_request, D=np.array(img.data, dtype=float)[:, :, 0],
                            X_WC=planner.get_X_WC_input_port().Eval(pctx), t=t)
            pose = getattr(state.plan, "pose", None)
            if pose is not None and pose is not snap.get("pose"):
                snap.update(pose=pose, pose_D=snap.get("D"), pose_t=snap.get("t", 0.0))
            if state.phase.value == "approach" and snap.get("reported") != state.grasp_plan.seq:
                snap["reported"] = state.grasp_plan.seq
                jaw_report(cell, snap)
            if state.phase.value != "approach":
                return EventStatus.Succeeded()
            pc = plant.GetMyContextFromRoot(ctx)
            query = plant.get_geometry_query_input_port().Eval(pc)
            inspector = query.inspector()

            def name(gid):
                body = plant.GetBodyFromFrameId(inspector.GetFrameId(gid))
                return body, f"{body.name()}::{inspector.GetName(gid)}"

            z = fk_gripper(plant.GetPositions(pc, cell.robot.rx60)[:6])[2, 3]
            res = plant.get_contact_results_output_port().Eval(pc)
            rows = []
            for i in range(res.num_hydroelastic_contacts()):
                info = res.hydroelastic_contact_info(i)
                surf = info.contact_surface()
                rows.append(((surf.id_M(), surf.id_N()),
                             float(np.linalg.norm(info.F_Ac_W().translational())),
                             surf.centroid()))
            for i in range(res.num_point_pair_contacts()):
                info = res.point_pair_contact_info(i)
                pp = info.point_pair()
                rows.append(((pp.id_A, pp.id_B), float(np.linalg.norm(info.contact_force())),
                             info.contact_point()))
            for ids, f, p in rows:
                (b1, n1), (b2, n2) = name(ids[0]), name(ids[1])
                robot = [int(b.model_instance()) not in parts and "bin" not in n
                         and "floor" not in n for b, n in ((b1, n1), (b2, n2))]
                if f > 1.0 and any(robot):
                    print(f"   {t:.3f} z_G={z:.4f} {n1} | {n2}  {f:.1f} N at "
                          f"{np.round(1e3 * np.asarray(p), 1)} mm", flush=True)
            return EventStatus.Succeeded()

        return monitor

    print("end", run_watched(experiment, seed, make_monitor).state.end.value)


if __name__ == "__main__":
    main(int(sys.argv[1]), sys.argv[2] if len(sys.argv) > 2 else "unknown-objects")
