"""Capture the bin-picking estimator's filtered data of every estimation window.

    python results/session15/capture_windows.py OUT_DIR SEED [SEED ...]

Runs the campaign's bin-picking trials of the given seeds as ``benchmarks.binpick_phi``
does (the cell as the campaign runs it, only read; its switch records go to
OUT_DIR/phi_at_switch.jsonl) and also keeps, per switch, the (Vf, Zf, yf) that the cell's
estimator fed to ``systems.inertial.estimators.update`` from the window's start up to the
switch: OUT_DIR/windows_SEED.npz with arrays ``w{index}_V`` (n, 6, 10), ``w{index}_Z``,
``w{index}_y`` (n, 6) and ``sigma`` / ``kcorr`` (the estimator's F/T sigmas and its
covariance correction).  ``replay_windows.py`` re-runs estimator variants on them offline.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

import benchmarks.binpick_phi as bp
import systems.inertial.estimator_system as es
from diagrams.campaign_trial import TrialSettings

_window: list = []
_orig_update = es.update


def _update(state, V, Z, y, sigma):
    if state.n == 0:
        _window.clear()
    _window.append((np.array(V), None if Z is None else np.array(Z), np.array(y)))
    return _orig_update(state, V, Z, y, sigma)


class WindowRecorder(bp.Recorder):
    """binpick_phi's Recorder that also keeps a copy of ``window`` at every switch."""

    def __init__(self, window: list, period: float = 0.1):
        super().__init__(period)
        self.window = window
        self.windows: list = []

    def __call__(self, root_context):
        n = len(self.rows)
        status = super().__call__(root_context)
        if len(self.rows) > n:
            self.windows.append(list(self.window))
        return status


def capture(out: Path, seeds, recorder, arrays_of, prefix: str) -> None:
    """Each seed's trial with ``recorder()`` (a WindowRecorder) as its monitor: the switch
    records to OUT/phi_at_switch.jsonl, ``arrays_of(i, window)`` (and the estimator's F/T
    sigmas and covariance correction) to OUT/PREFIX_SEED.npz."""
    out.mkdir(parents=True, exist_ok=True)
    settings = TrialSettings()
    for seed in seeds:
        rec = recorder()
        run_ = bp.run_monitored_trial(seed, rec, settings)
        est = rec.cell.estimation.estimator
        recs = [r for r in run_.state.records if r.switch_time_s is not None
                and math.isfinite(r.switch_time_s)]
        arrays = {"sigma": np.asarray(est._sigma, dtype=float),
                  "kcorr": np.asarray(est._kcorr, dtype=float)}
        with open(out / "phi_at_switch.jsonl", "a") as f:
            for i, (row, win) in enumerate(zip(rec.rows, rec.windows)):
                r = recs[i] if i < len(recs) else None
                row.update(seed=seed, index=i, n_window=len(win),
                           logged_angle_err=None if r is None else r.angle_error_deg,
                           success=None if r is None else bool(r.success),
                           failure=None if r is None else r.failure)
                f.write(json.dumps(row) + "\n")
                arrays.update(arrays_of(i, win))
        np.savez_compressed(out / f"{prefix}_{seed}.npz", **arrays)
        print(seed, [(round(r["angle_err_hat"], 3), r["n_window"]) for r in rec.rows],
              flush=True)


def main(argv):
    def arrays_of(i, win):
        return {f"w{i}_{name}": np.array([w[k] for w in win])
                for k, name in enumerate(("V", "Z", "y"))}

    es.update = _update
    capture(Path(argv[0]), [int(s) for s in argv[1:]], lambda: WindowRecorder(_window),
            arrays_of, "windows")


if __name__ == "__main__":
    main(sys.argv[1:])
