"""Session 26 probe: the held rod's contact in the known-mode benchmark cell (4 rods,
seed 0) at given times: every hydroelastic patch touching a jaw, by geometry pair, with its
polygons, and the plant's step alone.

    python results/session26/probes/held_contact.py 5.5 6.5
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "session24" / "probes"))

from common import Cell  # noqa: E402
from pydrake.geometry import HydroelasticContactRepresentation  # noqa: E402


def main(times: list[float]) -> None:
    c = Cell()
    for t in times:
        c.advance_to(t)
        query = c.plant.get_geometry_query_input_port().Eval(c.pc)
        inspector = query.inspector()
        surfaces, points = query.ComputeContactSurfacesWithFallback(
            HydroelasticContactRepresentation.kPolygon)
        total = sum(s.num_faces() for s in surfaces)
        print(f"t={t} awake={c.awake()} patches={len(surfaces)} polygons={total} "
              f"points={len(points)} plant {c.plant_step_ms(50):.2f} ms a step")
        for s in surfaces:
            names = sorted(inspector.GetName(g) for g in (s.id_M(), s.id_N()))
            if any("jaw" in n for n in names):
                print(f"  {names[0]} | {names[1]}: {s.num_faces()} polygons, "
                      f"area {1e6 * s.total_area():.1f} mm^2")


if __name__ == "__main__":
    main([float(x) for x in sys.argv[1:]])
