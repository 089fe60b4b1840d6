"""Session 26 probe: bin picking seed 10 with the jaws touching the ring meshes (the option
CellOptions.jaw_ring_meshes, tried and not kept; it exists at tag session26-jaw-ring-meshes,
f990782). Prints the first OTG sample whose joint speed exceeds v_max (with the target it
follows) and every plan ruckig answers with a code its Python enum does not name (-101,
ErrorTrajectoryDuration), with the state it was planned from.

    git checkout session26-jaw-ring-meshes && python results/session26/probes/seed10_otg.py
"""

import numpy as np

import systems.motion.otg_core as oc
from diagrams.campaign_trial import TrialSettings, run_trial

_step = oc.OtgPlanner.step
_seen = [False]


def step(self, state, target, _guard=True):
    out = _step(self, state, target, _guard)
    if not _seen[0] and np.max(np.abs(out.v) / self.limits.v_max) > 1.01:
        _seen[0] = True
        t = out.target
        print(f"first |v| over v_max: k {out.k} v {np.round(out.v, 3)} p {np.round(out.p, 3)} "
              f"target {t.mode} seq {t.seq} path {getattr(t, 'path', None) is not None}",
              flush=True)
    return out


def calculate(otg, inp, traj):
    try:
        return traj, otg.calculate(inp, traj)
    except ValueError as error:
        print(f"{error}: from q {np.round(inp.current_position, 1)} "
              f"v {np.round(inp.current_velocity, 1)}", flush=True)
        return traj, oc.Result.Error
    except oc.RuckigError:
        return traj, oc.Result.ErrorInvalidInput


oc.OtgPlanner.step = step
oc._calculate = calculate

if __name__ == "__main__":
    r = run_trial("bin-picking", 10, TrialSettings(cell_set=("jaw_ring_meshes=true",)))
    print(r["status"], r["error"], r["end"], r["failure"], r["accounting"]["lost"])
