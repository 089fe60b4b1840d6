"""Session 25 probe: does a mesh resolution hint change the rods' contact with the bin?
Replaces the hint that ``diagrams.station`` gives the parts (``parts``: the rigid rods,
their own 4.3 mm otherwise) or the bins (``bins``: compliant, 10 mm otherwise), builds the
known-mode benchmark cell (4 rods, seed 0) and prints, at each time T, the hydroelastic
patches and polygons and the plant's step.  HINT 0 keeps the cell's own hints.

    PYTHONPATH=results/session24/probes:. python results/session25/probes/rigid_hint.py \
        parts|bins HINT T1 [T2 ...]

Timing the plant's step perturbs the state: only the first T lies on the cell's own run.
"""

import sys

import diagrams.station as station

TARGET, HINT = sys.argv[1], float(sys.argv[2])
if TARGET not in ("parts", "bins"):
    raise SystemExit(f"target must be parts or bins, got {TARGET!r}")
_rigid = station.AddRigidHydroelasticProperties
_compliant = station.AddCompliantHydroelasticProperties


def _rigid_hint(hint, props):
    return _rigid(HINT if HINT > 0 else hint, props)


def _compliant_hint(hint, modulus, props):
    return _compliant(HINT if HINT > 0 else hint, modulus, props)


if TARGET == "parts":
    station.AddRigidHydroelasticProperties = _rigid_hint
else:
    station.AddCompliantHydroelasticProperties = _compliant_hint

from common import Cell  # noqa: E402


def main(times) -> None:
    c = Cell()
    for t in times:
        c.advance_to(t)
        res = c.plant.get_contact_results_output_port().Eval(c.pc)
        n = res.num_hydroelastic_contacts()
        poly = sum(res.hydroelastic_contact_info(i).contact_surface().num_faces()
                   for i in range(n))
        print(f"{TARGET} hint {HINT} t={t} awake={c.awake()} patches {n} polygons {poly} "
              f"plant {c.plant_step_ms(20):.2f} ms a step", flush=True)


if __name__ == "__main__":
    main([float(a) for a in sys.argv[3:]])
