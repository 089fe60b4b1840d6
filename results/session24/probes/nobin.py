"""Session 24 probe: the plant's step at states of the known-mode benchmark cell (4 rods,
seed 0) with and without the rods' contact with the bin (a transient collision filter).

    python results/session24/probes/nobin.py 1.3 2.5 4.8 8.5

Not the cell's physics: it measures what the rod-bin contact costs of a step.
"""

import sys

from common import Cell
from pydrake.geometry import CollisionFilterDeclaration, GeometrySet


def main(times: list[float]) -> None:
    c = Cell()
    sg = c.cell.diagram.GetSubsystemByName("scene_graph")
    inspector = sg.model_inspector()
    rods, bin_geometry = [], []
    for g in inspector.GetAllGeometryIds():
        frame = inspector.GetName(inspector.GetFrameId(g))
        if "piston_rod" in frame:
            rods.append(g)
        elif frame.split("::")[-1] == "bin":
            bin_geometry.append(g)
    for t in times:
        c.advance_to(t)
        with_bin = c.plant_step_ms()
        manager = sg.collision_filter_manager(sg.GetMyMutableContextFromRoot(c.ctx))
        declared = manager.ApplyTransient(CollisionFilterDeclaration().ExcludeBetween(
            GeometrySet(rods), GeometrySet(bin_geometry)))
        without = c.plant_step_ms()
        manager.RemoveDeclaration(declared)
        print(f"t={t} awake={c.awake()} plant={with_bin:.2f} ms, without the rod-bin "
              f"contact {without:.2f} ms", flush=True)


if __name__ == "__main__":
    main([float(x) for x in sys.argv[1:]])
