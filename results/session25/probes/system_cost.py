"""Session 25 probe: the CPU cost of each leaf system's own update callbacks at one state
of the known-mode benchmark cell (4 rods, seed 0), with every input already cached (so the
figure is the system's own work, not the plant's it pulls).

    PYTHONPATH=../../session24/probes:../../.. python system_cost.py 5.5 [rigid] [N]
"""

import sys
import time

from common import Cell


def main(t: float, rigid: bool, n: int) -> None:
    c = Cell(compliant_bins=False) if rigid else Cell()
    c.advance_to(t)
    root = c.ctx
    rows = []
    scratch_root = root.Clone()
    for sys_ in c.cell.diagram.GetSystems():
        sc = sys_.GetMyContextFromRoot(root)
        if sys_ is c.plant:
            continue
        costs = {}
        if sc.num_discrete_state_groups():
            dv = sys_.AllocateDiscreteVariables()
            sys_.CalcForcedDiscreteVariableUpdate(sc, dv)
            c0 = time.perf_counter()
            for _ in range(n):
                sys_.CalcForcedDiscreteVariableUpdate(sc, dv)
            costs["discrete"] = (time.perf_counter() - c0) / n
        if sc.num_abstract_states():
            st = sys_.GetMyMutableContextFromRoot(scratch_root).get_mutable_state()
            sys_.CalcForcedUnrestrictedUpdate(sc, st)
            c0 = time.perf_counter()
            for _ in range(n):
                sys_.CalcForcedUnrestrictedUpdate(sc, st)
            costs["unrestricted"] = (time.perf_counter() - c0) / n
        if costs:
            rows.append((sum(costs.values()), sys_.get_name(), type(sys_).__name__, costs))
    rows.sort(reverse=True)
    total = sum(r[0] for r in rows)
    print(f"t={t} sum of the systems' own updates: {1e3 * total:.3f} ms")
    for tot, name, kind, costs in rows:
        print(f"{1e3 * tot:7.3f} ms  {kind:32s} {name:28s} "
              + " ".join(f"{k} {1e3 * v:.3f}" for k, v in costs.items()))


if __name__ == "__main__":
    main(float(sys.argv[1]), "rigid" in sys.argv[2:], int(sys.argv[-1]) if
         sys.argv[-1].isdigit() else 200)
