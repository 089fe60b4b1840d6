"""Session 28 probe: the CPU the supervisor spends in its motion primitives (the IK of the
approach, depart, transfer, place and retreat lines) during the known-mode benchmark cell
(4 rods, seed 0, 2 picks), per call, against the whole run's CPU.

    PYTHONPATH=. python results/session28/probes/plan_cost.py
"""

import collections
import time

import systems.motion.primitives as prim
import systems.supervisor.logic as logic

calls = collections.defaultdict(list)


def timed(name, fn):
    def wrapper(*args, **kwargs):
        c0 = time.process_time()
        try:
            return fn(*args, **kwargs)
        finally:
            calls[name].append(time.process_time() - c0)
    return wrapper


for name in ("approach", "depart", "retreat", "transfer", "place", "vertical"):
    setattr(logic.prim, name, timed(name, getattr(prim, name)))

from benchmarks.cell import mode_options  # noqa: E402  (after the patch)
from diagrams.cell_run import run_cell  # noqa: E402


def main() -> None:
    c0 = time.process_time()
    run_cell(mode_options("known", 4, 2, 0), None, max_time=60.0, record=False)
    total = time.process_time() - c0
    spent = 0.0
    for name, ts in sorted(calls.items()):
        spent += sum(ts)
        each = " ".join(f"{1e3 * t:.1f}" for t in ts)
        print(f"{name:9s} {len(ts):3d} calls, CPU ms each: {each}")
    print(f"primitives {spent:.2f} s of the run's {total:.2f} s CPU ({100 * spent / total:.1f} %)")


if __name__ == "__main__":
    main()
