"""Unknown objects on the piston-rod piles only (seeds 0, 4, ..., 136: the seeds whose pile
type is piston_rods), 6 parts, 2 workers (session 12's PIVOT_TRANSFER_SCALE test).

    python results/session12/run_rod_piles.py OUT

The variant of results/session12/pivot_scale_0.25 was run from a git worktree with
``PIVOT_TRANSFER_SCALE = 0.25`` in systems/supervisor/logic.py (main: 0.5)."""

import sys
from pathlib import Path

from diagrams.campaign import run_campaign
from diagrams.campaign_trial import TrialSettings

if __name__ == "__main__":
    seeds = list(range(0, 140, 4))
    r = run_campaign("unknown-objects", seeds, TrialSettings(n_parts=6), Path(sys.argv[1]),
                     workers=2, progress=False)
    print(r["attempts"], r["success_rate"], r["failures"])
