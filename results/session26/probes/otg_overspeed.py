"""Session 26 probe: the largest OTG joint speed relative to v_max in default trials
(2 worker processes), and which target kind produced it: does any default trial pass a
joint's speed limit, as the path target of seed 10 with the jaw ring meshes did?

    python results/session26/probes/otg_overspeed.py bin-picking 0 50
"""

import multiprocessing
import sys


def one(task):
    import numpy as np

    import systems.motion.otg_core as oc
    from diagrams.campaign_trial import TrialSettings, run_trial

    experiment, seed = task
    worst = {"ratio": 0.0, "joint": -1, "path": None, "k": -1}
    step = oc.OtgPlanner.step

    def watched(self, state, target, _guard=True):
        out = step(self, state, target, _guard)
        r = np.abs(out.v) / self.limits.v_max
        j = int(np.argmax(r))
        if r[j] > worst["ratio"] and out.target is not None:
            worst.update(ratio=float(r[j]), joint=j + 1, k=int(out.k),
                         path=getattr(out.target, "path", None) is not None)
        return out

    oc.OtgPlanner.step = watched
    rec = run_trial(experiment, seed, TrialSettings())
    return seed, rec["status"], rec["successes"], worst


def main(experiment: str, first: int, n: int) -> None:
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        rows = sorted(pool.imap_unordered(one, [(experiment, s) for s in range(first, first + n)]))
    for seed, status, successes, w in rows:
        print(f"seed {seed}: {status}, {successes} picks, max |v|/v_max {w['ratio']:.3f} "
              f"(J{w['joint']}, path target {w['path']})")
    over = [r for r in rows if r[3]["ratio"] > 1.0 + 1e-6]
    print(f"{len(over)} of {len(rows)} trials pass a joint's v_max; the largest ratio "
          f"{max(r[3]['ratio'] for r in rows):.4f}")


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]), int(sys.argv[3]))
