"""Plan gripper poses on any depth image (paper Sec. II, Algorithm 1) and draw Figs. 2 and 3.

    python -m diagrams.plan_grasp DEPTH --fx FX --fy FY --cx CX --cy CY
        [--camera camera.json] [--camera-pose FILE] [--inner] [--roi u0 v0 u1 v1]
        [--bin-roi] [--max-poses K] [--out DIR]

DEPTH: ``.npy`` in metres (H x W or H x W x 1) or a 16-bit PNG in millimetres (0 = no data).
Intrinsics come from the flags, or from ``--camera`` (a camera.json of ``diagrams.capture``:
fx, fy, cx, cy, width, height, X_WC as a 4x4 list), or from a camera.json beside DEPTH.
``--camera-pose``: JSON (a 4x4 list, or an object with key X_WC) or .npy with X_WC; then
each pose gets ``X_WG``.  ``--bin-roi``: restrict hypotheses to the cell's bin interior
and check the palm and the jaws against its walls (``PlannerParams.container``; needs a
camera pose).  Writes DIR/poses.json, DIR/fig2.png and DIR/fig3.png.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import cv2
import numpy as np
from pydrake.math import RigidTransform

from models.bins import bin_interior_bounds
from models.specs import GRIPPER
from systems.planner import CameraIntrinsics, GraspMode, PlannerParams, plan
from systems.planner.figures import figure2, figure3
from systems.planner.roi import bin_roi


def load_depth(path: Path) -> np.ndarray:
    """Depth [m] as float32 (H, W), NaN where there is no data."""
    if path.suffix.lower() == ".npy":
        depth = np.load(path)
        if depth.ndim == 3 and depth.shape[2] == 1:
            depth = depth[:, :, 0]
        if depth.ndim != 2 or not np.issubdtype(depth.dtype, np.floating):
            raise SystemExit(f"{path}: expected a float (H, W) or (H, W, 1) array in metres, "
                             f"got {depth.dtype} {depth.shape}")
        depth = depth.astype(np.float32)
    elif path.suffix.lower() == ".png":
        raw = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
        if raw is None or raw.dtype != np.uint16 or raw.ndim != 2:
            raise SystemExit(f"{path}: expected a single-channel 16-bit PNG in millimetres")
        depth = raw.astype(np.float32) / 1000.0
    else:
        raise SystemExit(f"{path}: depth must be .npy (metres) or .png (16-bit millimetres)")
    depth[~(np.isfinite(depth) & (depth > 0))] = np.nan
    return depth


def _matrix(value) -> RigidTransform:
    X = np.asarray(value, dtype=float)
    if X.shape != (4, 4):
        raise SystemExit(f"camera pose must be a 4x4 matrix, got shape {X.shape}")
    return RigidTransform(X)


def load_pose(path: Path) -> RigidTransform:
    if path.suffix.lower() == ".npy":
        return _matrix(np.load(path))
    data = json.loads(path.read_text())
    return _matrix(data["X_WC"] if isinstance(data, dict) else data)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m diagrams.plan_grasp", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("depth", type=Path)
    for name in ("fx", "fy", "cx", "cy"):
        ap.add_argument(f"--{name}", type=float, help="intrinsics [px]")
    ap.add_argument("--camera", type=Path, help="camera.json (fx, fy, cx, cy, width, height, "
                                                "X_WC)")
    ap.add_argument("--camera-pose", type=Path, help="X_WC: JSON 4x4 list / {X_WC} or .npy")
    ap.add_argument("--inner", action="store_true", help="inner grasps (minima of C)")
    ap.add_argument("--roi", type=int, nargs=4, metavar=("U0", "V0", "U1", "V1"))
    ap.add_argument("--bin-roi", action="store_true",
                    help="roi = the cell's bin interior, and the walls' check")
    ap.add_argument("--max-poses", type=int, default=5)
    ap.add_argument("--line-fit", choices=("ransac", "lstsq"), default="ransac")
    ap.add_argument("--seed", type=int, default=0, help="random_seed (RANSAC)")
    ap.add_argument("--out", type=Path, default=Path("out/plan_grasp"))
    args = ap.parse_args(argv)

    depth = load_depth(args.depth)
    h, w = depth.shape
    camera = {}
    camera_file = args.camera or (args.depth.parent / "camera.json")
    if args.camera or (args.fx is None and camera_file.exists()):
        camera = json.loads(camera_file.read_text())
    values = {}
    for name in ("fx", "fy", "cx", "cy"):
        value = getattr(args, name)
        values[name] = value if value is not None else camera.get(name)
        if values[name] is None:
            ap.error(f"--{name} is required (or give --camera camera.json)")
    intrinsics = CameraIntrinsics(float(values["fx"]), float(values["fy"]), float(values["cx"]),
                                  float(values["cy"]), int(camera.get("width", w)),
                                  int(camera.get("height", h)))
    X_WC = None
    if args.camera_pose is not None:
        X_WC = load_pose(args.camera_pose)
    elif "X_WC" in camera:
        X_WC = _matrix(camera["X_WC"])
    roi = tuple(args.roi) if args.roi else None
    container = None  # the bin walls' check: with --bin-roi
    if args.bin_roi:
        if X_WC is None:
            ap.error("--bin-roi needs a camera pose")
        roi = bin_roi(X_WC, intrinsics)
        lo, hi = bin_interior_bounds()
        container = (tuple(lo), tuple(hi))
    mode = GraspMode.INNER if args.inner else GraspMode.OUTER
    params = PlannerParams(mode=mode, roi=roi, max_poses=args.max_poses, line_fit=args.line_fit,
                           random_seed=args.seed, keep_debug=True, container=container)
    result = plan(depth, intrinsics, X_WC, GRIPPER, params)

    args.out.mkdir(parents=True, exist_ok=True)
    report = {
        "status": result.status.value, "message": result.message, "mode": mode.value,
        "poses": [p.as_dict() for p in result.poses],
        "hypotheses": [{"u": hy.u, "v": hy.v, "score": hy.score, "verdict": hy.verdict.value,
                        "phi": None if np.isnan(hy.phi) else hy.phi,
                        "d_a": None if np.isnan(hy.d_a) else hy.d_a}
                       for hy in result.hypotheses],
        "timing_ms": {"total": result.total_s * 1e3, "correlation": result.correlation_s * 1e3,
                      "evaluation": result.evaluation_s * 1e3},
        "intrinsics": intrinsics.__dict__, "roi": list(roi) if roi else None,
        "conventions": "u, v = pixel column, row; phi = jaw axis angle about the view axis "
                       "from camera x towards camera y [rad]; X_WG: G at the reference surface "
                       "point, z along the view direction, x along the jaw axis; d_a, "
                       "approach_depth [m] beyond it along G z",
    }
    (args.out / "poses.json").write_text(json.dumps(report, indent=1))
    if result.debug is not None and result.status.value != "invalid_input":
        figure2(depth, result, GRIPPER, intrinsics, mode, args.out / "fig2.png")
        figure3(result, args.out / "fig3.png")
    print(json.dumps({"status": report["status"], "poses": len(result.poses),
                      "timing_ms": report["timing_ms"], "out": str(args.out)}))
    return 0 if result.status.value != "invalid_input" else 2


if __name__ == "__main__":
    sys.exit(main())
