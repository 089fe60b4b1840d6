"""The Kinect depth chain: RgbdSensor (VTK, depth only) -> KinectNoise -> FrameAverager ->
MarkerDepthCorrection, wired into a plant's diagram by :func:`add_kinect`.

Depth images are ImageDepth32F in metres with NaN = invalid from KinectNoise on; the raw
RgbdSensor image keeps Drake's convention (0 = closer than z_min, inf = beyond z_max), its
range-limited version with NaN is ``depth_ideal``.  Only the depth image is ever rendered
(nobody evaluates the colour and label ports), and only while the FrameAverager acquires.
OBJ meshes without normals, which RenderEngineVtk refuses, are rendered through cached
copies with face normals (``systems/kinect/meshes.py``).

``python -m diagrams.kinect [--scene cell|minimal] [--runs 5]`` prints the timing of one
depth frame through the chain (:func:`time_depth_frame`) as JSON.
"""


import logging
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import (
    ClippingRange,
    DepthRange,
    DepthRenderCamera,
    MakeRenderEngineVtk,
    RenderCameraCore,
    RenderEngineVtkParams,
    SceneGraph,
)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import DiagramBuilder, InputPort, OutputPort
from pydrake.systems.primitives import ConstantValueSource
from pydrake.systems.sensors import RgbdSensor

from models.specs import KINECT, LAYOUT
from systems.kinect.averaging import FrameAverager, nan_mean_frames
from systems.kinect.camera import CameraIntrinsics
from systems.kinect.errors import (
    KinectTypeError,
    KinectValueError,
    require_int_at_least,
    require_positive,
)
from systems.kinect.images import array_to_image
from systems.kinect.marker_correction import MarkerCorrectionConfig, MarkerDepthCorrection
from systems.kinect.meshes import make_meshes_renderable
from systems.kinect.noise import KinectNoise, KinectNoiseConfig

KINECT_FRAME_NAME = "kinect"  # the camera frame C of the fixtures' Kinect mount


@dataclass
class KinectConfig:
    """Everything about the simulated Kinect (load with ``yaml_load_typed``)."""

    random_seed: int = 0  # seeds every random number of the chain
    n_average: int = KINECT.n_average  # frames averaged per acquisition [-]
    min_valid_frames: int = 2  # a pixel valid in fewer frames is NaN in the mean [-]
    rate_hz: float = KINECT.rate_hz  # frame rate [Hz]
    renderer_name: str = "kinect_vtk"  # SceneGraph renderer (added if missing)
    clipping_near: float = 0.05  # render clipping planes [m]
    clipping_far: float = 10.0  # [m]
    noise: KinectNoiseConfig = field(default_factory=KinectNoiseConfig)  # noise switches
    markers: MarkerCorrectionConfig = field(default_factory=MarkerCorrectionConfig)

    def validate(self) -> None:
        require_int_at_least("random_seed", self.random_seed, 0)
        require_int_at_least("n_average", self.n_average, 1)
        require_int_at_least("min_valid_frames", self.min_valid_frames, 1)
        if self.min_valid_frames > self.n_average:
            raise KinectValueError(f"min_valid_frames must be <= n_average = {self.n_average},"
                                   f" got {self.min_valid_frames}")
        require_positive("rate_hz", self.rate_hz, "Hz")
        require_positive("clipping_near", self.clipping_near, "m")
        if not (self.clipping_near < self.noise.z_min and self.noise.z_max < self.clipping_far):
            raise KinectValueError("clipping range must contain [z_min, z_max] [m], got "
                                   f"[{self.clipping_near}, {self.clipping_far}]")
        self.noise.validate()
        self.markers.validate()


@dataclass
class KinectChain:
    """The systems and ports of the depth chain added by :func:`add_kinect`."""

    sensor: RgbdSensor
    noise: KinectNoise
    averager: FrameAverager
    correction: MarkerDepthCorrection
    pose_source: ConstantValueSource
    depth_camera: DepthRenderCamera
    intrinsics: CameraIntrinsics
    X_WC_value: RigidTransform  # camera pose [m]
    depth_raw: OutputPort  # RgbdSensor depth, Drake's convention (0 / inf off range)
    depth_ideal: OutputPort  # range-limited, NaN invalid, no noise
    depth_noisy: OutputPort  # one noisy Kinect frame
    depth_averaged: OutputPort  # mean of the latest acquisition
    depth_corrected: OutputPort  # averaged and marker-corrected
    X_WC: OutputPort  # abstract RigidTransform
    acquire: InputPort  # request number: a change starts an acquisition
    sequence: OutputPort  # completed acquisitions
    ready: OutputPort  # 1 when an acquisition is available and none is running
    acquisition_time: OutputPort  # time of the first frame of the latest acquisition [s]
    marker_fit: OutputPort  # abstract MarkerFit
    marker_residuals: OutputPort  # vector [m]
    normals_added: list[str] = field(default_factory=list)  # OBJs rendered via a copy


