"""Ring meshes for the piston rods' contact with the bins (``CellOptions.ring_meshes``).

The rod's collision model is its two rings as 10 + 8 box segments (the bores stay open,
``models.parts.library``) and the shank as a box.  A rigid rod lying on a compliant bin
floor then touches it with one hydroelastic patch per segment: ~19 polygons each, ~360 a
rod, the largest cost of the known-mode cell while rods lie awake in the bin
(``results/session24/README.md``).  With this option each ring also gets one rigid surface
mesh, the exact outline of its segments' union (an n-gon annulus prism, ``ring_obj``), and
the rods touch the bins through these meshes instead of through the segments: one patch a
ring, ~150 polygons a rod.  The segments keep every other contact (the jaws, other parts,
the feeder, the floor); the meshes touch nothing but the bins; the shank keeps its own.

``results/session25/probes/ring_proxy.py`` measures it on rods lying on the compliant
floor: CPU per 2 ms step 1.12 -> 0.53 ms for one rod, 4.45 -> 1.95 ms for four, the same
rest height within 0.002 mm, a 0.4 rad/s spin stopped after 0.035 vs 0.033 deg.
"""

from __future__ import annotations

import hashlib
import math
import os
import tempfile
from pathlib import Path

from pydrake.geometry import (
    AddRigidHydroelasticProperties,
    CollisionFilterDeclaration,
    GeometrySet,
    Mesh,
    ProximityProperties,
    Role,
)
from pydrake.math import RigidTransform

from diagrams.pile import part_body
from models.parts.library import RING_SEGMENTS_BIG, RING_SEGMENTS_SMALL
from models.specs import PISTON_ROD, PistonRodSpec

RING_MESH_NAME = "bin_contact_ring"  # the meshes' geometry names start with this
RING_MESH_HINT = 0.005  # rigid-hydroelastic resolution hint [m] (a mesh ignores it)


def rod_rings(spec: PistonRodSpec = PISTON_ROD) -> tuple[tuple, ...]:
    """The rod's rings as ``models.parts.inertia.ring_segments`` builds them: (centre x [m],
    segments n, inner apothem = bore radius [m], outer vertex radius = OD / 2 [m],
    thickness [m])."""
    return ((0.0, RING_SEGMENTS_BIG, spec.big_end_bore / 2, spec.big_end_od / 2,
             spec.ring_thickness),
            (spec.center_distance, RING_SEGMENTS_SMALL, spec.small_end_bore / 2,
             spec.small_end_od / 2, spec.ring_thickness))


def ring_obj(path: Path, cx: float, n: int, r_in: float, r_out: float, h: float) -> Path:
    """Write the union of ``ring_segments(r_in, r_out, h, (cx, 0, 0), n)`` as a closed OBJ
    surface (outward normals): the prism between the outer n-gon (vertex radius r_out) and
    the inner n-gon of apothem r_in, its vertices at angles pi / n + 2 pi k / n."""
    if not (n >= 3 and 0 < r_in < r_out * math.cos(math.pi / n) and h > 0):
        raise ValueError(f"ring needs n >= 3, 0 < r_in < r_out cos(pi/n), h > 0; got n={n}, "
                         f"r_in={r_in}, r_out={r_out}, h={h}")
    verts = []
    for radius in (r_out, r_in / math.cos(math.pi / n)):
        for z in (-h / 2, h / 2):
            for k in range(n):
                a = math.pi / n + 2 * math.pi * k / n
                verts.append((cx + radius * math.cos(a), radius * math.sin(a), z))

    def v(outer: bool, top: bool, k: int) -> int:  # 1-based OBJ index
        return 1 + (0 if outer else 2 * n) + (n if top else 0) + k % n

    faces = []
    for k in range(n):
        o0, o1, ot0, ot1 = v(True, False, k), v(True, False, k + 1), v(True, True, k), \
            v(True, True, k + 1)
        i0, i1, it0, it1 = v(False, False, k), v(False, False, k + 1), v(False, True, k), \
            v(False, True, k + 1)
        faces += [(o0, o1, ot1), (o0, ot1, ot0)]  # outer side
        faces += [(i0, it1, i1), (i0, it0, it1)]  # bore side
        faces += [(ot0, ot1, it1), (ot0, it1, it0)]  # top (+z)
        faces += [(o0, i1, o1), (o0, i0, i1)]  # bottom (-z)
    path.write_text("".join(f"v {x:.9g} {y:.9g} {z:.9g}\n" for x, y, z in verts)
                    + "".join(f"f {a} {b} {c}\n" for a, b, c in faces))
    return path


