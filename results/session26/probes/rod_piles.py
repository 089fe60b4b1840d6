"""Session 26 probe: unknown-objects trials on the piston-rod piles only (seeds that are
multiples of 4), with and without ring meshes, alternating, two worker processes; one
JSON record per trial (diagrams.campaign_trial.run_trial) into OUT/{ring,plain}.jsonl.

    python results/session26/probes/rod_piles.py FIRST_SEED N_SEEDS OUT
"""

import json
import multiprocessing
import sys
from pathlib import Path


def one(task):
    from diagrams.campaign_trial import TrialSettings, run_trial

    seed, ring = task
    return ring, run_trial("unknown-objects", seed, TrialSettings(n_parts=6, ring_meshes=ring))


def main(first: int, n: int, out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    seeds = [s for s in range(first, first + 4 * n) if s % 4 == 0][:n]
    tasks = [(s, ring) for s in seeds for ring in (True, False)]
    files = {True: open(out / "ring.jsonl", "a"), False: open(out / "plain.jsonl", "a")}
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        for ring, rec in pool.imap_unordered(one, tasks):
            files[ring].write(json.dumps(rec) + "\n")
            files[ring].flush()
            print(rec["seed"], ring, rec["status"], rec["end"], rec["attempts"],
                  rec["successes"], flush=True)


if __name__ == "__main__":
    main(int(sys.argv[1]), int(sys.argv[2]), Path(sys.argv[3]))