def default_X_WC() -> RigidTransform:
    """The layout's camera pose: at LAYOUT.p_WC, looking straight down (RotX(pi))."""
    return RigidTransform(RotationMatrix.MakeXRotation(math.pi), LAYOUT.p_WC)


def _camera_pose(plant: MultibodyPlant) -> RigidTransform:
    if plant.is_finalized() and plant.HasFrameNamed(KINECT_FRAME_NAME):
        frame = plant.GetFrameByName(KINECT_FRAME_NAME)
        return frame.CalcPoseInWorld(plant.CreateDefaultContext())
    return default_X_WC()


def make_depth_camera(intrinsics: CameraIntrinsics, config: KinectConfig) -> DepthRenderCamera:
    """The VTK depth camera of the Kinect (range [z_min, z_max])."""
    core = RenderCameraCore(config.renderer_name, intrinsics.render_camera_info(),
                            ClippingRange(config.clipping_near, config.clipping_far),
                            RigidTransform())
    return DepthRenderCamera(core, DepthRange(config.noise.z_min, config.noise.z_max))


def add_kinect(builder: DiagramBuilder, plant: MultibodyPlant, scene_graph: SceneGraph,
               config: KinectConfig | None = None,
               X_WC: RigidTransform | None = None) -> KinectChain:
    """Adds the Kinect chain, fixed in the world at ``X_WC`` (default: the plant's
    ``kinect`` frame if the plant is finalized and has one, else :func:`default_X_WC`)."""
    config = KinectConfig() if config is None else config
    if not isinstance(config, KinectConfig):
        raise KinectTypeError(f"config must be a KinectConfig, got {type(config).__name__}")
    config.validate()
    if X_WC is None:
        X_WC = _camera_pose(plant)
    elif not isinstance(X_WC, RigidTransform):
        raise KinectTypeError(f"X_WC must be a RigidTransform or None, got {X_WC!r}")
    normals_added = []
    if not scene_graph.HasRenderer(config.renderer_name):
        if plant.geometry_source_is_registered():
            normals_added = make_meshes_renderable(scene_graph, plant.get_source_id())
        if normals_added:
            logging.getLogger(__name__).info(
                "Kinect renders copies with face normals of %s", normals_added)
        scene_graph.AddRenderer(config.renderer_name,
                                MakeRenderEngineVtk(RenderEngineVtkParams()))
    intrinsics = CameraIntrinsics.from_spec(KINECT)
    camera = make_depth_camera(intrinsics, config)
    sensor = builder.AddNamedSystem(
        "kinect_sensor", RgbdSensor(scene_graph.world_frame_id(), X_WC, camera))
    builder.Connect(scene_graph.get_query_output_port(), sensor.query_object_input_port())
    noise = builder.AddNamedSystem(
        "kinect_noise", KinectNoise(intrinsics, config.noise, config.random_seed,
                                    config.rate_hz))
    averager = builder.AddNamedSystem(
        "kinect_averager", FrameAverager(intrinsics.width, intrinsics.height,
                                         config.n_average, config.min_valid_frames,
                                         config.rate_hz))
    correction = builder.AddNamedSystem(
        "kinect_correction", MarkerDepthCorrection(intrinsics, X_WC, LAYOUT.markers,
                                                   config.markers))
    pose = builder.AddNamedSystem("kinect_X_WC", ConstantValueSource(AbstractValue.Make(X_WC)))
    builder.Connect(sensor.depth_image_32F_output_port(), noise.depth_input_port())
    builder.Connect(noise.depth_output_port(), averager.depth_input_port())
    builder.Connect(averager.depth_output_port(), correction.depth_input_port())
    return KinectChain(
        sensor=sensor, noise=noise, averager=averager, correction=correction,
        pose_source=pose, depth_camera=camera, intrinsics=intrinsics, X_WC_value=X_WC,
        depth_raw=sensor.depth_image_32F_output_port(), depth_ideal=noise.ideal_output_port(),
        depth_noisy=noise.depth_output_port(), depth_averaged=averager.depth_output_port(),
        depth_corrected=correction.depth_output_port(), X_WC=pose.get_output_port(),
        acquire=averager.acquire_input_port(), sequence=averager.sequence_output_port(),
        ready=averager.ready_output_port(),
        acquisition_time=averager.acquisition_time_output_port(),
        marker_fit=correction.fit_output_port(),
        marker_residuals=correction.residuals_output_port(), normals_added=normals_added)


