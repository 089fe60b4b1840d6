"""Rebuild the estimator's regressor from captured raw IMU data with other conventions.

    python results/session15/replay_raw.py DIR [DIR ...] [--variant NAME ...]

DIR holds ``capture_raw.py``'s phi_at_switch.jsonl and raw_SEED.npz.  Per window: V is
rebuilt from (acc, omega, alpha) (``data_matrix_unchecked``), the wrench y corrected for
the gripper's own load with the rebuilt V (y + (V - V') phi_gripper), both filtered by
the cell estimator's own prefilter from rest, the cell's recursion run, and the pose
chain's grasp angle compared with the plant's at the switch.  ``baseline`` must reproduce
the recorded phi-hat.  Variants (VARIANTS): the omega of the omega-products one sample
earlier / the two samples' mean; the acceleration one sample earlier; alpha centred.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from results.session15 import replay_windows
from results.session15.replay_windows import angle_error, estimator, summary
from systems.inertial import estimators as E
from systems.inertial.data_matrix import data_matrix_unchecked
from systems.inertial.reference import gripper_phi_S


def load(dirs):
    return replay_windows.load(dirs, "raw", ("x", "acc", "w", "alpha"))


def rebuild(r, acc, w, alpha):
    """(V' rows, y') unfiltered: V' from the given IMU vectors, y' with the gripper's load
    taken off with V' instead of V."""
    x = r["_x"]
    V = x[:, 6:66].reshape(-1, 6, 10)
    Vn = np.array([data_matrix_unchecked(a, o, al) for a, o, al in zip(acc, w, alpha)])
    phi_g = np.asarray(gripper_phi_S(r["opening"]), dtype=float)
    y = x[:, :6] + (V - Vn) @ phi_g
    return Vn, y


def run(r, Vn, y):
    est = estimator()
    filt = est._filter
    zf = filt.initial_state(126)
    st = est._fresh_est()
    Zraw = r["_x"][:, 66:]
    for k in range(len(y)):
        xk = np.concatenate([y[k], Vn[k].ravel(), Zraw[k]])
        zf, out = filt.step(zf, xk)
        st = E.update(st, out[6:66].reshape(6, 10),
                      out[66:].reshape(6, 10) if st.method == E.EstimatorMethod.RIV else None,
                      out[:6], est._sigma)
    return st.phi.copy(), E.covariance(st) * est._kcorr


def _prev(a):
    b = a.copy()
    b[1:] = a[:-1]
    return b


def v_baseline(r):
    return run(r, *rebuild(r, r["_acc"], r["_w"], r["_alpha"]))


def v_raw_as_captured(r):
    x = r["_x"]
    return run(r, x[:, 6:66].reshape(-1, 6, 10), x[:, :6])


def v_omega_prev(r):
    return run(r, *rebuild(r, r["_acc"], _prev(r["_w"]), r["_alpha"]))


def v_omega_mean(r):
    return run(r, *rebuild(r, r["_acc"], 0.5 * (r["_w"] + _prev(r["_w"])), r["_alpha"]))


def v_acc_prev(r):
    return run(r, *rebuild(r, _prev(r["_acc"]), r["_w"], r["_alpha"]))


def v_alpha_prev(r):
    return run(r, *rebuild(r, r["_acc"], r["_w"], _prev(r["_alpha"])))


def v_alpha_next(r):
    a = r["_alpha"].copy()
    a[:-1] = r["_alpha"][1:]
    return run(r, *rebuild(r, r["_acc"], r["_w"], a))


def _frac(a, s):
    """a taken ``s`` samples later (s < 0: earlier), linear interpolation, ends held."""
    b = a.copy()
    if s < 0:
        b[1:] = (1 + s) * a[1:] + (-s) * a[:-1]
    else:
        b[:-1] = (1 - s) * a[:-1] + s * a[1:]
    return b


def _shift_of(name, s):
    def fn(r):
        q = {k: r[f"_{k}"] for k in ("acc", "w", "alpha")}
        q[name] = _frac(q[name], s)
        return run(r, *rebuild(r, q["acc"], q["w"], q["alpha"]))
    return fn


def _y_shift(s):
    def fn(r):
        Vn, y = rebuild(r, r["_acc"], r["_w"], r["_alpha"])
        return run(r, Vn, _frac(y, s))
    return fn


VARIANTS = {**{f"{n}_{s:+}": _shift_of(n, s) for n in ("acc", "w", "alpha")
               for s in (-0.5, -0.25, 0.25, 0.5)},
            **{f"y_{s:+}": _y_shift(s) for s in (-0.25, 0.25)},
            "baseline": v_baseline, "as_captured": v_raw_as_captured,
            "omega_prev": v_omega_prev, "omega_mean": v_omega_mean, "acc_prev": v_acc_prev,
            "alpha_prev": v_alpha_prev, "alpha_next": v_alpha_next}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("dirs", nargs="+")
    p.add_argument("--variant", nargs="+", default=["baseline"])
    a = p.parse_args(argv)
    rows = load(a.dirs)
    print(f"{len(rows)} windows")
    rec = np.array([angle_error(r, np.array(r["phi_hat"]),
                                np.array(r["Sigma_phi"]).reshape(10, 10)) for r in rows])
    print(f"{'recorded':14s} {summary(rec)}")
    for name in a.variant:
        out = [VARIANTS[name](r) for r in rows]
        errs = np.array([angle_error(r, *o) for r, o in zip(rows, out)])
        dphi = max(float(np.max(np.abs(o[0] - np.array(r["phi_hat"])))) for r, o in
                   zip(rows, out))
        d = np.abs(errs) - np.abs(rec)
        print(f"{name:14s} {summary(errs)}; max |phi - recorded| {dphi:.2e}; paired d|e| "
              f"{d.mean():+.3f} +- {d.std(ddof=1) / math.sqrt(max(len(d) - 1, 1)):.3f}",
              flush=True)


if __name__ == "__main__":
    main()
