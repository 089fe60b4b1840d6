"""Session 25 probe: the time Python's garbage collector takes while the known-mode
benchmark cell (4 rods, seed 0) runs from T0 to T1, and how many objects it tracks.

    PYTHONPATH=../../session24/probes:../../.. python gc_cost.py 5.5 6.5 [freeze]
"""

import gc
import sys
import time

from common import Cell

_t = {"start": 0.0, "total": 0.0, "n": [0, 0, 0]}


def _cb(phase, info):
    if phase == "start":
        _t["start"] = time.perf_counter()
    else:
        _t["total"] += time.perf_counter() - _t["start"]
        _t["n"][info["generation"]] += 1


def main(t0: float, t1: float, freeze: bool) -> None:
    c = Cell()
    c.advance_to(t0)
    if freeze:
        gc.collect()
        gc.freeze()
    print(f"tracked objects {len(gc.get_objects())}, frozen {gc.get_freeze_count()}")
    gc.callbacks.append(_cb)
    w0 = time.perf_counter()
    c.advance_to(t1)
    wall = time.perf_counter() - w0
    steps = round((t1 - t0) / 0.002)
    print(f"wall {1e3 * wall / steps:.3f} ms a step; gc {1e3 * _t['total'] / steps:.3f} ms a "
          f"step ({100 * _t['total'] / wall:.1f} %), collections by generation {_t['n']}")


if __name__ == "__main__":
    main(float(sys.argv[1]), float(sys.argv[2]), "freeze" in sys.argv[3:])
