"""Capture one Kinect depth image of a settled pile: ``python -m diagrams.capture``.

    python -m diagrams.capture --pile mixed --parts 20 --seed 1 --out DIR

builds the cell (RX60 parked straight up, out of the bin's view; fixtures, bins; a visual
floor at z = 0) with
a settled pile (``diagrams.pile.generate_pile``), acquires n frames through the whole Kinect
chain and writes to DIR:
  depth.npy    float32 H x W [m], NaN = invalid: the averaged, marker-corrected image
  depth.png    the same, colour-mapped (near = bright; invalid = black)
  camera.json  fx, fy, cx, cy, width, height, X_WC (4 x 4), the marker fit
  parts.json   each part's instance name, model and true pose X_WO (4 x 4)
  scene.html   a self-contained Meshcat replay of the (static) capture
The robot joints and the parts are locked during the capture (the pile has settled already).
"""

import argparse
import json
import sys
import time
from pathlib import Path

import cv2
import numpy as np
from pydrake.geometry import Meshcat, MeshcatVisualizer, MeshcatVisualizerParams
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from diagrams.kinect import KinectConfig, add_kinect
from models.specs import RX60

PILE_ALIASES = {"rods": "piston_rods", "metal": "mixed_metal", "mixed": "mix"}
# The arm straight up: in the image it stays over its base (u <= 187 px), left of the bin
# and the markers.  (The supervisor's home_q reaches over the bin in the image.)
PARK_Q = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)  # [rad]


class CaptureError(ValueError):
    """A capture argument is invalid."""


def resolve_pile_type(name: str) -> str:
    """A pile type of ``diagrams.pile`` from its name or a short alias."""
    from diagrams.pile import PILE_TYPES

    resolved = PILE_ALIASES.get(name, name)
    if resolved not in PILE_TYPES:
        choices = sorted(set(PILE_TYPES) | set(PILE_ALIASES))
        raise CaptureError(f"--pile must be one of {choices}, got {name!r}")
    return resolved


def capture(pile_type: str, n_parts: int, seed: int, out: Path,
            record_time: float = 0.2) -> dict:
    """Runs the capture and writes the files; returns a summary."""
    from diagrams.cell_models import add_cell_models
    from diagrams.pile import PileConfig, generate_pile, set_pile_poses

    t0 = time.perf_counter()
    pile = generate_pile(PileConfig(pile_type=pile_type, n_parts=n_parts, random_seed=seed))
    builder = DiagramBuilder()
    models = add_cell_models(builder, pile)
    plant, scene_graph, robot = models.plant, models.scene_graph, models.robot
    instances = models.part_instances
    plant.Finalize()
    config = KinectConfig(random_seed=seed)
    chain = add_kinect(builder, plant, scene_graph, config)
    trigger = builder.AddSystem(ConstantVectorSource([1.0]))
    builder.Connect(trigger.get_output_port(), chain.acquire)
    meshcat = Meshcat()
    visualizer = MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat,
                                                MeshcatVisualizerParams())
    diagram = builder.Build()
    simulator = Simulator(diagram)
    root = simulator.get_mutable_context()
    plant_context = plant.GetMyMutableContextFromRoot(root)
    plant.SetPositions(plant_context, robot.rx60, np.array(PARK_Q[:RX60.n_joints]))
    set_pile_poses(plant, plant_context, instances, pile)
    for instance in [robot.rx60, robot.gripper, *instances]:
        for j in plant.GetJointIndices(instance):
            joint = plant.get_joint(j)
            if joint.num_velocities() > 0:
                joint.Lock(plant_context)
    visualizer.StartRecording()
    t_end = (config.n_average + 1) / config.rate_hz + 1e-3
    simulator.AdvanceTo(max(t_end, record_time))
    visualizer.StopRecording()
    visualizer.PublishRecording()
    cctx = chain.correction.GetMyContextFromRoot(root)
    if chain.sequence.Eval(chain.averager.GetMyContextFromRoot(root))[0] < 1:
        raise RuntimeError("the Kinect acquisition did not complete")
    depth = np.array(chain.depth_corrected.Eval(cctx).data[:, :, 0], dtype=np.float32)
    fit = chain.marker_fit.Eval(cctx)
    out.mkdir(parents=True, exist_ok=True)
    np.save(out / "depth.npy", depth)
    cv2.imwrite(str(out / "depth.png"), depth_to_png(depth))
    k = chain.intrinsics
    camera = {
        "fx": k.fx, "fy": k.fy, "cx": k.cx, "cy": k.cy, "width": k.width, "height": k.height,
        "X_WC": chain.X_WC_value.GetAsMatrix4().tolist(), "depth_unit": "m",
        "invalid": "NaN", "n_average": config.n_average,
        "marker_fit": {"status": fit.status.value, "bias": fit.bias, "scale": fit.scale,
                       "residuals": _nan_to_none(fit.residuals),
                       "marker_status": [s.value for s in fit.marker_status]},
        "normals_added": chain.normals_added,
    }
    (out / "camera.json").write_text(json.dumps(camera, indent=2))
    parts = [{"name": plant.GetModelInstanceName(m), "model": s.name,
              "X_WO": plant.EvalBodyPoseInWorld(
                  plant_context, plant.get_body(plant.GetBodyIndices(m)[0])).GetAsMatrix4()
              .tolist()} for m, s in zip(instances, pile.specs)]
    (out / "parts.json").write_text(json.dumps(parts, indent=2))
    (out / "scene.html").write_text(meshcat.StaticHtml())
    return {"out": str(out), "pile_type": pile_type, "n_parts": n_parts, "seed": seed,
            "valid_fraction": float(np.isfinite(depth).mean()),
            "marker_fit": camera["marker_fit"], "wall_time_s": time.perf_counter() - t0}


