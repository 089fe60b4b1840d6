"""add_kinect: wiring, renderer, camera pose, config YAML, and a simulated acquisition."""

import math
from dataclasses import replace

import numpy as np
import pytest
from kinect_scenes import build_minimal
from pydrake.common.yaml import yaml_load_typed
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from diagrams.kinect import KinectConfig, add_kinect, default_X_WC, time_depth_frame
from models.specs import LAYOUT
from systems.kinect.errors import KinectTypeError, KinectValueError
from systems.kinect.marker_correction import FitStatus


def test_default_pose_and_ports():
    diagram, chain, _, scene_graph = build_minimal()
    assert scene_graph.HasRenderer(KinectConfig().renderer_name)
    X = default_X_WC()
    np.testing.assert_allclose(X.translation(), LAYOUT.p_WC)
    np.testing.assert_allclose(X.rotation().matrix(),
                               RotationMatrix.MakeXRotation(math.pi).matrix())
    ctx = diagram.CreateDefaultContext()
    X_port = chain.X_WC.Eval(chain.pose_source.GetMyContextFromRoot(ctx))
    np.testing.assert_allclose(X_port.GetAsMatrix4(), X.GetAsMatrix4())
    assert chain.acquire.get_name() == "acquire"
    assert chain.intrinsics.width == 640 and chain.intrinsics.height == 480


def test_simulated_acquisition_is_corrected():
    config = KinectConfig(random_seed=3)
    builder = DiagramBuilder()
    from diagrams.kinect import add_minimal_scene
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.002)
    add_minimal_scene(plant)
    plant.Finalize()
    chain = add_kinect(builder, plant, scene_graph, config)
    trigger = builder.AddSystem(ConstantVectorSource([1.0]))
    builder.Connect(trigger.get_output_port(), chain.acquire)
    simulator = Simulator(builder.Build())
    simulator.AdvanceTo(0.15)
    root = simulator.get_context()
    actx = chain.averager.GetMyContextFromRoot(root)
    assert chain.sequence.Eval(actx)[0] == 1 and chain.ready.Eval(actx)[0] == 1
    cctx = chain.correction.GetMyContextFromRoot(root)
    fit = chain.marker_fit.Eval(cctx)
    assert fit.status == FitStatus.BIAS_AND_SCALE
    drift = config.noise.drift
    assert fit.bias + fit.scale * 1.0 == pytest.approx(
        drift.bias_start + drift.scale_start * 1.0, abs=1.5e-3)
    ideal = chain.depth_ideal.Eval(chain.noise.GetMyContextFromRoot(root)).data[:, :, 0]
    corrected = chain.depth_corrected.Eval(cctx).data[:, :, 0]
    floor = np.zeros(ideal.shape, bool)
    floor[40:140, 20:200] = True
    assert abs(np.nanmean(corrected[floor] - ideal[floor])) < 2e-3
    assert np.isnan(chain.depth_raw.Eval(chain.sensor.GetMyContextFromRoot(root)).data).sum() \
        == 0  # Drake's raw image (0 / inf off range), NaN only from KinectNoise on


def test_camera_pose_from_the_plants_kinect_frame():
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.002)
    from pydrake.multibody.tree import FixedOffsetFrame
    X_WK = RigidTransform(RotationMatrix.MakeXRotation(math.pi), [0.3, 0.1, 1.2])
    plant.AddFrame(FixedOffsetFrame("kinect", plant.world_frame(), X_WK))
    plant.Finalize()
    chain = add_kinect(builder, plant, scene_graph)
    np.testing.assert_allclose(chain.X_WC_value.GetAsMatrix4(), X_WK.GetAsMatrix4())
    X_explicit = RigidTransform([0.0, 0.0, 2.0])
    builder2 = DiagramBuilder()
    plant2, sg2 = AddMultibodyPlantSceneGraph(builder2, 0.002)
    plant2.Finalize()
    assert add_kinect(builder2, plant2, sg2, X_WC=X_explicit).X_WC_value.IsExactlyEqualTo(
        X_explicit)