def time_depth_frame(build_scene: Callable[[MultibodyPlant, object], None] | None = None,
                     config: KinectConfig | None = None, n_runs: int = 5) -> dict:
    """Wall time of one depth frame through the whole chain: n_average x (render + noise),
    the NaN-aware mean and the marker correction.  ``build_scene(plant, parser)`` adds the
    scene (default: :func:`add_minimal_scene`).  Returns medians over ``n_runs`` [ms] of the
    wall time of each stage and of the whole frame, and the process CPU time of the frame
    (``cpu_total_ms``, less sensitive to other processes on a shared machine)."""
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import AddMultibodyPlantSceneGraph

    config = KinectConfig() if config is None else config
    require_int_at_least("n_runs", n_runs, 1)
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.002)
    (build_scene or add_minimal_scene)(plant, Parser(plant))
    plant.Finalize()
    chain = add_kinect(builder, plant, scene_graph, config)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    query = scene_graph.get_query_output_port().Eval(scene_graph.GetMyContextFromRoot(context))
    noise_ctx = chain.noise.CreateDefaultContext()
    corr_ctx = chain.correction.CreateDefaultContext()
    render = lambda: query.RenderDepthImage(  # noqa: E731
        chain.depth_camera, scene_graph.world_frame_id(), chain.X_WC_value)
    render()  # the first render sets up VTK
    stages = {"render": [], "noise": [], "average": [], "correction": [], "total": [],
              "cpu_total": []}
    for run in range(n_runs):
        t0, c0 = time.perf_counter(), time.process_time()
        frames, t_render, t_noise = [], 0.0, 0.0
        for k in range(config.n_average):
            t = time.perf_counter()
            image = render()
            t_render += time.perf_counter() - t
            t = time.perf_counter()
            chain.noise.depth_input_port().FixValue(noise_ctx, image)
            chain.noise.set_frame(noise_ctx, run * config.n_average + k)
            frames.append(np.array(chain.noise.depth_output_port().Eval(noise_ctx).data[:, :, 0]))
            t_noise += time.perf_counter() - t
        t = time.perf_counter()
        mean = nan_mean_frames(frames, config.min_valid_frames)
        t_mean = time.perf_counter() - t
        t = time.perf_counter()
        chain.correction.depth_input_port().FixValue(corr_ctx, array_to_image(mean))
        chain.correction.depth_output_port().Eval(corr_ctx)
        t_corr = time.perf_counter() - t
        for key, value in zip(stages, (t_render, t_noise, t_mean, t_corr,
                                       time.perf_counter() - t0, time.process_time() - c0)):
            stages[key].append(value * 1e3)
    result = {f"{k}_ms": float(np.median(v)) for k, v in stages.items()}
    result["n_average"] = config.n_average
    result["n_runs"] = n_runs
    return result


def add_minimal_scene(plant: MultibodyPlant, parser=None) -> None:
    """A small static test scene (a fixture for tests and timing, not the cell's models):
    a floor with its top at the bin floor height, a 0.1 m cube on it at the bin centre and
    three marker posts whose top-face centres are at LAYOUT.markers."""
    from pydrake.geometry import Box, Cylinder

    world = plant.world_body()
    x, y = LAYOUT.bin_center_xy
    z0 = LAYOUT.bin_floor_top_z
    grey = np.array([0.6, 0.6, 0.6, 1.0])
    plant.RegisterVisualGeometry(world, RigidTransform([x, y, z0 - 0.01]), Box(2.0, 2.0, 0.02),
                                 "kinect_test_floor", grey)
    plant.RegisterVisualGeometry(world, RigidTransform([x, y, z0 + 0.05]), Box(0.1, 0.1, 0.1),
                                 "kinect_test_cube", grey)
    for i, p in enumerate(LAYOUT.markers):
        height = p[2] - z0
        plant.RegisterVisualGeometry(world, RigidTransform([p[0], p[1], z0 + height / 2]),
                                     Cylinder(MINIMAL_SCENE_MARKER_RADIUS, height),
                                     f"kinect_test_marker_{i + 1}", grey)


MINIMAL_SCENE_MARKER_RADIUS = 0.015  # marker post radius of the minimal scene [m]


def cell_scene(plant: MultibodyPlant, parser) -> None:
    """The cell's static scene: bins, fixtures (markers, feeder, Kinect mount), a floor."""
    from diagrams.cell_models import add_floor
    from diagrams.robot_plant import add_fixtures
    from models.bins import add_bins

    add_bins(plant, parser)
    add_fixtures(plant, parser)
    add_floor(plant)


def main(argv=None) -> int:
    """``python -m diagrams.kinect [--scene minimal|cell] [--runs N]``: prints the timing of
    one depth frame through the chain (see :func:`time_depth_frame`) as JSON."""
    import argparse
    import json

    parser = argparse.ArgumentParser(prog="python -m diagrams.kinect", description=main.__doc__)
    parser.add_argument("--scene", choices=("minimal", "cell"), default="cell")
    parser.add_argument("--runs", type=int, default=5)
    args = parser.parse_args(argv)
    if args.runs < 1:
        parser.error(f"--runs must be >= 1, got {args.runs}")
    scene = cell_scene if args.scene == "cell" else add_minimal_scene
    print(json.dumps({"scene": args.scene, **time_depth_frame(scene, n_runs=args.runs)}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
