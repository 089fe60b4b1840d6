"""Session 28 probe: the benchmark's cell of one mode (4 parts, seed 0, 2 picks; the run of
``benchmarks.cell``) to T1, and the CPU per 2 ms step from T0 on (for py-spy: MARK is
printed at T0).

    PYTHONPATH=. python results/session28/probes/idle_segment.py known 5.1 5.6
"""

import sys
import time

from benchmarks.cell import mode_options
from diagrams.cell_run import run_cell


def main(mode: str, t0: float, t1: float) -> None:
    mark = {}

    def probe(t, cell, context):
        if t >= t0 - 1e-9 and "cpu" not in mark:
            print("MARK", flush=True)
            mark["cpu"], mark["t"] = time.process_time(), t

    result = run_cell(mode_options(mode, 4, 2, 0), None, max_time=t1, record=False, probe=probe)
    steps = round((result.sim_time - mark["t"]) / 0.002)
    print(f"{1e3 * (time.process_time() - mark['cpu']) / steps:.3f} ms CPU a step "
          f"({mark['t']:.1f}-{result.sim_time:.1f} s)")


if __name__ == "__main__":
    main(sys.argv[1], float(sys.argv[2]), float(sys.argv[3]))
