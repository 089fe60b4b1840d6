"""Campaign trials of session 10's variants, one after another, appending JSON lines.

    ALPHA=second IMU_AT_K=1 python results/session10/run_seeds.py EXPERIMENT OUT.jsonl SEED...

Sets the variant, then runs ``results/session8/run_seeds.py`` (each line is
``diagrams.campaign_trial.run_trial``'s record, as in a campaign's trials.jsonl, the same
trial bit for bit; seeds already in OUT.jsonl are skipped).
ALPHA=second: the cell's estimator with the second-order alpha (the code's cell default is
the first difference, ``diagrams.inertial_chain.cell_estimator_config``); IMU_AT_K=1:
``CellOptions.imu_step_start_frame`` False (the IMU as in sessions 1-9).  Both: the sensors
and estimator of session 9.  ``diagrams.campaign.write_outputs(Path(DIR), EXPERIMENT)``
writes a campaign's report from DIR/trials.jsonl."""

import dataclasses
import os
import runpy
from pathlib import Path

import diagrams.campaign_trial as ct
import diagrams.inertial_chain as chain

if os.environ.get("ALPHA"):
    _config = chain.cell_estimator_config
    chain.cell_estimator_config = lambda: dataclasses.replace(
        _config(), alpha_difference=os.environ["ALPHA"])

if os.environ.get("IMU_AT_K") == "1":
    _options = ct.cell_options_for
    ct.cell_options_for = lambda *a: dataclasses.replace(_options(*a),
                                                         imu_step_start_frame=False)


if __name__ == "__main__":  # session 8's runner: its seed loop, its skip of done seeds
    runpy.run_path(str(Path(__file__).resolve().parent.parent / "session8" / "run_seeds.py"),
                   run_name="__main__")
