"""Session 28 probe: run the known-mode benchmark cell (4 rods, seed 0, 2 picks) from T0 to T1
(for py-spy: it prints MARK when T0 is reached) and report the CPU per 2 ms step.

    PYTHONPATH=results/session24/probes:. python results/session28/probes/segment.py 0 13
"""

import sys
import time

from common import Cell


def main(t0: float, t1: float) -> None:
    c = Cell()
    c.advance_to(t0)
    print("MARK", flush=True)
    c0 = time.process_time()
    c.advance_to(t1)
    print(f"{1e3 * (time.process_time() - c0) / round((t1 - t0) / 0.002):.3f} ms CPU a step")


if __name__ == "__main__":
    main(float(sys.argv[1]), float(sys.argv[2]))
