"""Bin picking: the grasp-angle error against the switch time and the fit's chi^2.

``python -m benchmarks.binpick_switch --seeds 0 20 --out DIR [--min-switch S]
[--max-chi2 C] [--trace P]`` runs the campaign's bin-picking trials one after another in
this process with the supervisor's switch settings overridden (``min_switch_time``,
``max_fit_chi2``, and ``angle_trace_period``: every P seconds of the transfer the angle
error the pose would have then, ground truth, with the fit's chi^2 and J_KL).  Writes one
JSON line per trial (the campaign's record plus per attempt: switch time, gate, chi^2,
the trace) to DIR/trials.jsonl and prints the summary.  Diagnosis for issue 7 section 2.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
from pathlib import Path

import diagrams.station as station
from diagrams import campaign_trial
from systems.supervisor.state import SupervisorConfig


def _patched_config(**overrides):
    def make(*args, **kwargs):
        return SupervisorConfig(*args, **{**kwargs, **overrides})
    return make


def run(seeds, out: Path, overrides: dict) -> list[dict]:
    station.SupervisorConfig = _patched_config(**overrides)
    settings = campaign_trial.TrialSettings()
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    captured = {}
    fill = campaign_trial._fill

    def fill_and_keep(o, run_, experiment):
        fill(o, run_, experiment)
        captured["records"] = list(run_.state.records)

    campaign_trial._fill = fill_and_keep
    with open(out / "trials.jsonl", "w") as f:
        for seed in seeds:
            captured.clear()
            row = campaign_trial.run_trial("bin-picking", seed, settings)
            row["attempt_log"] = [{
                "switch_time_s": r.switch_time_s if math.isfinite(r.switch_time_s) else None,
                "estimate_gate": r.estimate_gate,
                "fit_chi2": r.fit_chi2 if math.isfinite(r.fit_chi2) else None,
                "angle_error_deg": (r.angle_error_deg if math.isfinite(r.angle_error_deg)
                                    else None),
                "failure": r.failure,
                "angle_trace": [list(x) for x in r.angle_trace]}
                for r in captured.get("records", [])]
            rows.append(row)
            f.write(json.dumps(row, default=str) + "\n")
            f.flush()
            print(seed, row["status"], row["success"], row["failure"],
                  [None if a is None else round(a, 2) for a in row["angle_error_deg"]],
                  flush=True)
    return rows


def summary(rows) -> dict:
    errs = [a for r in rows for a in r["angle_error_deg"] if a is not None]
    seated = sum(1 for r in rows if r["successes"] > 0)
    return {"trials": len(rows), "seated": seated,
            "attempts": sum(r["attempts"] for r in rows),
            "angle_n": len(errs),
            "angle_mean": statistics.fmean(errs) if errs else None,
            "angle_median": statistics.median(errs) if errs else None,
            "angle_max": max(errs) if errs else None,
            "failures": [f for r in rows for f in r["failure"] if f]}


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m benchmarks.binpick_switch", description=__doc__)
    p.add_argument("--seeds", type=int, nargs=2, default=(0, 20), metavar=("FIRST", "END"))
    p.add_argument("--out", type=Path, required=True)
    p.add_argument("--min-switch", type=float, default=None, help="min_switch_time [s]")
    p.add_argument("--max-chi2", type=float, default=None, help="max_fit_chi2")
    p.add_argument("--trace", type=float, default=0.0, help="angle_trace_period [s]")
    a = p.parse_args(argv)
    overrides = {"angle_trace_period": a.trace}
    if a.min_switch is not None:
        overrides["min_switch_time"] = a.min_switch
    if a.max_chi2 is not None:
        overrides["max_fit_chi2"] = a.max_chi2
    rows = run(range(*a.seeds), a.out, overrides)
    s = summary(rows)
    s["overrides"] = overrides
    (a.out / "summary.json").write_text(json.dumps(s, indent=1))
    print(json.dumps(s))


if __name__ == "__main__":
    main()

