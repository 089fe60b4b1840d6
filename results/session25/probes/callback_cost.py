"""Session 25 probe: the CPU cost of each Python system's periodic callback at one state of
the known-mode benchmark cell (4 rods, seed 0), its inputs already cached: the system's own
work per 2 ms step.  The callbacks write into a scratch copy of the context.

    PYTHONPATH=../../session24/probes:../../.. python callback_cost.py T [T ...]
"""

import sys
import time

from common import Cell

CALLBACKS = {  # system type -> (callback attribute, "discrete" | "state")
    "CellSupervisor": ("_update", "state"), "GraspClue": ("_update", "state"),
    "OtgController": ("_update", "state"), "InertialParameterEstimator": ("_update", "state"),
    "FrameAverager": ("_tick", "state"), "KinectNoise": ("_advance", "discrete"),
    "PneumaticGripper": ("_update", "discrete"), "ForceTorqueSensor": ("_update", "discrete"),
    "ImuNoise": ("_update", "discrete"), "EncoderKalmanFilter": ("_update", "discrete"),
    "GripperDriver": ("_update", "discrete"), "SkldSwitch": ("_update", "discrete"),
}


def cost(fn, ctx, out, n: int) -> float:
    fn(ctx, out)
    best = float("inf")
    for _ in range(5):
        c0 = time.perf_counter()
        for _ in range(n):
            fn(ctx, out)
        best = min(best, (time.perf_counter() - c0) / n)
    return best


def main(times, n: int = 200) -> None:
    c = Cell()
    for t in times:
        c.advance_to(t)
        scratch = c.ctx.Clone()
        rows = []
        for s in c.cell.diagram.GetSystems():
            kind = type(s).__name__
            if kind not in CALLBACKS:
                continue
            attr, target = CALLBACKS[kind]
            sub = s.GetMyMutableContextFromRoot(scratch)
            out = sub.get_mutable_discrete_state() if target == "discrete" \
                else sub.get_mutable_state()
            rows.append((cost(getattr(s, attr), s.GetMyContextFromRoot(c.ctx), out, n),
                         s.get_name()))
        rows.sort(reverse=True)
        print(f"t={t} awake={c.awake()} sum {1e3 * sum(r[0] for r in rows):.3f} ms: "
              + ", ".join(f"{name} {1e3 * x:.3f}" for x, name in rows), flush=True)


if __name__ == "__main__":
    main([float(a) for a in sys.argv[1:]])
