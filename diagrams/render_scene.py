"""A render-only SceneGraph for the Kinect, posed only when a frame is rendered.

SceneGraph updates the poses of every dynamic perception geometry in every render engine
whenever its pose cache is evaluated, i.e. at every plant step (the plant's contact query
evaluates it).  With RenderEngineVtk that cost ~20 us per dynamic perception geometry
(measured in the cell: 0.93 ms of pose update per 2 ms step with ~40 of them, 0.08 ms
without a renderer).

``add_render_scene`` adds a second SceneGraph that holds copies of the plant's perception
geometry only (same shapes, poses in their frames and perception properties; anchored
geometry stays anchored) and carries the renderer.  Its frame poses come from the plant's
body poses through ``RenderPoses``, an output evaluated only when the render SceneGraph's
pose cache is, i.e. only when a camera renders.  The main SceneGraph keeps every role for
contact and Meshcat and has no renderer, so its per-step pose update no longer touches
VTK.  The rendered images are those of the single-SceneGraph cell (tested pixel for pixel
in ``tests/diagrams/test_render_scene.py``).
"""

from __future__ import annotations

from dataclasses import dataclass

from pydrake.common.value import AbstractValue
from pydrake.geometry import (
    FramePoseVector,
    GeometryFrame,
    GeometryInstance,
    MakeRenderEngineVtk,
    PerceptionProperties,
    RenderEngineVtkParams,
    Role,
    SceneGraph,
)
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import DiagramBuilder, LeafSystem


class RenderSceneError(ValueError):
    """The plant cannot be mirrored into a render scene."""


class RenderPoses(LeafSystem):
    """body_poses (the plant's list of X_WB) -> FramePoseVector of the render frames."""

    def __init__(self, frames: list[tuple[object, int]]):
        """``frames``: (render FrameId, plant BodyIndex as int) for every render frame."""
        super().__init__()
        self._frames = list(frames)
        self.body_poses_port = self.DeclareAbstractInputPort(
            "body_poses", AbstractValue.Make([RigidTransform()]))
        self.pose_port = self.DeclareAbstractOutputPort(
            "geometry_pose", lambda: AbstractValue.Make(FramePoseVector()), self._calc,
            prerequisites_of_calc={self.input_port_ticket(self.body_poses_port.get_index())})

    def _calc(self, context, output) -> None:
        X_WB = self.body_poses_port.Eval(context)
        poses = output.get_mutable_value()
        poses.clear()
        for frame_id, body in self._frames:
            poses.set_value(frame_id, X_WB[body])


@dataclass
class RenderScene:
    scene_graph: SceneGraph  # perception geometry only; add the renderer to this one
    poses: RenderPoses
    n_dynamic: int  # perception geometries on moving frames
    n_anchored: int  # perception geometries on the world frame


def add_render_scene(builder: DiagramBuilder, plant: MultibodyPlant,
                     scene_graph: SceneGraph, renderer_name: str | None = None,
                     name: str = "render_scene_graph") -> RenderScene:
    """Add a render-only SceneGraph mirroring ``plant``'s perception geometry in
    ``scene_graph`` (call after ``plant.Finalize()`` and after any change of the perception
    roles, e.g. ``systems.kinect.meshes.make_meshes_renderable``), with a RenderEngineVtk
    named ``renderer_name`` if given."""
    if not plant.is_finalized():
        raise RenderSceneError("add_render_scene: the plant must be finalized")
    if scene_graph.RendererCount() > 0:
        raise RenderSceneError(
            "add_render_scene: the main SceneGraph already has "
            f"{scene_graph.RendererCount()} renderer(s); the render scene replaces them")
    inspector = scene_graph.model_inspector()
    render = builder.AddNamedSystem(name, SceneGraph())
    source = render.RegisterSource("plant_perception")
    world = inspector.world_frame_id()
    frames: dict = {}  # main FrameId -> render FrameId
    pairs: list[tuple[object, int]] = []
    n_dynamic = n_anchored = 0
    for gid in inspector.GetAllGeometryIds(Role.kPerception):
        frame = inspector.GetFrameId(gid)
        instance = GeometryInstance(inspector.GetPoseInFrame(gid),
                                    inspector.GetShape(gid), inspector.GetName(gid))
        if frame == world:
            new = render.RegisterAnchoredGeometry(source, instance)
            n_anchored += 1
        else:
            body = plant.GetBodyFromFrameId(frame)
            if body is None:
                raise RenderSceneError(
                    f"perception geometry {inspector.GetName(gid)!r} is on a frame that "
                    "is no plant body's")
            if frame not in frames:
                frames[frame] = render.RegisterFrame(
                    source, GeometryFrame(inspector.GetName(frame)))
                pairs.append((frames[frame], int(body.index())))
            new = render.RegisterGeometry(source, frames[frame], instance)
            n_dynamic += 1
        render.AssignRole(source, new, PerceptionProperties(
            inspector.GetPerceptionProperties(gid)))
    if renderer_name is not None:
        render.AddRenderer(renderer_name, MakeRenderEngineVtk(RenderEngineVtkParams()))
    poses = builder.AddNamedSystem(name + "_poses", RenderPoses(pairs))
    builder.Connect(plant.get_body_poses_output_port(), poses.body_poses_port)
    builder.Connect(poses.pose_port, render.get_source_pose_port(source))
    return RenderScene(render, poses, n_dynamic, n_anchored)

