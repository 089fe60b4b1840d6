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
import dataclasses  # noqa: E402
import importlib  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from collections import Counter  # noqa: E402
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
    ap.add_argument("--max-lever", type=float, default=None, metavar="MM",
                    help="this tree's plan() with PlannerParams.max_lever = MM [mm] (the "
                         "unknown mode's cell setting: off-centre grasps moved to the "
                         "centroid), the reference without (it may not have the field)")
    ap.add_argument("--per-hypothesis", action="store_true",
                    help="time evaluate() alone: every hypothesis this tree's plan() "
                         "evaluates on the frames, evaluated by both versions on the same "
                         "scene, alternating, least CPU time of --best-of runs; verdict "
                         "changes and the Phi differences of hypotheses both accept")
    ap.add_argument("--phi-streams", type=int, default=8,
                    help="with --per-hypothesis: the reference's Phi spread over this many "
                         "random streams of its line fit (seeds 0 .. N-1) splits the Phi "
                         "differences into hypotheses whose Phi the image decides (spread "
                         "<= 3 deg) and the others")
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
        if args.per_hypothesis:
            print(json.dumps(per_hypothesis(new, ref, files, args, extra), indent=1))
            return 0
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
            if args.max_lever is not None:
                params["new"] = dataclasses.replace(params["new"],
                                                    max_lever=1e-3 * args.max_lever)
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


def _as_reference_scene(scene, ref):
    """The reference's Scene of the same frame data: its own PlannerParams (and so its own
    GraspMode enum) with the fields it knows; the other members are shared."""
    ref_evaluate = sys.modules[ref.__name__ + ".evaluate"]
    fields = {f.name for f in dataclasses.fields(ref.PlannerParams)}
    values = {n: getattr(scene.params, n) for n in fields if hasattr(scene.params, n)}
    values["mode"] = ref.GraspMode(scene.params.mode.value)
    params = ref.PlannerParams(**values)
    members = {f.name: getattr(scene, f.name) for f in dataclasses.fields(ref_evaluate.Scene)
               if f.init and hasattr(scene, f.name)}
    members["params"] = params
    return ref_evaluate.Scene(**members)


def capture_scenes(pkg, files, params_for, frames: int | None = None) -> list:
    """(scene, u, v) of every ``evaluate()`` call ``pkg.plan`` makes on the frames of
    ``files`` (the first ``frames`` of each; all for None); ``params_for(X_WC, intrinsics)``
    gives the PlannerParams of a file."""
    core = sys.modules[pkg.__name__ + ".core"]
    original = core.evaluate
    captured = []

    def capture(scene, u, v, *rest, **kw):
        captured.append((scene, u, v))
        return original(scene, u, v, *rest, **kw)

    core.evaluate = capture
    try:
        for path in files:
            data = np.load(path)
            k = data["intrinsics"]
            X_WC = RigidTransform(data["X_WC"])
            intr = pkg.CameraIntrinsics(*map(float, k[:4]), int(k[4]), int(k[5]))
            params = params_for(X_WC, intr)
            for depth in data["depth"][:frames]:
                pkg.plan(depth, intr, X_WC, GRIPPER, params)
    finally:
        core.evaluate = original
    return captured


def per_hypothesis(new, ref, files, args, extra) -> dict:
    """evaluate() of both versions on the scenes and hypotheses of this tree's plan()."""
    from systems.planner.roi import bin_roi

    new_evaluate = sys.modules[new.__name__ + ".evaluate"].evaluate
    ref_evaluate = sys.modules[ref.__name__ + ".evaluate"].evaluate
    captured = capture_scenes(new, files, lambda X_WC, intr: new.PlannerParams(
        mode=new.GraspMode(args.mode), roi=bin_roi(X_WC, intr), **extra))
    times = {"new": [], "ref": []}
    verdicts = {"new": [], "ref": []}
    dphi, ref_spread = [], []
    for i, (scene, u, v) in enumerate(captured):
        scenes = {"new": scene, "ref": _as_reference_scene(scene, ref)}
        funcs = {"new": new_evaluate, "ref": ref_evaluate}
        order = ("new", "ref") if i % 2 == 0 else ("ref", "new")
        best = dict.fromkeys(order, np.inf)
        out = {}
        for _ in range(args.best_of):
            for n in order:
                c0 = time.thread_time()
                out[n] = funcs[n](scenes[n], u, v, False)
                best[n] = min(best[n], time.thread_time() - c0)
        for n in order:
            times[n].append(best[n])
            verdicts[n].append(out[n].verdict.value)
        if out["new"].verdict.value == out["ref"].verdict.value == "accepted":
            dphi.append(abs(math.remainder(out["new"].phi - out["ref"].phi, math.pi)))
            spread = 0.0
            for seed in range(1, args.phi_streams):
                other = ref_evaluate(dataclasses.replace(scenes["ref"], params=dataclasses.replace(
                    scenes["ref"].params, random_seed=seed)), u, v, False)
                spread = max(spread, abs(math.remainder(other.phi - out["ref"].phi, math.pi))
                             if math.isfinite(other.phi) else math.pi / 2)
            ref_spread.append(spread)
    mean = {n: 1e6 * float(np.mean(t)) for n, t in times.items()}
    by_verdict = {}
    for verdict in sorted(set(verdicts["ref"])):
        idx = [i for i, x in enumerate(verdicts["ref"]) if x == verdict]
        by_verdict[verdict] = {"count": len(idx), **{
            f"{n}_mean_us": 1e6 * float(np.mean([times[n][i] for i in idx])) for n in times}}
    changes = Counter(f"{a} -> {b}" for a, b in zip(verdicts["ref"], verdicts["new"]) if a != b)
    deg = np.degrees(np.array(dphi)) if dphi else np.zeros(1)
    spread = np.degrees(np.array(ref_spread)) if ref_spread else np.zeros(1)

    def distribution(x):
        if not x.size:
            return None
        return {"count": int(x.size), "median": float(np.median(x)),
                "p75": float(np.percentile(x, 75)), "p90": float(np.percentile(x, 90)),
                "max": float(x.max()), "within_3deg": int(np.sum(x <= 3.0)),
                "above_45deg": int(np.sum(x > 45.0))}

    return {
        "ref": args.ref, "best_of": args.best_of, "mode": args.mode,
        "container": args.container, "hypotheses": len(captured),
        "mean_us": mean, "median_us": {n: 1e6 * float(np.median(t)) for n, t in times.items()},
        "ratio_ref_over_new": mean["ref"] / mean["new"],
        "by_ref_verdict": by_verdict,
        "verdicts": {n: dict(Counter(v).most_common()) for n, v in verdicts.items()},
        "verdict_changes": dict(changes.most_common()),
        "accepted_by_both": len(dphi),
        "phi_difference_deg": distribution(deg),
        "phi_difference_deg_where_ref_stable": distribution(deg[spread <= 3.0]),
        "phi_difference_deg_where_ref_unstable": distribution(deg[spread > 3.0]),
        "ref_phi_spread_deg": distribution(spread),
        "timing": "CPU time of evaluate() alone (time.thread_time), one cv2 thread; "
                  f"{os.cpu_count()} cores shared with other jobs",
    }


if __name__ == "__main__":
    sys.exit(main())