def test_config_yaml_and_errors():
    text = """
random_seed: 5
n_average: 4
noise: {shadows: false, drift: {enabled: false}}
markers: {window_half_px: 2}
"""
    config = yaml_load_typed(schema=KinectConfig, data=text)
    assert config.n_average == 4 and not config.noise.shadows
    assert not config.noise.drift.enabled and config.markers.window_half_px == 2
    config.validate()
    with pytest.raises(KinectValueError, match="min_valid_frames"):
        replace(KinectConfig(), n_average=1).validate()
    with pytest.raises(KinectValueError, match="clipping"):
        replace(KinectConfig(), clipping_far=3.0).validate()
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.002)
    plant.Finalize()
    with pytest.raises(KinectTypeError, match="config"):
        add_kinect(builder, plant, scene_graph, config={"n_average": 3})
    with pytest.raises(KinectTypeError, match="X_WC"):
        add_kinect(builder, plant, scene_graph, X_WC=np.eye(4))


def test_time_depth_frame_reports_every_stage():
    result = time_depth_frame(n_runs=1)
    for key in ("render_ms", "noise_ms", "average_ms", "correction_ms", "total_ms"):
        assert result[key] > 0
    assert result["total_ms"] >= result["render_ms"] + result["noise_ms"]
    with pytest.raises(KinectValueError, match="n_runs"):
        time_depth_frame(n_runs=0)


def test_obj_without_normals_is_rendered_through_a_copy_with_normals(tmp_path):
    """VTK refuses OBJ files without normals: add_kinect renders a copy with face normals."""
    from pydrake.geometry import Mesh, Role

    quad = "v -0.1 -0.1 0\nv 0.1 -0.1 0\nv 0.1 0.1 0\nv -0.1 0.1 0\n"
    (tmp_path / "bare.obj").write_text(quad + "f 1 2 3 4\n")
    (tmp_path / "normals.obj").write_text(quad + "vn 0 0 1\nf 1//1 2//1 3//1\nf 1//1 3//1 4//1\n")
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.002)
    x, y = LAYOUT.bin_center_xy
    for name, dx, z in (("bare", -0.15, 0.2), ("normals", 0.15, 0.1)):
        plant.RegisterVisualGeometry(plant.world_body(), RigidTransform([x + dx, y, z]),
                                     Mesh(str(tmp_path / f"{name}.obj"), 2.0), name,
                                     np.array([1.0, 1.0, 1.0, 1.0]))
    plant.Finalize()
    chain = add_kinect(builder, plant, scene_graph)
    assert chain.normals_added == [str(tmp_path / "bare.obj")]
    n_illustration = scene_graph.model_inspector().NumGeometriesWithRole(Role.kIllustration)
    assert n_illustration == 2  # Meshcat keeps the originals
    context = builder.Build().CreateDefaultContext()
    depth = chain.depth_ideal.Eval(chain.noise.GetMyContextFromRoot(context)).data[:, :, 0]
    p_W = [[x - 0.15, y, 0.2], [x - 0.15 + 0.19, y + 0.19, 0.2], [x - 0.15, y + 0.21, 0.2],
           [x + 0.15, y, 0.1]]
    uvz = chain.intrinsics.project_world(chain.X_WC_value, p_W)
    (u, v, z), (u_in, v_in, _), (u_out, v_out, _), (un, vn, zn) = uvz
    assert depth[round(v), round(u)] == pytest.approx(z, abs=1e-4)  # rendered, scaled x2
    assert depth[round(v_in), round(u_in)] == pytest.approx(z, abs=1e-4)
    assert np.isnan(depth[round(v_out), round(u_out)])
    assert depth[round(vn), round(un)] == pytest.approx(zn, abs=1e-4)


def test_a_reset_reproduces_the_acquisition_and_the_seed_changes_it():
    def acquire(seed: int, repeats: int = 1):
        from diagrams.kinect import add_minimal_scene

        builder = DiagramBuilder()
        plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.002)
        add_minimal_scene(plant)
        plant.Finalize()
        chain = add_kinect(builder, plant, scene_graph, KinectConfig(random_seed=seed))
        trigger = builder.AddSystem(ConstantVectorSource([1.0]))
        builder.Connect(trigger.get_output_port(), chain.acquire)
        diagram = builder.Build()
        simulator = Simulator(diagram)
        images = []
        for _ in range(repeats):
            simulator.get_mutable_context().SetTimeStateAndParametersFrom(
                diagram.CreateDefaultContext())
            simulator.Initialize()
            simulator.AdvanceTo(0.15)
            cctx = chain.correction.GetMyContextFromRoot(simulator.get_context())
            images.append(np.array(chain.depth_corrected.Eval(cctx).data))
        return images

    first, again = acquire(4, repeats=2)
    np.testing.assert_array_equal(first, again)
    (other,) = acquire(5)
    assert not np.array_equal(first, other, equal_nan=True)
