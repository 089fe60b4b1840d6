"""Run campaign trials for a list of seeds, one after another, appending JSON lines.

    python results/session8/run_seeds.py EXPERIMENT OUT.jsonl SEED [SEED ...]

Each line is ``diagrams.campaign_trial.run_trial``'s record, as in a campaign's trials.jsonl
(default TrialSettings).  Seeds already in OUT.jsonl are skipped.  STANDBY=0 in the
environment: CellOptions.standby False (the arm waits at home, as before session 8).
PATCH="module:NAME=value,..." sets module constants first (experiments, e.g.
PATCH=systems.supervisor.logic:PIVOT_OFFSET=0.0); SUPCFG="field=value,..." sets
SupervisorConfig fields of the cell (e.g. SUPCFG=abort_settle_time=100)."""

import dataclasses
import json
import os
import sys
from pathlib import Path

import diagrams.campaign_trial as ct
from diagrams.campaign_trial import TrialSettings, run_trial

for item in filter(None, os.environ.get("PATCH", "").split(",")):
    import importlib

    module, assignment = item.split(":")
    name, value = assignment.split("=")
    setattr(importlib.import_module(module), name, float(value))

if os.environ.get("SUPCFG"):
    import functools

    import diagrams.station as station

    fields = {k: float(v) for k, v in (item.split("=") for item in
                                       os.environ["SUPCFG"].split(","))}
    station.SupervisorConfig = functools.partial(station.SupervisorConfig, **fields)

if os.environ.get("STANDBY") == "0":
    _options = ct.cell_options_for
    ct.cell_options_for = lambda *a: dataclasses.replace(_options(*a), standby=False)


def main() -> None:
    experiment, out = sys.argv[1], Path(sys.argv[2])
    seeds = [int(a) for a in sys.argv[3:]]
    done = set()
    if out.exists():
        done = {json.loads(line)["seed"] for line in out.read_text().splitlines() if line}
    for seed in seeds:
        if seed in done:
            continue
        rec = run_trial(experiment, seed, TrialSettings())
        with out.open("a") as f:
            f.write(json.dumps(rec) + "\n")
        print(seed, rec["status"], rec["success"], rec["failure"], flush=True)


if __name__ == "__main__":
    main()
