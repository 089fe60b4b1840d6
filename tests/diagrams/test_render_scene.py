"""The render-only SceneGraph (diagrams.render_scene): the Kinect sees exactly what it saw
through the cell's single SceneGraph, moving geometry included, and the main SceneGraph
no longer carries a renderer."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.geometry import Role, SceneGraph
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import DiagramBuilder

from diagrams.pile import PileConfig, generate_pile, part_body
from diagrams.render_scene import RenderSceneError, add_render_scene
from diagrams.robot_plant import HOLD_Q
from diagrams.station import CellOptions, build_cell


def _depth(cell, q_arm=None, part_shift=None) -> np.ndarray:
    context = cell.diagram.CreateDefaultContext()
    plant_context = cell.plant.GetMyMutableContextFromRoot(context)
    if q_arm is not None:
        cell.plant.SetPositions(plant_context, cell.robot.rx60, np.asarray(q_arm, float))
    if part_shift is not None:
        body = part_body(cell.plant, cell.part_instances[0])
        X = cell.plant.EvalBodyPoseInWorld(plant_context, body)
        cell.plant.SetFreeBodyPose(plant_context, body,
                                   RigidTransform(X.rotation(), X.translation() + part_shift))
    sensor_context = cell.kinect.sensor.GetMyContextFromRoot(context)
    return np.array(cell.kinect.depth_raw.Eval(sensor_context).data, copy=True)


@pytest.fixture(scope="module")
def cells():
    config = PileConfig(pile_type="piston_rods", n_parts=2, random_seed=0)
    pile = generate_pile(config)
    return {lazy: build_cell(CellOptions(pile=config, lazy_render=lazy), pile=pile)
            for lazy in (True, False)}


def test_the_kinect_renders_the_same_images(cells):
    lazy, single = cells[True], cells[False]
    for kwargs in ({}, {"q_arm": HOLD_Q}, {"part_shift": np.array([0.02, -0.01, 0.03])}):
        np.testing.assert_array_equal(_depth(lazy, **kwargs), _depth(single, **kwargs),
                                      err_msg=f"depth differs for {kwargs}")
    # the comparisons have teeth: the arm over the bin and the moved rod are in the image
    home = _depth(lazy)
    for kwargs in ({"q_arm": HOLD_Q}, {"part_shift": np.array([0.02, -0.01, 0.03])}):
        changed = np.mean(_depth(lazy, **kwargs) != home)
        assert changed > 0.002, (kwargs, changed)


def test_only_the_render_scene_carries_the_renderer(cells):
    systems = {s.get_name(): s for s in cells[True].diagram.GetSystems()}
    main, render = systems["scene_graph"], systems["render_scene_graph"]
    assert main.RendererCount() == 0 and render.RendererCount() == 1
    inspector = render.model_inspector()
    assert inspector.NumGeometriesWithRole(Role.kProximity) == 0
    assert inspector.NumGeometriesWithRole(Role.kPerception) == \
        main.model_inspector().NumGeometriesWithRole(Role.kPerception)
    single = {s.get_name() for s in cells[False].diagram.GetSystems()}
    assert "render_scene_graph" not in single


def test_add_render_scene_needs_a_finalized_plant_and_no_renderer():
    builder = DiagramBuilder()
    plant = builder.AddSystem(MultibodyPlant(0.002))
    scene_graph = builder.AddSystem(SceneGraph())
    plant.RegisterAsSourceForSceneGraph(scene_graph)
    with pytest.raises(RenderSceneError, match="finalized"):
        add_render_scene(builder, plant, scene_graph)
    plant.Finalize()
    from pydrake.geometry import MakeRenderEngineVtk, RenderEngineVtkParams

    scene_graph.AddRenderer("vtk", MakeRenderEngineVtk(RenderEngineVtkParams()))
    with pytest.raises(RenderSceneError, match="renderer"):
        add_render_scene(builder, plant, scene_graph)
