"""Session 25 probe: run the known-mode benchmark cell (4 rods, seed 0) to T0 quietly, then
from T0 to T1 (e.g. under py-spy, which starts sampling at the marker line).

    PYTHONPATH=../../session24/probes:../../.. python held_segment.py 5.5 6.5 [rigid]
"""

import sys
import time

from common import Cell


def main(t0: float, t1: float, rigid: bool) -> None:
    c = Cell(compliant_bins=False) if rigid else Cell()
    c.advance_to(t0)
    print("MARK", flush=True)
    c0 = time.process_time()
    c.advance_to(t1)
    print(f"{1e3 * (time.process_time() - c0) / round((t1 - t0) / 0.002):.2f} ms CPU a step")


if __name__ == "__main__":
    main(float(sys.argv[1]), float(sys.argv[2]), len(sys.argv) > 3)