MESH_DIR = Path(tempfile.gettempdir()) / "bincell_ring_meshes"  # shared by every process


def _ring_meshes() -> list[Path]:
    """The rod's ring meshes as OBJ files, named by their parameters and written once (by
    whichever process comes first: a complete file is moved into place)."""
    MESH_DIR.mkdir(parents=True, exist_ok=True)
    paths = []
    for ring in rod_rings():
        key = hashlib.sha256(repr(ring).encode()).hexdigest()[:16]
        path = MESH_DIR / f"ring_{key}.obj"
        if not path.exists():
            tmp = MESH_DIR / f".{path.name}.{os.getpid()}"
            os.replace(ring_obj(tmp, *ring), path)
        paths.append(path)
    return paths


def is_ring_mesh(name: str) -> bool:
    """Whether a geometry (by its name, scoped or not) is one of the ring meshes."""
    return name.rsplit("::", 1)[-1].startswith(RING_MESH_NAME)


def add_ring_meshes(plant, scene_graph, rod_instances) -> list:
    """Register the ring meshes on each rod (before ``plant.Finalize()``), with the rod's
    own contact material; their ids."""
    inspector = scene_graph.model_inspector()
    paths = _ring_meshes()
    ids = []
    for m in rod_instances:
        body = part_body(plant, m)
        segment = plant.GetCollisionGeometriesForBody(body)[0]
        old = inspector.GetProximityProperties(segment)
        props = ProximityProperties()
        for key, value in old.GetPropertiesInGroup("material").items():
            props.AddProperty("material", key, value.get_value())
        AddRigidHydroelasticProperties(RING_MESH_HINT, props)
        for i, path in enumerate(paths):
            ids.append(plant.RegisterCollisionGeometry(
                body, RigidTransform(), Mesh(str(path)), f"{RING_MESH_NAME}_{i}", props))
    return ids


def filter_ring_contact(plant, scene_graph, rod_instances, bin_instances) -> None:
    """After ``Finalize``: the rods' ring segments no longer touch the bins, and the ring
    meshes touch nothing but the bins."""
    inspector = scene_graph.model_inspector()
    rings = RING_SEGMENTS_BIG + RING_SEGMENTS_SMALL
    meshes, segments = [], []
    for m in rod_instances:
        for g in plant.GetCollisionGeometriesForBody(part_body(plant, m)):
            name = inspector.GetName(g).rsplit("::", 1)[-1]
            if is_ring_mesh(name):
                meshes.append(g)
            elif name[:1] == "c" and name[1:].isdigit() and int(name[1:]) < rings:
                segments.append(g)  # models.parts.generate names the solids c00, c01, ...
    if not meshes:
        return
    bins = [g for m in bin_instances for b in plant.GetBodyIndices(m)
            for g in plant.GetCollisionGeometriesForBody(plant.get_body(b))]
    skip = set(bins) | set(meshes)
    others = [g for g in inspector.GetAllGeometryIds(Role.kProximity) if g not in skip]
    scene_graph.collision_filter_manager().Apply(
        CollisionFilterDeclaration()
        .ExcludeBetween(GeometrySet(segments), GeometrySet(bins))
        .ExcludeBetween(GeometrySet(meshes), GeometrySet(others))
        .ExcludeWithin(GeometrySet(meshes)))
