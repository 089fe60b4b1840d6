"""Campaign trials of session 10's variants, one after another, appending JSON lines.

    ALPHA=second IMU_AT_K=1 python results/session10/run_seeds.py EXPERIMENT OUT.jsonl SEED...

Each line is ``diagrams.campaign_trial.run_trial``'s record, as in a campaign's
trials.jsonl (the same trial, bit-identical).  Seeds already in OUT.jsonl are skipped.
ALPHA=second: the cell's estimator with the second-order alpha (the code's cell default is
the first difference, ``diagrams.inertial_chain.cell_estimator_config``); IMU_AT_K=1:
``CellOptions.imu_step_start_frame`` False (the IMU as in sessions 1-9).  Both: the sensors
and estimator of session 9.  ``diagrams.campaign.write_outputs(Path(DIR), EXPERIMENT)``
writes a campaign's report from DIR/trials.jsonl."""

import dataclasses
import json
import os
import sys
from pathlib import Path

import diagrams.campaign_trial as ct
import diagrams.inertial_chain as chain
from diagrams.campaign_trial import TrialSettings, run_trial

if os.environ.get("ALPHA"):
    _config = chain.cell_estimator_config
    chain.cell_estimator_config = lambda: dataclasses.replace(
        _config(), alpha_difference=os.environ["ALPHA"])

if os.environ.get("IMU_AT_K") == "1":
    _options = ct.cell_options_for
    ct.cell_options_for = lambda *a: dataclasses.replace(_options(*a),
                                                         imu_step_start_frame=False)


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
        print(seed, rec["status"], rec["success"], rec["failure"], rec["angle_error_deg"],
              flush=True)


if __name__ == "__main__":
    main()
