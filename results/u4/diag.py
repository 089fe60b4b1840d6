"""Per-attempt ground truth of unknown-objects trials, the campaign's trial (options of
run_trial, the loop of run_cell): ``PYTHONPATH=. python results/u4/diag.py OUT.jsonl SEED...``.
Per attempt: the held part, where G holds it in the part's frame (vs its COM), and the held
part's pose and speed at each phase change from DEPART on, and 1 s after the RETREAT.
Ground truth, for diagnosis only."""
import json
import sys

import numpy as np
from pydrake.systems.analysis import Simulator

from diagrams.campaign_trial import TrialSettings, cell_options_for
from diagrams.pile import part_body
from diagrams.station import build_cell
from systems.supervisor.state import EndReason, Phase


def part_kind(name):
    k = name.split("_", 2)[2]
    return k


def main(seed, max_time=90.0):
    opts = cell_options_for("unknown-objects", seed, TrialSettings())
    cell = build_cell(opts, None)
    sim = Simulator(cell.diagram)
    ctx = sim.get_mutable_context()
    pc = cell.plant.GetMyMutableContextFromRoot(ctx)
    sc = cell.supervisor.GetMyContextFromRoot(ctx)
    cell.sleeper.sleep_all(ctx)
    sim.Initialize()
    plant = cell.plant
    names = [plant.GetModelInstanceName(m) for m in cell.part_instances]
    bodies = dict(zip(names, [part_body(plant, m) for m in cell.part_instances]))

    def XWG():
        return plant.CalcRelativeTransform(pc, plant.world_frame(), cell.robot.gripper_frame)

    def info(n):
        b = bodies[n]
        X = plant.EvalBodyPoseInWorld(pc, b)
        V = plant.EvalBodySpatialVelocityInWorld(pc, b)
        X_OG = X.inverse() @ XWG()
        com = np.asarray(b.default_com())
        return {"p_WO": np.round(X.translation(), 4).tolist(),
                "Oz_W": np.round(X.rotation().matrix()[:, 2], 3).tolist(),
                "Ox_W": np.round(X.rotation().matrix()[:, 0], 3).tolist(),
                "v": round(float(np.linalg.norm(V.translational())), 3),
                "w": round(float(np.linalg.norm(V.rotational())), 2),
                "p_OG_mm": (1e3 * X_OG.translation()).round(1).tolist(),
                "p_OG_minus_com_mm": (1e3 * (X_OG.translation() - com)).round(1).tolist(),
                "Gx_O": X_OG.rotation().matrix()[:, 0].round(3).tolist()}

    t, period = 0.0, opts.sleep.period
    last = None
    rows, cur = [], None
    after_retreat = None
    while t < max_time - 1e-9:
        t = min(t + period, max_time)
        sim.AdvanceTo(t)
        cell.sleeper.update(ctx)
        s = cell.supervisor.get_state(sc)
        ph = s.phase
        if ph is not last:
            if ph is Phase.APPROACH:
                cur = {"seed": seed, "i": len(rows), "t": round(t, 2), "ph": []}
                rows.append(cur)
            if cur is not None:
                n = s.grasped_part
                e = {"phase": ph.value, "t": round(t, 2), "part": n}
                if n:
                    e.update(info(n))
                if ph is Phase.DEPART:
                    # nearest part to G at the grasp
                    pg = XWG().translation()
                    near = min(names, key=lambda m: np.linalg.norm(
                        plant.EvalBodyPoseInWorld(pc, bodies[m]).translation() - pg))
                    e["nearest"] = near
                    e["nearest_info"] = info(near)
                    e["X_WG"] = np.round(XWG().GetAsMatrix4(), 4).tolist()
                    e["opening_mm"] = round(1e3 * sum(j.get_translation(pc)
                                                       for j in cell.robot.jaw_joints), 1)
                if ph is Phase.TRANSFER and s.drop_shift is not None:
                    e["drop_shift_mm"] = (1e3 * np.asarray(s.drop_shift)).round(1).tolist()
                cur["ph"].append(e)
                if last is Phase.RETREAT or (last is Phase.ABORT):
                    after_retreat = (t + 1.0, cur, n)
            last = ph
        if after_retreat is not None and t >= after_retreat[0] - 1e-9:
            _, c, n = after_retreat
            if n:
                c["after_1s"] = info(n)
            after_retreat = None
        if s.end is not EndReason.RUNNING:
            break
    s = cell.supervisor.get_state(sc)
    for r, rec in zip(rows, s.records):
        r.update(success=rec.success, failure=rec.failure, part=rec.part)
    return rows


if __name__ == "__main__":
    out = sys.argv[1]
    with open(out, "a") as f:
        for sd in sys.argv[2:]:
            for r in main(int(sd)):
                f.write(json.dumps(r) + "\n")
            f.flush()