def depth_to_png(depth: np.ndarray) -> np.ndarray:
    """8-bit colour image: near = bright (inferno), invalid = black."""
    valid = np.isfinite(depth)
    img = np.zeros(depth.shape + (3,), np.uint8)
    if valid.any():
        lo, hi = np.percentile(depth[valid], [1.0, 99.0])
        scaled = np.zeros(depth.shape, np.uint8)
        scaled[valid] = np.clip(255 * (hi - depth[valid]) / max(hi - lo, 1e-6), 1, 255)
        img = cv2.applyColorMap(scaled, cv2.COLORMAP_INFERNO)
        img[~valid] = 0
    return img


def _nan_to_none(values) -> list:
    return [None if not np.isfinite(v) else float(v) for v in values]


def parse_args(argv=None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m diagrams.capture", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--pile", default="mix",
                        help="piston_rods, mixed_metal, toys, mix or an alias: rods, metal, "
                             "toys, mix, mixed (= mix)")
    parser.add_argument("--parts", type=int, default=10, help="number of parts (>= 1)")
    parser.add_argument("--seed", type=int, default=0, help="random seed (>= 0)")
    parser.add_argument("--out", type=Path, required=True, help="output directory")
    args = parser.parse_args(argv)
    try:
        args.pile = resolve_pile_type(args.pile)
    except CaptureError as e:
        parser.error(str(e))
    if args.parts < 1:
        parser.error(f"--parts must be >= 1, got {args.parts}")
    if args.seed < 0:
        parser.error(f"--seed must be >= 0, got {args.seed}")
    if args.out.exists() and not args.out.is_dir():
        parser.error(f"--out must be a directory, got the file {args.out}")
    return args


def main(argv=None) -> int:
    from diagrams.pile import PileError, PileNotSettled

    args = parse_args(argv)
    try:
        summary = capture(args.pile, args.parts, args.seed, args.out)
    except (PileError, PileNotSettled) as e:
        print(f"python -m diagrams.capture: error: {e}", file=sys.stderr)
        return 1
    print(json.dumps(summary))
    return 0


if __name__ == "__main__":
    sys.exit(main())
