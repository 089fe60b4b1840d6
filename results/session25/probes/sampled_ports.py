"""Session 25 probe: the cell with the plant's ``use_sampled_output_ports`` off (outputs
computed from the current state, sharing the step's cached contact solve) against the
default (on: the step's results stored in the state and copied with it).  Runs the
known-mode benchmark cell (4 rods, seed 0) from T0 to T1 and prints the CPU per 2 ms step
and the contact then.  Off changes what the sensors read by one step: not the cell.

    PYTHONPATH=results/session24/probes:. python results/session25/probes/sampled_ports.py \
        on|off T0 T1
"""

import sys
import time

import diagrams.cell_models as cell_models

MODE, T0, T1 = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
if MODE not in ("on", "off"):
    raise SystemExit(f"mode must be on or off, got {MODE!r}")
_config = cell_models.cell_plant_config


def _patched(*args, **kwargs):
    config = _config(*args, **kwargs)
    config.use_sampled_output_ports = MODE == "on"
    return config


cell_models.cell_plant_config = _patched

from common import Cell  # noqa: E402


def main() -> None:
    c = Cell()
    c.advance_to(T0)
    c0 = time.process_time()
    c.advance_to(T1)
    ms = 1e3 * (time.process_time() - c0) / round((T1 - T0) / 0.002)
    sup = c.cell.supervisor
    st = sup.get_state(sup.GetMyContextFromRoot(c.ctx))
    print(f"sampled outputs {MODE}: {T0}-{T1} s {ms:.2f} ms CPU a step, awake {c.awake()}, "
          f"phase {st.phase.value}, records "
          f"{[(r.success, r.failure) for r in st.records]}", flush=True)
    print("  phases", [(p.name, round(p.t_start, 2)) for p in st.phases
                        if p.resource == "robot"][:30])


if __name__ == "__main__":
    main()
