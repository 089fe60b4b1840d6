"""Session 27 probe: bin picking seed 10 with the jaw ring meshes (the variant tried in
session 26; tag session26-jaw-ring-meshes), every OTG sample above 0.95 of a joint's v_max
printed (up to 60), then the trial's end and failures. Before the line-branch fix
(`seed10_before.log`): the place line's samples run past v_max from k 42 and the wrist
diverges; the trial ends `no_valid_pose` after 14 unreachable plans. With it (the tag plus
3ee115d, `seed10_after.log`): no sample above 0.95 v_max, the trial ends `cycles_done`.

    git worktree add /tmp/jaw session26-jaw-ring-meshes && cd /tmp/jaw \
        && git cherry-pick -n 3ee115d  # (leave this out for the "before" run)
    PYTHONPATH=/tmp/jaw python /path/to/results/session27/probes/seed10_speed_watch.py
"""
import numpy as np

import systems.motion.otg_core as oc
from diagrams.campaign_trial import TrialSettings, run_trial

_step = oc.OtgPlanner.step
n = [0]
def step(self, state, target, _guard=True):
    out = _step(self, state, target, _guard)
    r = np.max(np.abs(out.v) / self.limits.v_max)
    if (r > 0.95 or n[0] > 0) and n[0] < 60:
        n[0] += 1
        t = out.target
        print(f"k {out.k} r {r:.3f} v {np.round(out.v, 2)} a {np.round(out.a, 1)} "
              f"st {out.status.name} seq {t.seq} mode {t.mode.name} path {t.path is not None} "
              f"msg {out.message!r}", flush=True)
    return out


oc.OtgPlanner.step = step
r = run_trial("bin-picking", 10, TrialSettings(cell_set=("jaw_ring_meshes=true",)))
print({k: r[k] for k in ("status", "error", "end", "failure")})
