"""Re-run the grasp-angle chain offline on captured estimation windows.

    python results/session15/replay_windows.py DIR [DIR ...] [--variant NAME ...]

DIR holds ``capture_windows.py``'s phi_at_switch.jsonl and windows_SEED.npz.  For each
switch record the cell's estimator recursion (``systems.inertial.estimators``, the cell's
config) is run again on the window's filtered data, then the pose chain the supervisor
places with (``benchmarks.binpick_phi.placed_X_GO``), and the grasp angle's error against
the plant's true pose at the switch.  ``baseline`` must reproduce the recorded phi-hat;
the other variants change one thing (see VARIANTS).  Prints per variant the mean / median
/ p90 of the absolute error, the signed mean, and the paired difference to the baseline.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

from benchmarks.binpick_phi import placed_X_GO, signed_yaw_error_deg
from diagrams.inertial_chain import CELL_POSE_PARAMS, cell_estimator_config
from systems.inertial import estimators as E
from systems.inertial.estimator_system import InertialParameterEstimator as EstimatorSystem


def load(dirs, prefix="windows", keys=("V", "Z", "y")):
    """The switch records of ``dirs`` with their window's arrays as ``_KEY`` (records whose
    arrays are missing or still being written are left out)."""
    rows = []
    for d in map(Path, dirs):
        cache = {}
        for line in open(d / "phi_at_switch.jsonl"):
            r = json.loads(line)
            s = r["seed"]
            if s not in cache:
                try:
                    cache[s] = dict(np.load(d / f"{prefix}_{s}.npz"))
                except (OSError, ValueError):  # a capture still being written
                    cache[s] = None
            w = cache[s]
            i = r["index"]
            if w is None or f"w{i}_{keys[0]}" not in w:
                continue
            for k in keys:
                r[f"_{k}"] = w[f"w{i}_{k}"]
            if "sigma" in w:
                r["_sigma"], r["_kcorr"] = w["sigma"], float(w["kcorr"])
            rows.append(r)
    return rows


_EST = None


def estimator():
    global _EST
    if _EST is None:
        _EST = EstimatorSystem(cell_estimator_config())
    return _EST


def run_estimator(r, n=None, forget=1.0):
    """(phi, Sigma) after the first n samples of the window (all: None)."""
    est = estimator()
    st = est._fresh_est()
    V, Z, y = r["_V"], r["_Z"], r["_y"]
    n = len(V) if n is None else n
    sig = r["_sigma"]
    for k in range(n):
        st = E.update(st, V[k], Z[k] if st.method == E.EstimatorMethod.RIV else None,
                      y[k], sig)
        if forget < 1.0:
            st = _forget(st, forget)
    return st.phi.copy(), E.covariance(st) * r["_kcorr"]


def _shifted(shift):
    """V (and Z) paired with y ``shift`` samples later (a timing mismatch test)."""
    def fn(r):
        V, Z, y = r["_V"], r["_Z"], r["_y"]
        n = len(V)
        if shift >= 0:
            rr = dict(r, _V=V[shift:], _Z=Z[shift:], _y=y[:n - shift])
        else:
            rr = dict(r, _V=V[:n + shift], _Z=Z[:n + shift], _y=y[-shift:])
        return run_estimator(rr)
    return fn


def _shifted_skip(shift, skip=60):
    """As _shifted, without the first ``skip`` samples (the prefilter's start transient,
    which a shift misaligns)."""
    def fn(r):
        V, Z, y = r["_V"], r["_Z"], r["_y"]
        n = len(V)
        if shift > 0:
            V, Z, y = V[shift:], Z[shift:], y[:n - shift]
        elif shift < 0:
            V, Z, y = V[:n + shift], Z[:n + shift], y[-shift:]
        return run_estimator(dict(r, _V=V[skip:], _Z=Z[skip:], _y=y[skip:]))
    return fn


def _half_shift(which, frac=0.5):
    """V and/or Z taken ``frac`` of a sample earlier (linear interpolation) against y."""
    def fn(r):
        rr = dict(r)
        for k in which:
            A = r[k]
            B = A.copy()
            B[1:] = (1.0 - frac) * A[1:] + frac * A[:-1]
            rr[k] = B
        return run_estimator(rr)
    return fn


def _row_weight(row, k):
    """The wrench row ``row`` (0-5: f_x..tau_z) with its sigma times k."""
    def fn(r):
        sig = np.array(r["_sigma"], dtype=float)
        sig[row] *= k
        return run_estimator(dict(r, _sigma=sig))
    return fn


def _forget(st, lam):
    from dataclasses import replace
    return replace(st, P=st.P / lam, S_zz=st.S_zz * lam, info=st.info * lam,
                   P0_inv=st.P0_inv * lam, b_vy=st.b_vy * lam, c_yy=st.c_yy * lam,
                   A=st.A * lam)


def angle_error(r, phi, Sigma, params=CELL_POSE_PARAMS):
    row = dict(r, phi_hat=list(phi), Sigma_phi=np.asarray(Sigma).ravel().tolist())
    X_true = np.array(r["X_GO_true"]).reshape(4, 4)
    return signed_yaw_error_deg(placed_X_GO(row, params=params), X_true)


def variant_baseline(r):
    return run_estimator(r)


def variant_recorded(r):
    return np.array(r["phi_hat"]), np.array(r["Sigma_phi"]).reshape(10, 10)


def variant_true_phi(r):
    return np.array(r["phi_true"]), np.array(r["Sigma_phi"]).reshape(10, 10)


def _forgetting(tau):
    return lambda r: run_estimator(r, forget=1.0 - 0.002 / tau)


def _truncated(share):
    return lambda r: run_estimator(r, n=int(round(share * len(r["_V"]))))


def _tail(share):
    """A fresh estimate on the window's last ``share`` only (the filtered data as they
    were: the filter's start transient is not repeated)."""
    def fn(r):
        k = len(r["_V"]) - int(round(share * len(r["_V"])))
        return run_estimator(dict(r, _V=r["_V"][k:], _Z=r["_Z"][k:], _y=r["_y"][k:]))
    return fn


