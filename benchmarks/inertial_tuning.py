"""Sigma_fQ and the J_KL threshold of the SkldSwitch from tuning trials (issue 5).

``python -m benchmarks.inertial --seed 0 --trials N --trace-dt 0.01 --rows-out tune.json``
records, every 10 ms of each trial's estimation, the estimator's phi-hat, Sigma-phi,
status and the angle error of the pose it gives (seed 0: disjoint from the evaluation
seed 1).  ``python -m benchmarks.inertial_tuning tune.json [...]`` then prints one JSON
object:

* the *target widths*: per held tuning trial, the features' standard deviations
  (scaled unscented transform of (phi-hat, Sigma-phi), as the switch computes them) at the
  first consistent trace point from which the angle error stays <= ``angle_ok_deg``
  (1 deg, the goal) to the end of the window; their median over the trials, per feature.
  Sigma_fQ = diag(target widths^2): J_KL (Eq. 7) is smallest when the estimate is exactly
  as wide as the reference, so the switch fires when the estimate has the spread at
  which its angle is good to 1 deg (if its features agree with f_Q);
* the SkldConfig values that give those widths (``rel_sigma_mass`` = target m / m_Q, an
  absolute ``abs_sigma_inertia`` per moment, I1, I2, I3 each its own target width
  (``--one-floor``: the median of the three, the session-3 rule): at the switch the
  moments' widths are far above any manufacturing tolerance, so ``rel_sigma_inertia``
  stays the tolerance and the floors decide);
* per method, the switch replayed on the traces for the current and the derived config
  (first trace point with a consistent estimate and J_KL below the threshold).

Only held trials (the rod moved < 2 deg and < 2 mm in the jaws) are used.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import replace

import numpy as np

from models.parts import PART_LIBRARY
from systems.inertial.consistency import EstimateStatus
from systems.inertial.skld import (
    feature_distribution,
    floor_at_reference,
    reference_covariance,
    symmetric_kl,
)
from systems.inertial.skld_system import SkldConfig

ANGLE_OK_DEG = 1.0


def features(point: dict, cfg: SkldConfig | None = None):
    """(f_o, Sigma_fo) of a trace point (the switch's unscented transform)."""
    cfg = cfg or SkldConfig()
    phi = np.asarray(point["phi"])
    S = np.asarray(point["Sigma_phi"]).reshape(10, 10)
    f_o, S_o = feature_distribution(phi, S, cfg.unscented)
    return f_o, 0.5 * (S_o + S_o.T) + 1e-30 * np.eye(4)


def _consistent(p: dict) -> bool:
    return p["status"] == EstimateStatus.CONSISTENT


def target_point(trace: list[dict], angle_ok_deg: float = ANGLE_OK_DEG) -> dict | None:
    """The first consistent point from which the angle error stays <= angle_ok_deg."""
    best = None
    for p in reversed(trace):
        if not _consistent(p) or p["angle_error_deg"] is None \
                or p["angle_error_deg"] > angle_ok_deg:
            break
        best = p
    return best


def target_widths(rows: list[dict], angle_ok_deg: float = ANGLE_OK_DEG):
    """(median widths (4,), per-trial widths (K, 4), trial times (K,)) over held rows."""
    widths, times = [], []
    for r in rows:
        if not r.get("held", True):
            continue
        p = target_point(r["trace"], angle_ok_deg)
        if p is None:
            continue
        widths.append(np.sqrt(np.diag(features(p)[1])))
        times.append(p["t"])
    W = np.array(widths)
    return np.median(W, axis=0), W, np.array(times)


def j_at_targets(rows: list[dict], cfg: SkldConfig, angle_ok_deg: float = ANGLE_OK_DEG):
    """J_KL (with ``cfg``'s reference) at each held trial's target point."""
    f_Q = np.asarray(PART_LIBRARY["piston_rod"].f_Q)
    S_Q = reference_covariance(f_Q, cfg.rel_sigma_mass, cfg.rel_sigma_inertia,
                               cfg.abs_sigma_inertia)
    out = []
    for r in rows:
        p = target_point(r["trace"], angle_ok_deg) if r.get("held", True) else None
        if p is not None:
            f_o, S_o = features(p, cfg)
            out.append(symmetric_kl(
                f_o, floor_at_reference(S_o, S_Q) if cfg.floor_estimate else S_o, f_Q, S_Q))
    return np.array(out)


def config_from_widths(widths, base: SkldConfig | None = None,
                       per_moment: bool = True) -> dict:
    base = base or SkldConfig()
    f_Q = np.asarray(PART_LIBRARY["piston_rod"].f_Q)
    if per_moment:
        floor = tuple(float(w) for w in widths[1:])
    else:
        floor = float(np.median(widths[1:]))
    return dict(rel_sigma_mass=float(widths[0] / f_Q[0]),
                rel_sigma_inertia=base.rel_sigma_inertia, abs_sigma_inertia=floor)


def replay(rows: list[dict], cfg: SkldConfig) -> dict:
    """The switch on the traces: time, angle error and J there, per trial."""
    f_Q = np.asarray(PART_LIBRARY["piston_rod"].f_Q)
    S_Q = reference_covariance(f_Q, cfg.rel_sigma_mass, cfg.rel_sigma_inertia,
                               cfg.abs_sigma_inertia)
    out = []
    for r in rows:
        if not r.get("held", True):
            continue
        hit, J_min = None, np.inf
        for p in r["trace"]:
            if not _consistent(p):
                continue
            f_o, S_o = features(p, cfg)
            J = symmetric_kl(f_o, floor_at_reference(S_o, S_Q) if cfg.floor_estimate else S_o,
                             f_Q, S_Q)
            J_min = min(J_min, J)
            if J < cfg.threshold:
                hit = dict(t=p["t"], angle_error_deg=p["angle_error_deg"], J=J)
                break
        out.append(dict(switch=hit, J_min=float(J_min)))
    sw = [o["switch"] for o in out if o["switch"] is not None]
    ang = [s["angle_error_deg"] for s in sw if s["angle_error_deg"] is not None]
    return dict(trials=len(out), switched=len(sw),
                switch_time_s_median=float(np.median([s["t"] for s in sw])) if sw else None,
                switch_time_s_max=float(max(s["t"] for s in sw)) if sw else None,
                angle_error_deg_mean=float(np.mean(ang)) if ang else None,
                angle_error_deg_max=float(max(ang)) if ang else None,
                J_min_median=float(np.median([o["J_min"] for o in out])))


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("rows", nargs="+", help="rows files of benchmarks.inertial --trace-dt")
    ap.add_argument("--method", default="RIV")
    ap.add_argument("--angle-ok-deg", type=float, default=ANGLE_OK_DEG)
    ap.add_argument("--one-floor", action="store_true",
                    help="one sigma floor for the three moments (their median)")
    args = ap.parse_args(argv)
    rows: dict[str, list] = {}
    for path in args.rows:
        with open(path) as f:
            for k, v in json.load(f)["rows"].items():
                rows.setdefault(k, []).extend(v)
    med, W, times = target_widths(rows[args.method], args.angle_ok_deg)
    current = SkldConfig()
    derived = config_from_widths(med, current, per_moment=not args.one_floor)
    new = SkldConfig(threshold=current.threshold, **derived)
    print(json.dumps(dict(
        method=args.method, angle_ok_deg=args.angle_ok_deg, tuning_trials=len(W),
        target_widths=[float(v) for v in med],
        target_widths_p10=[float(v) for v in np.percentile(W, 10, axis=0)],
        target_widths_p90=[float(v) for v in np.percentile(W, 90, axis=0)],
        target_time_s_median=float(np.median(times)), derived_config=derived,
        J_at_targets_derived=[round(float(v), 2) for v in j_at_targets(rows[args.method],
                                                                       new)],
        replay_current={k: replay(v, current) for k, v in rows.items()},
        replay_derived={k: replay(v, new) for k, v in rows.items()},
        replay_derived_unfloored={k: replay(v, replace(new, floor_estimate=False))
                                  for k, v in rows.items()})))


if __name__ == "__main__":
    main()
