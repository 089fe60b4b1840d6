"""Session 25 probe: which Python callbacks cost what per 2 ms step while the known-mode
benchmark cell (4 rods, seed 0) runs from T0 to T1 (cProfile; the rest is C++).

    PYTHONPATH=../../session24/probes python py_cost.py 5.5 6.5 [rigid]
"""

import cProfile
import pstats
import sys
import time

from common import Cell


def main(t0: float, t1: float, rigid: bool) -> None:
    c = Cell(compliant_bins=False) if rigid else Cell()
    c.advance_to(t0)
    steps = round((t1 - t0) / 0.002)
    w0, c0 = time.perf_counter(), time.process_time()
    c.advance_to(t1)
    cpu = time.process_time() - c0
    print(f"plain: {1e3 * cpu / steps:.2f} ms CPU a step, wall {time.perf_counter() - w0:.2f} s")
    c2 = Cell(compliant_bins=False) if rigid else Cell()
    c2.advance_to(t0)
    pr = cProfile.Profile()
    pr.enable()
    c2.advance_to(t1)
    pr.disable()
    st = pstats.Stats(pr)
    rows = []
    for (file, line, fn), (_cc, nc, tt, ct, _callers) in st.stats.items():
        rows.append((tt, ct, nc, f"{file.split('/work/main/')[-1]}:{line}:{fn}"))
    rows.sort(reverse=True)
    tot = sum(r[0] for r in rows)
    print(f"python total {1e3 * tot / steps:.3f} ms a step (profiled)")
    for tt, ct, nc, name in rows[:45]:
        print(f"{1e3 * tt / steps:7.3f} {1e3 * ct / steps:7.3f} {nc / steps:6.2f}  {name}")


if __name__ == "__main__":
    main(float(sys.argv[1]), float(sys.argv[2]), len(sys.argv) > 3)
