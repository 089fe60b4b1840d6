"""Capture the bin-picking estimator's *unfiltered* inputs of every estimation window.

    python results/session15/capture_raw.py OUT_DIR SEED [SEED ...]

As ``capture_windows.py`` (OUT_DIR/phi_at_switch.jsonl, the campaign's trials only read),
but per switch the estimator's raw rows before its prefilter: ``w{i}_x`` (n, 126) = [y, V,
Z] as it filters them, and the IMU quantities V was built from, ``w{i}_acc`` (proper
acceleration), ``w{i}_w`` (bias-corrected gyro), ``w{i}_alpha`` (n, 3) each, in S.
``replay_raw.py`` rebuilds V from them with other timing conventions.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

import systems.inertial.estimator_system as es
from results.session15.capture_windows import WindowRecorder, capture

_window: list = []
_calls: list = []
_orig_dm = es.data_matrix_unchecked


def _dm(a, w, alpha):
    _calls.append((np.array(a), np.array(w), np.array(alpha)))
    return _orig_dm(a, w, alpha)


class _Filter:
    """Wraps the estimator's Prefilter: each ``step`` in ESTIMATE mode is one sample."""

    def __init__(self, inner):
        self.inner = inner

    def initial_state(self, n):
        return self.inner.initial_state(n)

    def step(self, zf0, x):
        acc, w, alpha = _calls[-1]  # V's call (the last data matrix before the filter)
        _window.append((np.array(x), acc, w, alpha))
        return self.inner.step(zf0, x)


_orig_update = es.update


def _update(state, V, Z, y, sigma):
    if state.n == 0:  # a fresh estimate: its window starts with this (filtered) sample
        del _window[:-1]
    return _orig_update(state, V, Z, y, sigma)


class RawRecorder(WindowRecorder):
    def __init__(self, period: float = 0.1):
        super().__init__(_window, period)
        self._wrapped = False

    def __call__(self, root_context):
        if not self._wrapped:
            est = self.cell.estimation.estimator
            est._filter = _Filter(est._filter)
            self._wrapped = True
        if len(_calls) > 8:
            _calls.clear()
        return super().__call__(root_context)


def main(argv):
    def arrays_of(i, win):
        return {f"w{i}_{name}": np.array([w[k] for w in win])
                for k, name in enumerate(("x", "acc", "w", "alpha"))}

    es.data_matrix_unchecked = _dm
    es.update = _update
    capture(Path(argv[0]), [int(s) for s in argv[1:]], RawRecorder, arrays_of, "raw")


if __name__ == "__main__":
    main(sys.argv[1:])
