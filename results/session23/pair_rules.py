"""Session 23: the sleeper's two wake rules on the same bin-picking seeds, paired by seed.

    python results/session23/pair_rules.py RADIUS/trials.jsonl PROXIMITY/trials.jsonl

Per rule: rods seated, attempts, the mean grasp-angle error, simulated and CPU time summed
over the trials and their ratio (the CPU real-time factor of the campaign); then the seeds
whose outcome differs."""

import json
import statistics
import sys


def load(path):
    return {r["seed"]: r for r in map(json.loads, open(path))}


def summary(recs):
    angles = [a for r in recs for a in (r["angle_error_deg"] or [])
              if a is not None]
    sim, cpu = sum(r["sim_time"] for r in recs), sum(r["cpu_s"] for r in recs)
    return {"trials": len(recs), "seated": sum(bool(r["success"]) for r in recs),
            "attempts": sum(r["attempts"] for r in recs),
            "angle_error_deg_mean": round(statistics.fmean(angles), 3) if angles else None,
            "estimates": len(angles), "sim_s": round(sim, 1), "cpu_s": round(cpu, 1),
            "cpu_rtf": round(sim / cpu, 3)}


def main(a_path, b_path):
    a, b = load(a_path), load(b_path)
    seeds = sorted(set(a) & set(b))
    out = {"seeds": [seeds[0], seeds[-1]], "a": summary([a[s] for s in seeds]),
           "b": summary([b[s] for s in seeds])}
    per_seed = [(a[s]["cpu_s"] / a[s]["sim_time"]) / (b[s]["cpu_s"] / b[s]["sim_time"])
                for s in seeds]
    out["cpu_per_sim_s_ratio_a_over_b_median"] = round(statistics.median(per_seed), 3)
    out["differ"] = [s for s in seeds if (a[s]["success"], a[s]["attempts"])
                     != (b[s]["success"], b[s]["attempts"])]
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main(*sys.argv[1:])
