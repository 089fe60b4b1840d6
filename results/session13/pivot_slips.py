"""Grasps held far from the part's centre of mass, and how many of them slipped (session 13).

    python results/session13/pivot_slips.py DIR/trials.jsonl [...]

Per campaign: the attempts whose F/T load offset (``grasp_log.load_offset_mm``) exceeds the
supervisor's PIVOT_OFFSET (40 mm: their transfer runs at PIVOT_TRANSFER_SCALE of the
limits), how many of them failed with a slip, and the median cycle of those that
succeeded."""

import json
import statistics
import sys

PIVOT_OFFSET_MM = 40.0


def main(paths: list[str]) -> None:
    for path in paths:
        n = slipped = 0
        cycles = []
        with open(path) as f:
            for r in map(json.loads, f):
                for i, (ok, failure) in enumerate(zip(r["success"], r["failure"])):
                    if (r["grasp_log"][i].get("load_offset_mm") or 0.0) <= PIVOT_OFFSET_MM:
                        continue
                    n += 1
                    slipped += (not ok) and failure.startswith("slip")
                    if ok:
                        cycles.append(r["cycle_s"][i])
        median = statistics.median(cycles) if cycles else float("nan")
        print(f"{path}: {n} attempts held > {PIVOT_OFFSET_MM:.0f} mm from the centre of "
              f"mass, {slipped} slipped, median cycle of the successful {median:.2f} s")


if __name__ == "__main__":
    main(sys.argv[1:])
