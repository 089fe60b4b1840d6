"""Session 24 probe: time the plant's step alone N times from the known-mode benchmark
cell's state at T (4 rods, seed 0; at 5.5 s the rod is held in the transfer), e.g. under
``py-spy record --native -r 10 -f raw``.

    python results/session24/probes/held_loop.py 5.5 300
"""

import sys

from common import Cell


def main(t: float, n: int) -> None:
    c = Cell()
    c.advance_to(t)
    print(f"t={t} awake={c.awake()} plant {c.plant_step_ms(n):.2f} ms a step", flush=True)


if __name__ == "__main__":
    main(float(sys.argv[1]), int(sys.argv[2]))
