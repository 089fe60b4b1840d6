"""A/B latency of Algorithm 1 at two commits: ``python -m benchmarks.planner_ab [--ref REV]``.

Prints one JSON object: the median CPU time of ``plan()`` (outer grasps, the bin's interior
as region of interest) of this work tree ("new") and of ``systems/planner`` at git revision
``--ref`` ("ref", default ``main``), on the same cached Kinect-chain frames of
``python -m benchmarks.planner`` (run that first), in one process, frame by frame
alternating which version runs first, so that both see the same machine load
(``--best-of N``: each frame N times per version, the least CPU time counts).  It also
checks that both compute the same thing: status, hypothesis verdicts and pose per frame
(largest differences reported).

The reference is loaded from ``git show REV:systems/planner/<file>`` into a private package
``_ref_planner`` (its ``systems.planner`` imports are renamed); the rest of the repository
(``models``) is shared.
"""

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import importlib  # noqa: E402
import json  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
from pathlib import Path  # noqa: E402

import cv2  # noqa: E402
import numpy as np  # noqa: E402
from pydrake.math import RigidTransform  # noqa: E402

from benchmarks.planner import OUT  # noqa: E402
from models.specs import GRIPPER  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
NAME = "_ref_planner"


def load_reference(rev: str, where: Path):
    """``systems.planner`` at ``rev`` as the package ``_ref_planner`` (under ``where``)."""
    listing = subprocess.run(["git", "ls-tree", "--name-only", f"{rev}:systems/planner"],
                             cwd=ROOT, check=True, capture_output=True, text=True).stdout
    package = where / NAME
    package.mkdir()
    for name in listing.split():
        if name.endswith(".py"):
            text = subprocess.run(["git", "show", f"{rev}:systems/planner/{name}"], cwd=ROOT,
                                  check=True, capture_output=True, text=True).stdout
            (package / name).write_text(text.replace("systems.planner", NAME))
    sys.path.insert(0, str(where))
    return importlib.import_module(NAME)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.planner_ab")
    ap.add_argument("--ref", default="main", help="git revision of the reference planner")
    ap.add_argument("--repeats", type=int, default=1, help="passes over the frames")
    ap.add_argument("--best-of", type=int, default=1,
                    help="runs per frame and version, the least CPU time counts (a loaded "
                         "machine's interruptions only add time)")
    ap.add_argument("--mode", choices=("outer", "inner"), default="outer",
                    help="grasp mode (inner: the rod frames only, the cell's epsilon_p_inner)")
    ap.add_argument("--container", action="store_true",
                    help="the bin's interior as params.container, as the cell plans")
    args = ap.parse_args(argv)
    cv2.setNumThreads(1)
    files = sorted(OUT.glob("frames_piston_rods_*.npz" if args.mode == "inner"
                            else "frames_*.npz"))
    if not files:
        print(f"error: no cached frames in {OUT}: run python -m benchmarks.planner first",
              file=sys.stderr)
        return 2
    import systems.planner as new
    from models.bins import bin_interior_bounds
    from systems.planner.roi import bin_roi

    extra = {}
    if args.mode == "inner":
        extra["epsilon_p"] = GRIPPER.epsilon_p_inner
    if args.container:
        extra["container"] = tuple(tuple(c) for c in bin_interior_bounds())

    with tempfile.TemporaryDirectory() as tmp:
        ref = load_reference(args.ref, Path(tmp))
        times = {"new": [], "ref": []}
        corr = {"new": [], "ref": []}
        worst = {"u": 0.0, "v": 0.0, "phi": 0.0, "d_a": 0.0, "X_WG": 0.0}
        mismatches, compared = [], 0
        flip = 0
        for path in files:
            data = np.load(path)
            k = data["intrinsics"]
            X_WC = RigidTransform(data["X_WC"])
            mods = {"new": new, "ref": ref}
            intr = {n: m.CameraIntrinsics(*map(float, k[:4]), int(k[4]), int(k[5]))
                    for n, m in mods.items()}
            roi = bin_roi(X_WC, intr["new"])
            params = {n: m.PlannerParams(mode=m.GraspMode(args.mode), roi=roi, **extra)
                      for n, m in mods.items()}
            for n, m in mods.items():  # warm-up: kernel caches
                m.plan(data["depth"][0], intr[n], X_WC, GRIPPER, params[n])
            for _ in range(args.repeats):
                for depth in data["depth"]:
                    out = {}
                    order = ("new", "ref") if flip % 2 == 0 else ("ref", "new")
                    flip += 1
                    best = {n: None for n in order}
                    for _ in range(args.best_of):  # the least CPU time of N runs per frame
                        for n in order:
                            out[n] = mods[n].plan(depth, intr[n], X_WC, GRIPPER, params[n])
                            if best[n] is None or out[n].cpu_s < best[n][0]:
                                best[n] = (out[n].cpu_s, out[n].correlation_cpu_s)
                    for n in order:
                        times[n].append(best[n][0])
                        corr[n].append(best[n][1])
                    compared += 1
                    a, b = out["new"], out["ref"]
                    verdicts = ([h.verdict.value for h in a.hypotheses],
                                [h.verdict.value for h in b.hypotheses])
                    if a.status.value != b.status.value or verdicts[0] != verdicts[1]:
                        mismatches.append({"file": path.name, "status": [a.status.value,
                                                                         b.status.value]})
                    elif a.best is not None:
                        for f in ("u", "v", "phi", "d_a"):
                            worst[f] = max(worst[f], abs(getattr(a.best, f) - getattr(b.best, f)))
                        worst["X_WG"] = max(worst["X_WG"], float(np.abs(
                            a.best.X_WG.GetAsMatrix4() - b.best.X_WG.GetAsMatrix4()).max()))
    med = {n: 1e3 * float(np.median(t)) for n, t in times.items()}
    print(json.dumps({
        "ref": args.ref, "best_of": args.best_of, "mode": args.mode,
        "container": args.container, "frames": compared,
        "median_ms": med, "p90_ms": {n: 1e3 * float(np.percentile(t, 90))
                                     for n, t in times.items()},
        "correlation_ms": {n: 1e3 * float(np.median(t)) for n, t in corr.items()},
        "evaluation_ms": {n: 1e3 * float(np.median(np.subtract(times[n], corr[n])))
                          for n in times},
        "ratio_ref_over_new": med["ref"] / med["new"],
        "same_result": not mismatches, "mismatches": mismatches[:10],
        "max_abs_difference": worst,
        "timing": "CPU time of the planning thread (time.thread_time), one cv2 thread; "
                  f"{os.cpu_count()} cores shared with other jobs",
    }, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
