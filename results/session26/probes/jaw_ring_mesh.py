"""Session 26 probe: would the held rod be cheaper if the jaws touched its ring meshes
instead of its box segments?  The known-mode benchmark cell (4 rods, seed 0) is advanced
to T; then, in the same context, the collision filters are changed so that the jaws touch
the ring meshes and not the ring segments, and the contact and the plant's step alone are
compared (alternating, N steps each, 5 rounds).

    python results/session26/probes/jaw_ring_mesh.py 6.0 50
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "session24" / "probes"))

from common import Cell  # noqa: E402
from pydrake.geometry import (  # noqa: E402
    CollisionFilterDeclaration,
    GeometrySet,
    HydroelasticContactRepresentation,
)

from diagrams.ring_contact import is_ring_mesh  # noqa: E402


def jaw_patches(c) -> tuple[int, int]:
    query = c.plant.get_geometry_query_input_port().Eval(c.pc)
    inspector = query.inspector()
    surfaces, _ = query.ComputeContactSurfacesWithFallback(
        HydroelasticContactRepresentation.kPolygon)
    jaw = [s for s in surfaces
           if any("jaw" in inspector.GetName(g) for g in (s.id_M(), s.id_N()))]
    return len(jaw), sum(s.num_faces() for s in jaw)


def main(t: float, n: int) -> None:
    c = Cell()
    c.advance_to(t)
    sg = c.cell.diagram.GetSubsystemByName("scene_graph")
    sg_ctx = sg.GetMyMutableContextFromRoot(c.ctx)
    inspector = sg.model_inspector()
    plant = c.plant
    jaws = [g for j in c.cell.robot.jaw_joints
            for g in plant.GetCollisionGeometriesForBody(j.child_body())]
    meshes, segments = [], []
    for m in c.cell.part_instances:
        (b,) = plant.GetBodyIndices(m)
        for g in plant.GetCollisionGeometriesForBody(plant.get_body(b)):
            name = inspector.GetName(g).rsplit("::", 1)[-1]
            if is_ring_mesh(name):
                meshes.append(g)
            elif name != "c18":
                segments.append(g)
    print(f"t={t} awake={c.awake()}")
    before = jaw_patches(c)
    manager = sg.collision_filter_manager(sg_ctx)
    ms = {"segments": [], "meshes": []}
    for _ in range(5):
        ms["segments"].append(c.plant_step_ms(n))
        # (transient: the sleeper holds transient filters of its own)
        swap = manager.ApplyTransient(CollisionFilterDeclaration()
                                      .ExcludeBetween(GeometrySet(jaws), GeometrySet(segments))
                                      .AllowBetween(GeometrySet(jaws), GeometrySet(meshes)))
        after = jaw_patches(c)
        ms["meshes"].append(c.plant_step_ms(n))
        manager.RemoveDeclaration(swap)
    print(f"  jaws on segments: {before[0]} patches, {before[1]} polygons, plant "
          f"{sorted(ms['segments'])[2]:.2f} ms a step (median of 5)")
    print(f"  jaws on ring meshes: {after[0]} patches, {after[1]} polygons, plant "
          f"{sorted(ms['meshes'])[2]:.2f} ms a step (median of 5)")


if __name__ == "__main__":
    main(float(sys.argv[1]), int(sys.argv[2]))
