"""Session 27 probe: the largest OTG joint acceleration relative to a_max (and speed relative
to v_max) in default trials (2 worker processes), apart for path targets and the others:
would an acceleration guard on path samples (as the speed guard of 3ee115d) change a default
trial?

    python results/session27/probes/otg_accel.py bin-picking 0 20
"""

import multiprocessing
import sys


def one(task):
    import numpy as np

    import systems.motion.otg_core as oc
    from diagrams.campaign_trial import TrialSettings, run_trial

    experiment, seed = task
    worst = {True: [0.0, 0.0, -1], False: [0.0, 0.0, -1]}  # path?: [a ratio, v ratio, joint]
    step = oc.OtgPlanner.step

    def watched(self, state, target, _guard=True):
        out = step(self, state, target, _guard)
        if out.target is not None:
            ra = np.abs(out.a) / self.limits.a_max
            rv = np.abs(out.v) / self.limits.v_max
            w = worst[out.target.path is not None]
            j = int(np.argmax(ra))
            if ra[j] > w[0]:
                w[0], w[2] = float(ra[j]), j + 1
            w[1] = max(w[1], float(rv.max()))
        return out

    oc.OtgPlanner.step = watched
    rec = run_trial(experiment, seed, TrialSettings())
    return seed, rec["status"], rec["successes"], worst


def main(experiment: str, first: int, n: int) -> None:
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        rows = sorted(pool.imap_unordered(one, [(experiment, s) for s in range(first, first + n)]))
    for seed, status, successes, w in rows:
        print(f"seed {seed}: {status}, {successes} picks; path targets max |a|/a_max "
              f"{w[True][0]:.3f} (J{w[True][2]}), |v|/v_max {w[True][1]:.3f}; other targets "
              f"{w[False][0]:.3f} (J{w[False][2]}), {w[False][1]:.3f}")
    for path in (True, False):
        over = [r for r in rows if r[3][path][0] > 1.0 + 1e-6]
        print(f"{'path' if path else 'other'} targets: {len(over)} of {len(rows)} trials pass a "
              f"joint's a_max; the largest ratio {max(r[3][path][0] for r in rows):.4f}")


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]), int(sys.argv[3]))