def _scaled_sigma(k_mc, k_I):
    """Sigma-phi with the first-moment and inertia blocks' sigmas scaled by k (the
    cross terms by the product), as session 10's calibration found them too small."""
    def fn(r):
        phi, S = variant_recorded(r)
        k = np.array([1.0] + [k_mc] * 3 + [k_I] * 6)
        return phi, S * np.outer(k, k)
    return fn


def _mixed(true_blocks):
    """phi-hat with the blocks in ``true_blocks`` (of m, mc, I) taken from the true phi."""
    sl = {"m": slice(0, 1), "mc": slice(1, 4), "I": slice(4, 10)}

    def fn(r):
        phi, S = variant_recorded(r)
        phi = phi.copy()
        for b in true_blocks:
            phi[sl[b]] = np.array(r["phi_true"])[sl[b]]
        return phi, S
    return fn


VARIANTS = {"recorded": variant_recorded,
            "true_mc": _mixed(("mc",)), "true_I": _mixed(("I",)), "true_m": _mixed(("m",)),
            "baseline": variant_baseline,
            "true_phi": variant_true_phi,
            **{f"shift_{k}": _shifted(k) for k in (-2, -1, 1, 2)},
            **{f"skip60_shift_{k}": _shifted_skip(k) for k in (-2, -1, 0, 1)},
            **{f"row{i}_x{k}": _row_weight(i, k) for i in range(6) for k in (3, 100)},
            "half_VZ": _half_shift(("_V", "_Z")), "half_V": _half_shift(("_V",)),
            "half_Z": _half_shift(("_Z",)), "half_y": _half_shift(("_y",)),
            "quarter_VZ": _half_shift(("_V", "_Z"), 0.25),
            "quarter_y": _half_shift(("_y",), 0.25),
            **{f"forget_{t}": _forgetting(t) for t in (0.4, 0.8, 1.6, 3.2)},
            **{f"trunc_{s}": _truncated(s) for s in (0.5, 0.75, 0.9)},
            **{f"tail_{s}": _tail(s) for s in (0.5, 0.75, 0.9)},
            **{f"sigma_{a}_{b}": _scaled_sigma(a, b) for a, b in
               ((2.5, 1.7), (2.5, 2.5), (1.7, 2.5), (1.0, 2.0), (2.0, 1.0), (1.0, 3.0),
                (1.0, 5.0), (1.0, 10.0), (2.5, 5.0), (0.5, 1.0))}}


def summary(errs):
    a = np.abs(errs)
    return (f"n {len(a)}, mean {a.mean():.3f}, median {np.median(a):.3f}, "
            f"p90 {np.percentile(a, 90):.3f}, signed {np.mean(errs):+.3f}")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("dirs", nargs="+")
    p.add_argument("--variant", nargs="+", default=["recorded", "baseline"])
    p.add_argument("--only-success", action="store_true")
    a = p.parse_args(argv)
    rows = load(a.dirs)
    if a.only_success:
        rows = [r for r in rows if r.get("success")]
    logged = np.array([r["logged_angle_err"] if r["logged_angle_err"] is not None
                       else np.nan for r in rows])
    print(f"{len(rows)} windows; logged (campaign) |error|: mean {np.nanmean(logged):.3f}")
    base = None
    for name in a.variant:
        fn = VARIANTS[name]
        errs = np.array([angle_error(r, *fn(r)) for r in rows])
        line = f"{name:14s} {summary(errs)}"
        if base is not None:
            d = np.abs(errs) - np.abs(base)
            line += f"; paired d|e| {d.mean():+.3f} +- {d.std(ddof=1) / math.sqrt(len(d)):.3f}"
        else:
            base = errs
        print(line, flush=True)


if __name__ == "__main__":
    main()
