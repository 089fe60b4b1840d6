"""Session 25 probe: the known-mode benchmark cell (4 rods, seed 0) with and without
``CellOptions.ring_meshes``: at time T the awake rods, the hydroelastic patches and polygons
and the plant's step alone (CPU).

    PYTHONPATH=results/session24/probes:. python results/session25/probes/ring_cell.py 1.3
"""

import sys

from common import Cell


def main(t: float) -> None:
    for ring_meshes in (False, True):
        c = Cell(ring_meshes=ring_meshes)
        c.advance_to(t)
        res = c.plant.get_contact_results_output_port().Eval(c.pc)
        n = res.num_hydroelastic_contacts()
        poly = sum(res.hydroelastic_contact_info(i).contact_surface().num_faces()
                   for i in range(n))
        print(f"ring_meshes={ring_meshes} t={t} awake={c.awake()} patches {n} polygons {poly} "
              f"plant {c.plant_step_ms(40):.2f} ms a step", flush=True)


if __name__ == "__main__":
    main(float(sys.argv[1]))
