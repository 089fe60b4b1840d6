"""Diagnosis of bin picking's collisions on approach (B6): what the jaws hit.

``python -m benchmarks.binpick_approach --seeds 5 11 --out DIR`` runs the campaign's own
bin-picking trials (``benchmarks.binpick_phi.run_monitored_trial``: bit-identical) and
samples every approach at 2 ms: the F/T force change the supervisor tests
(|f_S - f_ref|), which approach segment is active (to the pre-grasp pose or down), the
gripper's height, and the plant's contacts on the gripper's bodies (which body, what it
touches, the force).  One JSON line per approach (``approach.jsonl``).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from benchmarks.binpick_phi import run_monitored_trial
from diagrams.campaign_trial import TrialSettings
from systems.supervisor.state import Phase


class ApproachRecorder:
    def __init__(self):
        self.cell = None
        self.approaches: list[dict] = []
        self._cur = None
        self.holds: dict[int, list[dict]] = {}
        self._hold_key, self._hold_t = None, -1.0

    def _contacts(self, ctx):
        plant = self.cell.plant
        pc = plant.GetMyContextFromRoot(ctx)
        res = plant.get_contact_results_output_port().Eval(pc)
        inspector = self.cell.plant.get_geometry_query_input_port().Eval(pc).inspector()
        grip = {int(b) for m in (self.cell.robot.gripper, self.cell.robot.rx60)
                for b in plant.GetBodyIndices(m)}
        out = []

        def body_name(b):
            body = plant.get_body(b)
            return f"{plant.GetModelInstanceName(body.model_instance())}/{body.name()}"

        for i in range(res.num_point_pair_contacts()):
            c = res.point_pair_contact_info(i)
            a, b = c.bodyA_index(), c.bodyB_index()
            if int(a) in grip or int(b) in grip:
                out.append({"kind": "point", "A": body_name(a), "B": body_name(b),
                            "f": float(np.linalg.norm(c.contact_force())),
                            "p": c.contact_point().tolist()})
        for i in range(res.num_hydroelastic_contacts()):
            c = res.hydroelastic_contact_info(i)
            ga, gb = c.contact_surface().id_M(), c.contact_surface().id_N()
            a = plant.GetBodyFromFrameId(inspector.GetFrameId(ga)).index()
            b = plant.GetBodyFromFrameId(inspector.GetFrameId(gb)).index()
            if int(a) in grip or int(b) in grip:
                out.append({"kind": "hydro", "A": body_name(a), "B": body_name(b),
                            "f": float(np.linalg.norm(c.F_Ac_W().translational())),
                            "p": c.contact_surface().centroid().tolist()})
        return out

    def _X_WO(self, pc, name):
        from diagrams.pile import part_body

        plant = self.cell.plant
        return plant.EvalBodyPoseInWorld(
            pc, part_body(plant, plant.GetModelInstanceByName(name)))

    def _in_parts(self, pc, contacts):
        """Each contact point in the frame O of the part it touches [mm]."""
        out = []
        for c in contacts:
            for side in ("A", "B"):
                name = c[side].split("/")[0]
                if name.startswith("part_"):
                    p_O = self._X_WO(pc, name).inverse() @ np.asarray(c["p"])
                    out.append({"part": name, "p_O_mm": (1e3 * p_O).round(1).tolist(),
                                "jaw": c["B" if side == "A" else "A"]})
                elif "bin" in name:
                    out.append({"part": name, "p_W": c["p"],
                                "jaw": c["B" if side == "A" else "A"]})
        return out

    def _plan_in_parts(self, pc, sup):
        """The planned grasp point (jaw-tip centre) in the frame O of the nearest parts [mm]."""
        if sup.grasp_plan.X_WG is None:
            return None
        p = np.asarray(sup.grasp_plan.X_WG)[:3, 3]
        rows = []
        for name in self._parts():
            X = self._X_WO(pc, name)
            p_O = X.inverse() @ p
            rows.append((float(np.linalg.norm(p_O[:2])), name, (1e3 * p_O).round(1).tolist(),
                         float(np.degrees(np.arccos(np.clip(X.rotation().matrix()[2, 2],
                                                            -1, 1))))))
        rows.sort()
        return [{"part": n, "p_O_mm": q, "tilt_deg": round(tl, 1)} for _, n, q, tl in rows[:2]]

    def _tracking(self, pc, sup):
        """The true G against the planned grasp's line, in the planned G frame [mm], and
        the jaws' joint positions [mm]."""
        robot = self.cell.robot
        X_WG = robot.gripper_frame.CalcPoseInWorld(pc).GetAsMatrix4()
        out = {"jaws_mm": [1e3 * float(j.get_translation(pc)) for j in robot.jaw_joints]}
        if sup.grasp_plan.X_WG is not None:
            P = np.asarray(sup.grasp_plan.X_WG)
            e = P[:3, :3].T @ (X_WG[:3, 3] - P[:3, 3])
            R = P[:3, :3].T @ X_WG[:3, :3]
            out["p_PG_mm"] = (1e3 * e).round(2).tolist()
            out["yaw_PG_deg"] = round(float(np.degrees(np.arctan2(R[1, 0], R[0, 0]))), 2)
        return out

    def _parts(self):
        plant = self.cell.plant
        return [plant.GetModelInstanceName(m) for m in self.cell.part_instances]

    def _grasp_row(self, root_context, sup, t):
        """The held rod in G (truth): p_GO [mm], bore axis tilt about x_G / y_G [deg], the
        jaw tips' depth below the ring's top face along z_O [mm], the jaw opening [mm]."""
        plant, robot = self.cell.plant, self.cell.robot
        pc = plant.GetMyContextFromRoot(root_context)
        row = {"t": round(t, 4), "phase": sup.phase.value,
               "opening_mm": 1e3 * float(sum(j.get_translation(pc) for j in robot.jaw_joints))}
        part = sup.grasped_part
        if not part:
            return row
        X_WG = robot.gripper_frame.CalcPoseInWorld(pc)
        X_GO = (X_WG.inverse() @ self._X_WO(pc, part)).GetAsMatrix4()
        R = X_GO[:3, :3]
        z = R[:, 2] if R[2, 2] >= 0 else -R[:, 2]
        # G's origin (the tips' centre) in O: its z_O against the ring's half thickness
        p_OG = -R.T @ X_GO[:3, 3]
        row.update(part=part, p_GO_mm=(1e3 * X_GO[:3, 3]).round(2).tolist(),
                   tilt_x_deg=round(float(np.degrees(np.arctan2(-z[1], z[2]))), 2),
                   tilt_y_deg=round(float(np.degrees(np.arctan2(z[0], z[2]))), 2),
                   x_O_in_G=R[:, 0].round(3).tolist(),
                   tips_z_O_mm=round(1e3 * float(p_OG[2]), 2),
                   tips_r_O_mm=round(1e3 * float(np.hypot(p_OG[0], p_OG[1])), 2))
        return row

    def _hold(self, root_context, sup, t):
        """Per attempt: the grasp at every phase change from GRASP on, and every 20 ms of
        the depart and the transfer (how the rod moves in the jaws before a slip)."""
        key = (len(sup.records), sup.phase.value)
        hold = self.holds.setdefault(len(sup.records), [])
        if sup.phase in (Phase.GRASP, Phase.DEPART, Phase.TRANSFER, Phase.PLACE, Phase.ABORT):
            if key != self._hold_key or (sup.phase in (Phase.DEPART, Phase.TRANSFER)
                                         and t - self._hold_t >= 0.02 - 1e-9):
                if sup.phase is not Phase.ABORT or key != self._hold_key:
                    hold.append(self._grasp_row(root_context, sup, t))
                self._hold_key, self._hold_t = key, t

    def __call__(self, root_context):
        from pydrake.systems.framework import EventStatus

        cell = self.cell
        sc = cell.supervisor.GetMyContextFromRoot(root_context)
        sup = cell.supervisor.get_state(sc)
        t = root_context.get_time()
        self._hold(root_context, sup, t)
        if sup.phase is Phase.APPROACH:
            forces = cell.supervisor.forces_port.Eval(sc)
            f = np.asarray(forces[cell.supervisor._ft_index].translational())
            df = float(np.linalg.norm(f - sup.f_ref)) if sup.f_ref is not None else float("nan")
            seg = None
            if sup.active is not None and sup.active.target is not None:
                seg = "pre" if sup.active.target.seq <= sup.pregrasp_seq else "down"
            if self._cur is None or self._cur["t0"] != sup.phase_t0:
                self._cur = {"t0": sup.phase_t0, "max_df": 0.0, "samples": [],
                             "index": len(sup.records), "first_contact": None}
                self.approaches.append(self._cur)
            cur = self._cur
            contacts = self._contacts(root_context)
            plant = cell.plant
            pc = plant.GetMyContextFromRoot(root_context)
            p_WG = (cell.robot.sensor_frame.CalcPoseInWorld(pc).translation()).tolist()
            if contacts and cur["first_contact"] is None:
                cur["first_contact"] = {"t": t, "seg": seg, "df": df, "contacts": contacts,
                                        "p_WS": p_WG, "in_O": self._in_parts(pc, contacts),
                                        "plan": self._plan_in_parts(pc, sup),
                                        **self._tracking(pc, sup)}
            cur["samples"].append((round(t, 4), seg, round(df, 2), round(p_WG[2], 4),
                                   len(contacts)))
            if df > cur["max_df"]:
                cur["max_df"] = df
                cur["at_max"] = {"t": t, "seg": seg, "contacts": contacts, "p_WS": p_WG}
        elif self._cur is not None and "end_phase" not in self._cur:
            self._cur["end_phase"] = sup.phase.value
            self._cur["failure"] = sup.cycle.failure
        return EventStatus.Succeeded()


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, nargs="+", required=True)
    p.add_argument("--out", type=Path, required=True)
    p.add_argument("--samples", action="store_true", help="keep the 2 ms samples")
    a = p.parse_args(argv)
    a.out.mkdir(parents=True, exist_ok=True)
    with open(a.out / "approach.jsonl", "a") as f:
        for seed in a.seeds:
            rec = ApproachRecorder()
            run = run_monitored_trial(seed, rec, TrialSettings())
            for i, ap in enumerate(rec.approaches):
                r = run.state.records[ap["index"]] if ap["index"] < len(run.state.records) \
                    else None
                ap.update(seed=seed, failure=None if r is None else r.failure,
                          success=None if r is None else bool(r.success))
                if not a.samples:
                    ap.pop("samples")
                ap["hold"] = rec.holds.get(ap["index"], [])
                f.write(json.dumps(ap) + "\n")
                f.flush()
                print(seed, i, ap.get("failure"), round(ap["max_df"], 1),
                      ap.get("at_max", {}).get("seg"),
                      [(c["A"], c["B"], round(c["f"], 1)) for c in
                       ap.get("at_max", {}).get("contacts", [])], flush=True)


if __name__ == "__main__":
    main()
