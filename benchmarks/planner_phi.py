"""Stability of Phi under the line fit's random stream: ``python -m benchmarks.planner_phi``.

Prints one JSON object.  On the cached Kinect-chain frames of ``python -m benchmarks.planner``
(run that first), every hypothesis that ``plan()`` evaluates (outer grasps, the bin's
interior as region of interest) is evaluated again on the same scene with ``--streams``
different random streams of the line fit (seeds 0 .. N-1), each hypothesis on its own:
the spread of Phi (largest angle, modulo pi, between the Phi of any stream and that of
stream 0) and how many hypotheses change their verdict measure how much a pose depends on
the random draws rather than on the image.  ``--ref REV`` measures ``systems/planner`` at git
revision REV instead (loaded like ``benchmarks.planner_ab``; a revision whose ``evaluate``
takes a shared generator gets a fresh ``np.random.default_rng(seed)`` per hypothesis).
"""

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import inspect  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
from pathlib import Path  # noqa: E402

import cv2  # noqa: E402
import numpy as np  # noqa: E402

from benchmarks.planner import OUT  # noqa: E402


def _evaluator(evaluate_module):
    """evaluate(scene, u, v, seed) for either signature of ``evaluate``."""
    takes_rng = "rng" in inspect.signature(evaluate_module.evaluate).parameters

    def run(scene, u, v, seed):
        if takes_rng:
            return evaluate_module.evaluate(scene, u, v, np.random.default_rng(seed), False)
        params = dataclasses.replace(scene.params, random_seed=seed)
        return evaluate_module.evaluate(dataclasses.replace(scene, params=params), u, v,
                                        False)

    return run


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.planner_phi")
    ap.add_argument("--ref", default=None, help="git revision to measure (default: this tree)")
    ap.add_argument("--streams", type=int, default=8, help="random streams per hypothesis")
    ap.add_argument("--frames-per-file", type=int, default=25)
    args = ap.parse_args(argv)
    cv2.setNumThreads(1)
    files = sorted(OUT.glob("frames_*.npz"))
    if not files:
        print(f"error: no cached frames in {OUT}: run python -m benchmarks.planner first",
              file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory() as tmp:
        if args.ref is None:
            import systems.planner as pkg
        else:
            from benchmarks.planner_ab import load_reference

            pkg = load_reference(args.ref, Path(tmp))
        evaluate_module = sys.modules[pkg.__name__ + ".evaluate"]
        from benchmarks.planner_ab import capture_scenes
        from systems.planner.roi import bin_roi

        run = _evaluator(evaluate_module)
        captured = capture_scenes(
            pkg, files, lambda X_WC, intr: pkg.PlannerParams(roi=bin_roi(X_WC, intr)),
            args.frames_per_file)
        spreads, accepted, changed = [], [], 0
        for scene, u, v in captured:
            evs = [run(scene, u, v, s) for s in range(args.streams)]
            if len({e.verdict for e in evs}) > 1:
                changed += 1
            phis = [e.phi for e in evs if math.isfinite(e.phi)]
            if len(phis) == len(evs):
                spread = max(abs(math.remainder(p - phis[0], math.pi)) for p in phis)
                spreads.append(spread)
                if all(e.verdict.value == "accepted" for e in evs):
                    accepted.append(spread)
    deg = np.degrees(np.array(spreads))
    acc = np.degrees(np.array(accepted))
    print(json.dumps({
        "ref": args.ref or "work tree", "streams": args.streams, "hypotheses": len(captured),
        "with_phi": len(spreads), "verdict_changed": changed,
        "phi_spread_deg": {"median": float(np.median(deg)), "p90": float(np.percentile(deg, 90)),
                           "max": float(deg.max()),
                           "above_1deg": int(np.sum(deg > 1.0)),
                           "above_5deg": int(np.sum(deg > 5.0))},
        "accepted_in_every_stream": len(accepted),
        "accepted_phi_spread_deg": {"median": float(np.median(acc)) if acc.size else None,
                                    "p90": float(np.percentile(acc, 90)) if acc.size else None,
                                    "max": float(acc.max()) if acc.size else None,
                                    "above_5deg": int(np.sum(acc > 5.0))},
    }, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
