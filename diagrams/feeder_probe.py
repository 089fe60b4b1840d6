"""``python -m diagrams.feeder_probe``: how the part meets the feeder, every 2 ms.

Runs the cell like ``python -m diagrams.cell`` (same options) and writes one JSON line per
2 ms control cycle from the SKLD switch to the end of the retreat (20 ms steps otherwise,
not logged): the phase, the jaw opening, the part's pose against its place target
(``dpos_mm`` in the target frame, ``drpy_deg``), how it turned and moved in the jaws since
the estimate (``drift_*``), G against its commanded place pose and the estimated grasp
against the true one (``G_err_mm``, ``pGO_err_mm``), the velocities of the part and of G,
and every contact of the part with the geometry it touches (names and force in the world,
N).  Ground truth, for diagnosis only.  Stepping in 2 ms chunks changes when the runner's
checks happen, so a run is a close sibling of the ``diagrams.cell`` run, not a replay.
"""
import json
import math

import numpy as np
from pydrake.systems.analysis import Simulator

from diagrams.cell import make_parser
from diagrams.cell_run import _unload_feeder, options_from_args
from diagrams.pile import part_body
from diagrams.robot_plant import jaw_opening
from diagrams.station import build_cell
from models.parts import PART_LIBRARY
from systems.motion.primitives import place_pose_from_grasp
from systems.supervisor.logic import canonical_X_GO
from systems.supervisor.state import EndReason, Phase


def rpy(R):
    yaw = math.atan2(R[1, 0], R[0, 0])
    pitch = math.asin(-max(-1, min(1, R[2, 0])))
    roll = math.atan2(R[2, 1], R[2, 2])
    return np.degrees([roll, pitch, yaw])


def main():
    p = make_parser()
    p.prog = "python -m diagrams.feeder_probe"
    p.description = __doc__
    p.add_argument("--log", default="feeder_probe.jsonl", help="JSON-lines output file")
    args = p.parse_args()
    options = options_from_args(args)
    cell = build_cell(options, None)
    sim = Simulator(cell.diagram)
    ctx = sim.get_mutable_context()
    pc = cell.plant.GetMyMutableContextFromRoot(ctx)
    sc = cell.supervisor.GetMyContextFromRoot(ctx)
    cell.sleeper.sleep_all(ctx)
    sim.Initialize()
    plant = cell.plant
    inspector = plant.get_geometry_query_input_port().Eval(pc).inspector()
    p_OC = np.asarray(PART_LIBRARY["piston_rod"].p_OBcm, dtype=float)  # as the supervisor
    shelved, rejected = set(), set()
    out = open(args.log, "w")
    t = 0.0
    next_chunk = 0.1
    fine = (Phase.PLACE, Phase.RELEASE, Phase.RETREAT)
    while t < args.max_time:
        s = cell.supervisor.get_state(sc)
        dt = 0.002 if (s.phase in fine or (s.phase is Phase.TRANSFER and s.switched)) else 0.02
        t += dt
        sim.AdvanceTo(t)
        cell.sleeper.update(ctx)
        s = cell.supervisor.get_state(sc)
        if t >= next_chunk - 1e-9:
            next_chunk += 0.1
            _unload_feeder(cell, pc, s, shelved, rejected)
        if s.end is not EndReason.RUNNING:
            break
        if dt > 0.003 or not s.grasped_part:
            continue
        m = plant.GetModelInstanceByName(s.grasped_part)
        body = part_body(plant, m)
        X_WO = body.EvalPoseInWorld(pc).GetAsMatrix4()
        X_WG = plant.CalcRelativeTransform(pc, plant.world_frame(),
                                           cell.robot.gripper_frame).GetAsMatrix4()
        rec = {"t": round(t, 4), "phase": s.phase.value, "cycle": len(s.records),
               "part": s.grasped_part, "jaw": jaw_opening(plant, pc, cell.robot)}
        if s.place_target is not None:
            tgt = s.place_target
            d = X_WO[:3, 3] - tgt[:3, 3]
            rec["dpos_mm"] = (1e3 * (tgt[:3, :3].T @ d)).round(2).tolist()
            rec["drpy_deg"] = rpy(tgt[:3, :3].T @ X_WO[:3, :3]).round(2).tolist()
        X_GO = np.linalg.inv(X_WG) @ X_WO
        if s.X_GO_true_est is not None:
            X0 = s.X_GO_true_est
            rec["drift_rpy_deg"] = rpy(X0[:3, :3].T @ X_GO[:3, :3]).round(2).tolist()
            rec["drift_mm"] = (1e3 * (X_GO[:3, 3] - X0[:3, 3])).round(2).tolist()
        if s.X_GO_est is not None and s.place_target is not None:
            Xc = canonical_X_GO(s.X_GO_est, p_OC)
            X_WG_cmd = place_pose_from_grasp(s.place_target, Xc)
            rec["G_err_mm"] = (1e3 * (X_WG[:3, 3] - X_WG_cmd[:3, 3])).round(2).tolist()
            rec["pGO_err_mm"] = (1e3 * (X_GO[:3, 3] - Xc[:3, 3])).round(2).tolist()
            dp = s.X_GO_true_est[:3, 3] - Xc[:3, 3]
            rec["pGO_err_at_est_mm"] = (1e3 * dp).round(2).tolist()
        if s.X_GO_est is not None:
            Xe = s.X_GO_est
            rec["est_err_rpy_deg"] = rpy(Xe[:3, :3].T @ X_GO[:3, :3]).round(2).tolist()
        vel = plant.EvalBodySpatialVelocityInWorld(pc, body)
        rec["v_mm_s"] = (1e3 * vel.translational()).round(1).tolist()
        vG = plant.EvalBodySpatialVelocityInWorld(pc, cell.robot.gripper_frame.body())
        rec["vG_mm_s"] = (1e3 * vG.translational()).round(1).tolist()
        cr = plant.get_contact_results_output_port().Eval(pc)
        contacts = []
        for i in range(cr.num_hydroelastic_contacts()):
            info = cr.hydroelastic_contact_info(i)
            cs = info.contact_surface()
            a, b = inspector.GetName(cs.id_M()), inspector.GetName(cs.id_N())
            if s.grasped_part in a or s.grasped_part in b:
                f = info.F_Ac_W().translational()
                contacts.append([a.split("::")[-1], b.split("::")[-1],
                                 np.round(f, 2).tolist()])
        for i in range(cr.num_point_pair_contacts()):
            info = cr.point_pair_contact_info(i)
            pp = info.point_pair()
            a, b = inspector.GetName(pp.id_A), inspector.GetName(pp.id_B)
            if s.grasped_part in a or s.grasped_part in b:
                contacts.append([a.split("::")[-1], b.split("::")[-1],
                                 np.round(info.contact_force(), 2).tolist(), "pp"])
        rec["contacts"] = contacts
        out.write(json.dumps(rec) + "\n")
    out.close()
    for c in s.records:  # index, part, destination, success, failure, errors, drift
        print(c.index, c.part, c.destination, c.success, c.failure,
              round(c.placement_error_mm, 2), round(c.placement_angle_error_deg, 2),
              "ang_err", round(c.angle_error_deg, 2), "drift", round(c.grasp_drift_deg, 2),
              round(c.grasp_drift_mm, 2))


if __name__ == "__main__":
    main()
