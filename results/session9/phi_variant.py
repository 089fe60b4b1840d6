"""benchmarks.binpick_phi with EstimatorConfig fields overridden (session 9 experiments).

    python results/session9/phi_variant.py FIELD=VALUE[,FIELD=VALUE] -- BINPICK_PHI_ARGS...

e.g. ``alpha_difference=first -- --seeds 0 1 2 --period 100 --out DIR``."""

import dataclasses
import sys

import benchmarks.binpick_phi as bp
import diagrams.inertial_chain as chain


def _value(v: str):
    for cast in (int, float):
        try:
            return cast(v)
        except ValueError:
            pass
    return v


i = sys.argv.index("--")
fields = {k: _value(v) for k, v in (a.split("=") for a in sys.argv[1].split(","))}
base = chain.EstimatorConfig
chain.EstimatorConfig = lambda: dataclasses.replace(base(), **fields)
bp.main(sys.argv[i + 1:])
