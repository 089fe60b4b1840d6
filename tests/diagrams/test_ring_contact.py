"""diagrams.ring_contact (CellOptions.ring_meshes): each ring mesh is the exact outline of
its box segments, a closed surface with outward normals; in the cell the meshes touch the
bins only and the segments everything but the bins."""

import math

import numpy as np
import pytest

from diagrams.pile import PileConfig
from diagrams.ring_contact import is_ring_mesh, ring_obj, rod_rings
from diagrams.station import CellOptions, CellOptionsError, build_cell
from models.parts.inertia import ring_segments


def _read_obj(path):
    v, f = [], []
    for line in path.read_text().splitlines():
        kind, *rest = line.split()
        if kind == "v":
            v.append([float(x) for x in rest])
        elif kind == "f":
            f.append([int(x) - 1 for x in rest])
    return np.array(v), np.array(f)


@pytest.mark.parametrize("ring", rod_rings(), ids=["big_end", "small_end"])
def test_the_mesh_is_a_closed_outward_surface_of_the_annulus_volume(tmp_path, ring):
    cx, n, r_in, r_out, h = ring
    v, f = _read_obj(ring_obj(tmp_path / "r.obj", *ring))
    edges = {}
    for tri in f:
        for a, b in zip(tri, np.roll(tri, -1)):
            edges[(a, b)] = edges.get((a, b), 0) + 1
    # closed and consistently oriented: every directed edge once, its reverse once
    assert all(count == 1 and edges.get((b, a)) == 1 for (a, b), count in edges.items())
    volume = sum(np.dot(v[a], np.cross(v[b], v[c])) for a, b, c in f) / 6.0
    outer = 0.5 * n * r_out ** 2 * math.sin(2 * math.pi / n)
    inner = n * r_in ** 2 * math.tan(math.pi / n)  # the n-gon of apothem r_in
    assert volume == pytest.approx(h * (outer - inner), rel=1e-9)  # > 0: normals outward


@pytest.mark.parametrize("ring", rod_rings(), ids=["big_end", "small_end"])
def test_the_mesh_outlines_exactly_the_union_of_the_ring_segments(ring):
    """Points of the plane z = 0: inside a segment box <=> inside the mesh's annulus."""
    cx, n, r_in, r_out, h = ring
    boxes = ring_segments(r_in, r_out, h, (cx, 0.0, 0.0), n=n)
    rng = np.random.default_rng(0)
    p = rng.uniform(-1.1 * r_out, 1.1 * r_out, size=(20000, 2)) + [cx, 0.0]

    def in_box(s):
        c, s_, yaw = np.array(s.xyz[:2]), np.array(s.dims[:2]), s.rpy[2]
        R = np.array([[math.cos(yaw), math.sin(yaw)], [-math.sin(yaw), math.cos(yaw)]])
        q = (p - c) @ R.T
        return np.all(np.abs(q) <= s_ / 2, axis=1)

    in_union = np.any([in_box(s) for s in boxes], axis=0)
    # the annulus: inside the outer n-gon (apothem r_out cos(pi/n)) and outside the inner
    # one (apothem r_in), faces normal to the angles 2 pi k / n
    a = 2 * np.pi * np.arange(n) / n
    d = (p - [cx, 0.0]) @ np.stack([np.cos(a), np.sin(a)])
    in_annulus = (d.max(axis=1) <= r_out * math.cos(math.pi / n)) & (d.max(axis=1) >= r_in)
    near = np.abs(d.max(axis=1) - r_in) < 1e-6  # on the bore's faces: either way
    assert np.array_equal(in_union[~near], in_annulus[~near])
    assert in_union.sum() > 1000


def test_a_bad_ring_is_refused(tmp_path):
    with pytest.raises(ValueError, match="r_in < r_out cos"):
        ring_obj(tmp_path / "r.obj", 0.0, 8, 0.03, 0.03, 0.02)


def test_ring_meshes_need_compliant_bins():
    with pytest.raises(CellOptionsError, match="ring_meshes needs compliant_bins"):
        CellOptions(ring_meshes=True, compliant_bins=False).validate()


def test_in_the_cell_the_meshes_touch_only_the_bins():
    """The default cell (compliant bins, ring_meshes None) has the meshes; False has none."""
    cell = build_cell(CellOptions(pile=PileConfig(pile_type="piston_rods", n_parts=2,
                                                  random_seed=0)))
    plant = cell.plant
    inspector = cell.diagram.GetSubsystemByName("scene_graph").model_inspector()

    def can_touch(a, b):
        return not inspector.CollisionFiltered(a, b)

    bins = [g for name in ("bin", "drop_bin")
            for b in plant.GetBodyIndices(plant.GetModelInstanceByName(name))
            for g in plant.GetCollisionGeometriesForBody(plant.get_body(b))]
    meshes, rings, shank = [], [], []
    for m in cell.part_instances:
        (b,) = plant.GetBodyIndices(m)
        for g in plant.GetCollisionGeometriesForBody(plant.get_body(b)):
            name = inspector.GetName(g).rsplit("::", 1)[-1]
            (meshes if is_ring_mesh(name) else shank if name == "c18" else rings).append(g)
    assert (len(meshes), len(rings), len(shank)) == (2 * 2, 2 * 18, 2)  # two rods
    jaws = [g for j in cell.robot.jaw_joints
            for g in plant.GetCollisionGeometriesForBody(j.child_body())]
    assert all(can_touch(g, b) for g in meshes for b in bins)
    assert not any(can_touch(g, o) for g in meshes for o in rings + shank + jaws + meshes
                   if g != o)
    assert not any(can_touch(g, b) for g in rings for b in bins)
    assert all(can_touch(g, b) for g in shank for b in bins)
    assert all(can_touch(g, j) for g in rings for j in jaws)
    # turned off, the cell has no ring mesh and the segments touch the bins
    plain = build_cell(CellOptions(pile=PileConfig(pile_type="piston_rods", n_parts=2,
                                                   random_seed=0), ring_meshes=False))
    inspector = plain.diagram.GetSubsystemByName("scene_graph").model_inspector()
    names = [inspector.GetName(g) for g in inspector.GetAllGeometryIds()]
    assert not any(is_ring_mesh(n) for n in names)
