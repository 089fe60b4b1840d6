"""benchmarks.grasp_rigidity with the cell's estimation excitation changed (session 10).

    python results/session10/rigidity_variant.py PHASE4 PHASE5 PHASE6 [AMP_SCALE] -- \
        --seeds FIRST END --out DIR

The cell's excitation (``diagrams.station.cell_excitation``) with its sinusoids' phases
set to the three values [rad] and (optionally) its amplitudes scaled; everything else as
the campaign runs it."""

import dataclasses
import sys

import diagrams.station as station
from benchmarks import grasp_rigidity

if __name__ == "__main__":
    args = sys.argv[1:]
    split = args.index("--")
    mine, rest = args[:split], args[split + 1:]
    phases = [float(x) for x in mine[:3]]
    scale = float(mine[3]) if len(mine) > 3 else 1.0
    base = station.cell_excitation

    def variant(limits):
        p = base(limits)
        return dataclasses.replace(p, phase=phases,
                                   amplitude=[scale * a for a in p.amplitude])

    station.cell_excitation = variant
    grasp_rigidity.main(rest)
