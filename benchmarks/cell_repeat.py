"""Repeated and side-by-side cell benchmarks: ``python -m benchmarks.cell --runs N
[--compare FIELD=VALUE ...]``.

Timings on a shared machine vary from run to run, so a figure worth quoting is a median
over repeated runs, and a comparison is a ratio of runs made side by side.  Each run is a
fresh ``python -m benchmarks.cell`` process with the same arguments (as a user would run
it), one after the other:

* ``--runs N``: N runs.  The JSON object holds the medians (``rtf``, ``cpu_rtf``,
  ``rtf_held``, ``rtf_free``, ``rtf_with_build``, ``rtf_by_mode``), every run's figures
  (``runs``), whether every run did the same thing (``same_outcome``: per mode the
  simulated time, the picks, the attempts, the end, the cycle and dead times; the same
  scenario and seed must give the same run, so a difference is listed in
  ``outcome_differences``), the outcome figures of the first run (``cycle_s_median``,
  ``dead_time_s_median``, ...), and the first run's whole object (``first_run``).
* ``--compare FIELD=VALUE`` (repeatable, ``--set``'s forms): the variant, run alternately
  with the base (base first), N runs each.  The object holds ``base`` and ``variant`` (each
  as above), the per-pair ratios variant / base of ``rtf`` and ``cpu_rtf`` with their
  medians, and ``same_run``: whether base and variant did the same thing (if not, the
  ratio compares different runs, e.g. another number of picks).

A run that fails (its process exits non-zero or prints no JSON) is listed under ``errors``
with its stderr's last lines; the other runs go on, and the process exits 1.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
from collections.abc import Callable, Sequence

MEDIAN_KEYS = ("rtf", "rtf_with_build", "cpu_rtf", "rtf_held", "rtf_free")
OUTCOME_KEYS = ("cycle_s_median", "dead_time_s_median", "dead_time_s_median_after_first",
                "first_attempt_dead_time_s", "transfer_lengthening_pct", "by_mode")

Runner = Callable[[list[str]], dict]


class RepeatError(ValueError):
    """A bad --runs or --compare setting."""


def _median(values) -> float | None:
    values = [v for v in values if v is not None]
    return round(statistics.median(values), 3) if values else None


def outcome(result: dict) -> dict:
    """What a run did, timings left out: per mode the simulated time, picks, attempts,
    end, cycle and dead times (two runs of one scenario and seed must agree on it)."""
    out = {}
    for mode, row in sorted(result.get("modes", {}).items()):
        summary = row.get("summary", {})
        out[mode] = {"sim_time_s": row.get("sim_time_s"), "end": row.get("end"),
                     "picks": summary.get("picks"), "attempts": summary.get("attempts"),
                     "cycle_s": row.get("cycle_s"), "dead_time_s": row.get("dead_time_s")}
    return out


def _figures(result: dict) -> dict:
    row = {k: result.get(k) for k in MEDIAN_KEYS}
    row["rtf_by_mode"] = {m: r.get("rtf") for m, r in sorted(result.get("by_mode", {}).items())}
    row["load_average_before"] = result.get("machine", {}).get("load_average_before")
    return row


def aggregate(results: Sequence[dict], errors: Sequence[dict] = ()) -> dict:
    """The medians over ``results`` (each one ``benchmarks.cell`` object of a run that
    succeeded), every run's figures, and whether the runs did the same thing; ``errors``:
    the failed runs (listed, not counted)."""
    out: dict = {"runs_n": len(results)}
    out.update({k: _median([r.get(k) for r in results]) for k in MEDIAN_KEYS})
    modes = sorted({m for r in results for m in r.get("by_mode", {})})
    out["rtf_by_mode"] = {m: _median([r.get("by_mode", {}).get(m, {}).get("rtf")
                                      for r in results]) for m in modes}
    out["runs"] = [_figures(r) for r in results]
    outcomes = [outcome(r) for r in results]
    out["same_outcome"] = all(o == outcomes[0] for o in outcomes)
    out["outcome_differences"] = [
        {"run": i + 1, "mode": m, "this": o.get(m), "first": outcomes[0].get(m)}
        for i, o in enumerate(outcomes[1:], start=1)
        for m in sorted(set(o) | set(outcomes[0])) if o.get(m) != outcomes[0].get(m)]
    if results:
        out.update({k: results[0].get(k) for k in OUTCOME_KEYS})
        out["first_run"] = results[0]
    out["errors"] = list(errors)
    return out


def compare(pairs: Sequence[tuple[dict | None, dict | None]], variant_set: Sequence[str],
            errors: Sequence[dict] = ()) -> dict:
    """Base and variant runs made alternately (pair i: base run i, then variant run i;
    None for a failed run): both aggregates, and the ratios variant / base of the pairs in
    which both ran, with their medians."""
    both = [(b, v) for b, v in pairs if b is not None and v is not None]

    def ratios(key):
        return [round(v[key] / b[key], 3) if b.get(key) and v.get(key) is not None else None
                for b, v in both]

    base = [b for b, _ in pairs if b is not None]
    variant = [v for _, v in pairs if v is not None]
    a = aggregate(base, [e for e in errors if not e["variant"]])
    b = aggregate(variant, [e for e in errors if e["variant"]])
    return {"variant_set": list(variant_set), "order": "alternating, base first",
            "pairs": len(both),
            "rtf_ratio_median": _median(ratios("rtf")), "rtf_ratios": ratios("rtf"),
            "cpu_rtf_ratio_median": _median(ratios("cpu_rtf")),
            "cpu_rtf_ratios": ratios("cpu_rtf"),
            "same_run": bool(base and variant) and outcome(base[0]) == outcome(variant[0]),
            "base": a, "variant": b, "errors": list(errors)}


RUN_TIMEOUT_S = 3600.0  # one run's wall-time budget [s] (the default run takes ~1-2 min)


def subprocess_runner(argv: list[str], timeout_s: float = RUN_TIMEOUT_S) -> dict:
    """One ``python -m benchmarks.cell ARGV`` in a fresh process: its JSON object, or a
    RuntimeError with the end of its stderr (also when it runs past ``timeout_s``)."""
    try:
        proc = subprocess.run([sys.executable, "-m", "benchmarks.cell", *argv],
                              capture_output=True, text=True, env=os.environ.copy(),
                              timeout=timeout_s)
    except subprocess.TimeoutExpired:
        raise RuntimeError(f"the run took longer than {timeout_s} s and was stopped") \
            from None
    lines = proc.stdout.strip().splitlines()
    try:
        return json.loads(lines[-1])
    except (IndexError, json.JSONDecodeError):
        tail = "\n".join(proc.stderr.strip().splitlines()[-8:])
        raise RuntimeError(f"exit {proc.returncode}, no JSON on stdout; stderr:\n{tail}") \
            from None


def repeat(child_argv: Sequence[str], runs: int, variant_set: Sequence[str] = (),
           runner: Runner = subprocess_runner, log=sys.stderr) -> dict:
    """``runs`` runs of ``benchmarks.cell CHILD_ARGV``, alternating with as many of the
    variant (``--set`` items ``variant_set`` added) if it is given; aggregated
    (``aggregate``, ``compare``).  A run that raises or reports errors is listed under
    ``errors`` and left out of the figures.  Progress goes to ``log``."""
    if isinstance(runs, bool) or not isinstance(runs, int) or runs < 1:
        raise RepeatError(f"--runs must be an integer >= 1, got {runs!r}")
    variant_argv = list(child_argv) + [a for item in variant_set for a in ("--set", item)]
    plan = [(False, list(child_argv))] + ([(True, variant_argv)] if variant_set else [])
    pairs: list[list[dict | None]] = []
    errors: list[dict] = []
    total, k = runs * len(plan), 0
    for i in range(runs):
        pair: list[dict | None] = []
        for is_variant, argv in plan:
            k += 1
            label = "variant" if is_variant else "base"
            print(f"benchmarks.cell: run {k}/{total} ({label}) ...", file=log, flush=True)
            try:
                result = runner(list(argv))
                if result.get("errors"):
                    raise RuntimeError(f"the run reported errors: {result['errors']}")
            except Exception as error:  # noqa: BLE001 -- reported, the other runs go on
                errors.append({"run": i + 1, "variant": is_variant,
                               "error": f"{type(error).__name__}: {error}"})
                print(f"benchmarks.cell: run {k}/{total} ({label}) failed: {error}",
                      file=log, flush=True)
                result = None
            else:
                print(f"benchmarks.cell: run {k}/{total} ({label}) rtf {result.get('rtf')}",
                      file=log, flush=True)
            pair.append(result)
        pairs.append(pair)
    if not variant_set:
        return aggregate([p[0] for p in pairs if p[0] is not None],
                         [{k: v for k, v in e.items() if k != "variant"} for e in errors])
    return compare([tuple(p) for p in pairs], variant_set, errors)
