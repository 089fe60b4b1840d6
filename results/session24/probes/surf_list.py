"""Session 24 probe: the known-mode benchmark cell's contact (4 rods, seed 0) at given
times: hydroelastic patches and polygons per body pair, and the point contacts.

    python results/session24/probes/surf_list.py 1.3 4.8 5.5 8.5
"""

import collections
import sys

from common import Cell
from pydrake.geometry import HydroelasticContactRepresentation


def main(times: list[float]) -> None:
    c = Cell()
    for t in times:
        c.advance_to(t)
        query = c.plant.get_geometry_query_input_port().Eval(c.pc)
        inspector = query.inspector()

        def body(g, inspector=inspector):
            return inspector.GetName(inspector.GetFrameId(g)).split("::")[-1]

        surfaces, points = query.ComputeContactSurfacesWithFallback(
            HydroelasticContactRepresentation.kPolygon)
        polygons, patches = collections.Counter(), collections.Counter()
        for s in surfaces:
            pair = tuple(sorted((body(s.id_M()), body(s.id_N()))))
            polygons[pair] += s.num_faces()
            patches[pair] += 1
        print(f"t={t} awake={c.awake()} patches={len(surfaces)} points={len(points)}")
        for pair in polygons:
            print(f"  {pair}: {patches[pair]} patches, {polygons[pair]} polygons")


if __name__ == "__main__":
    main([float(x) for x in sys.argv[1:]])
