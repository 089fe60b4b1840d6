"""The grasp-angle error at the switch against the part's yaw error at the top of the place
descent and at the placement, over stored bin-picking records:

    python results/session18/preplace.py FILE[@FIRST-LAST] ...   (trials.jsonl files)

Prints the number of estimates and the three means (the top of the descent also its
median) [deg]."""

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "session17"))
from pooled import load_range  # noqa: E402


def main(args) -> None:
    switch, pre, placed = [], [], []
    for arg in args:
        for t in load_range(arg).values():
            for i, e in enumerate(t["angle_error_deg"]):
                if e is None or i >= len(t["grasp_log"]):
                    continue
                p = t["grasp_log"][i].get("preplace_yaw_error_deg")
                if p is None:
                    continue
                switch.append(e)
                pre.append(p)
                v = t["placement_angle_error_deg"][i]
                placed.append(np.nan if v is None else v)
    print(f"{len(switch)} estimates: at the switch {np.mean(switch):.3f} deg, at the top of "
          f"the descent {np.mean(pre):.3f} (median {np.median(pre):.3f}), placed "
          f"{np.nanmean(placed):.3f} ({int(np.sum(~np.isnan(placed)))})")


if __name__ == "__main__":
    main(sys.argv[1:])
