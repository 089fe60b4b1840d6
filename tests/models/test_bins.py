"""Bins: generated SDFs, interior bounds, geometry placement and a part resting on the floor."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from pydrake.geometry import Box
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant
from pydrake.multibody.tree import SpatialInertia, UnitInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from diagrams.plant_config import PART_CONTACT, cell_plant_config, proximity_properties
from models.bins import add_bins, bin_interior_bounds, drop_bin_interior_bounds, inside_box
from models.bins.generate import (
    BIN_SDF,
    DROP_BIN_SDF,
    bin_geometry,
    bin_sdf,
    drop_bin_geometry,
)
from models.specs import LAYOUT


def test_committed_sdfs_are_generated_from_layout(same_text):
    assert same_text(BIN_SDF.read_text(), bin_sdf(bin_geometry(LAYOUT)))
    assert same_text(DROP_BIN_SDF.read_text(), bin_sdf(drop_bin_geometry(LAYOUT)))


def test_interior_bounds_follow_layout():
    lo, hi = bin_interior_bounds()
    cx, cy = LAYOUT.bin_center_xy
    np.testing.assert_allclose((lo + hi)[:2] / 2, [cx, cy])
    np.testing.assert_allclose((hi - lo)[:2], LAYOUT.bin_inner_size)
    assert lo[2] == LAYOUT.bin_floor_top_z
    assert hi[2] == pytest.approx(LAYOUT.bin_floor_top_z + LAYOUT.bin_wall_height)
    lo_d, hi_d = drop_bin_interior_bounds()
    np.testing.assert_allclose((hi_d - lo_d)[:2], LAYOUT.drop_bin_inner_size)
    assert inside_box(np.array([cx, cy, 0.05]), (lo, hi))
    assert not inside_box(np.array([cx, cy, 0.0]), (lo, hi))
    assert list(inside_box(np.array([[cx, cy, 0.05], [cx + 1, cy, 0.05]]), (lo, hi))) == [
        True,
        False,
    ]


def _build(layout=LAYOUT, with_box=False):
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(cell_plant_config(), builder)
    models = add_bins(plant, Parser(plant), layout)
    box = None
    if with_box:
        size = 0.04
        inertia = SpatialInertia(0.3, np.zeros(3), UnitInertia.SolidBox(size, size, size))
        box = plant.AddRigidBody("box", plant.AddModelInstance("box"), inertia)
        plant.RegisterCollisionGeometry(
            box, RigidTransform(), Box(size, size, size), "box", proximity_properties(PART_CONTACT)
        )
    plant.Finalize()
    diagram = builder.Build()
    return diagram, plant, scene_graph, models, box


@pytest.mark.parametrize("shift", [0.0, 0.05])
def test_collision_walls_bound_the_interior(shift):
    layout = dataclasses.replace(
        LAYOUT, bin_center_xy=(LAYOUT.bin_center_xy[0] + shift, LAYOUT.bin_center_xy[1])
    )
    diagram, plant, scene_graph, models, _ = _build(layout)
    lo, hi = models.bin_interior
    context = diagram.CreateDefaultContext()
    query = scene_graph.get_query_output_port().Eval(scene_graph.GetMyContextFromRoot(context))
    centre = np.array([*((lo + hi)[:2] / 2), lo[2] + 0.03])
    inspector = query.inspector()
    d = {}
    for r in query.ComputeSignedDistanceToPoint(centre):
        if plant.GetBodyFromFrameId(inspector.GetFrameId(r.id_G)).name() == "bin":
            d[inspector.GetName(r.id_G).split("::")[-1]] = r.distance
    ix, iy = layout.bin_inner_size
    assert d["floor"] == pytest.approx(0.03, abs=1e-9)
    for wall, expected in (("wall_px", ix / 2), ("wall_nx", ix / 2), ("wall_py", iy / 2),
                           ("wall_ny", iy / 2)):
        assert d[wall] == pytest.approx(expected, abs=1e-9)


def test_box_dropped_into_bin_rests_on_the_floor():
    diagram, plant, _, models, box = _build(with_box=True)
    lo, hi = models.bin_interior
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    p0 = np.array([*((lo + hi)[:2] / 2), lo[2] + 0.05])
    plant.SetFreeBodyPose(plant_context, box, RigidTransform(p0))
    simulator.AdvanceTo(0.6)
    X_WB = plant.EvalBodyPoseInWorld(plant_context, box)
    # Hydroelastic penetration ~ (m g / A) / E * (size / 2) = 4 um: the box rests flat.
    assert X_WB.translation()[2] == pytest.approx(lo[2] + 0.02, abs=0.1e-3)
    np.testing.assert_allclose(X_WB.rotation().matrix(), np.eye(3), atol=1e-3)
    v = plant.EvalBodySpatialVelocityInWorld(plant_context, box)
    assert np.linalg.norm(v.translational()) < 1e-3
