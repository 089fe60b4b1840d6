"""Session 23 probe: the known-mode cell with the bins' slabs as compliant Convex shapes.

    python results/session23/convex_slabs/convex_floor_probe.py SUFFIX T_END [--no-refilter]

Changes every bin collision geometry whose name ends with SUFFIX ("floor": the floors,
"": every slab) into a Convex of the same box (``SceneGraph.ChangeShape`` after
``Finalize``), then makes the bins compliant as the cell does and runs the 4-rod
benchmark cell to T_END [s].  With ``--no-refilter`` the run stops at the first contact
(session 23: ``std::bad_alloc`` at 0.942 s with the floors): the changed shape loses the
plant's filter between welded bodies, and the probe prints the contact pairs there (the
floor against its own walls and the cell floor).  By default the filter is declared again
(``ExcludeWithin`` the geometry of every body welded to the world) and the run goes on.
"""

import itertools
import sys

import numpy as np
from pydrake.all import (
    CollisionFilterDeclaration,
    Convex,
    GeometrySet,
    HydroelasticContactRepresentation,
    InMemoryMesh,
    MemoryFile,
    MeshSource,
)

import diagrams.station as st
from diagrams.cell_run import start_cell
from diagrams.pile import PileConfig


def box_as_convex(box) -> Convex:
    half = np.array([box.width(), box.depth(), box.height()]) / 2
    corners = [half * np.array(s) for s in itertools.product((-1, 1), repeat=3)]
    obj = "".join(f"v {x:.9g} {y:.9g} {z:.9g}\n" for x, y, z in corners) + "f 1 2 4\n"
    return Convex(MeshSource(InMemoryMesh(mesh_file=MemoryFile(obj, ".obj", "slab"))))


def main(suffix: str, t_end: float, refilter: bool) -> None:
    original = st.make_bins_compliant

    def patched(plant, scene_graph, modulus=3.0e6):
        inspector = scene_graph.model_inspector()
        for name in st.BIN_INSTANCES:
            if not plant.HasModelInstanceNamed(name):
                continue
            for b in plant.GetBodyIndices(plant.GetModelInstanceByName(name)):
                for g in plant.GetCollisionGeometriesForBody(plant.get_body(b)):
                    if inspector.GetName(g).endswith(suffix):
                        scene_graph.ChangeShape(plant.get_source_id(), g,
                                                box_as_convex(inspector.GetShape(g)))
        original(plant, scene_graph, modulus)
        if refilter:
            static = [g for body in plant.GetBodiesWeldedTo(plant.world_body())
                      for g in plant.GetCollisionGeometriesForBody(body)]
            scene_graph.collision_filter_manager().Apply(
                CollisionFilterDeclaration().ExcludeWithin(GeometrySet(static)))

    st.make_bins_compliant = patched
    options = st.CellOptions(pile=PileConfig(pile_type="piston_rods", n_parts=4,
                                             random_seed=0), mode="known", cycles=2)
    cell, sim, ctx = start_cell(options)
    plant = cell.plant
    pc = plant.GetMyContextFromRoot(ctx)
    t, step = 0.0, 0.002
    while t < t_end - 1e-9:
        t = round(t + step, 9)
        try:
            sim.AdvanceTo(t)
        except Exception as error:  # noqa: BLE001 - a probe: report what stopped it
            print(f"stopped at {t} s: {str(error)[:200]}")
            query = plant.get_geometry_query_input_port().Eval(pc)
            name = query.inspector().GetName
            surfaces, points = query.ComputeContactSurfacesWithFallback(
                HydroelasticContactRepresentation.kPolygon)
            print("surfaces", [(name(s.id_M()), name(s.id_N()), s.num_faces())
                               for s in surfaces][:12])
            print("points", [(name(p.id_A), name(p.id_B)) for p in points][:12])
            return
        if abs(t / options.sleep.period - round(t / options.sleep.period)) < 1e-6:
            cell.sleeper.update(ctx)
    print(f"ran to {t} s")


if __name__ == "__main__":
    main(sys.argv[1], float(sys.argv[2]), "--no-refilter" not in sys.argv[3:])
