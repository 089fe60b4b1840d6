"""Campaign scaling: ``python -m benchmarks.campaign`` prints one JSON object.

The same seeded trials (unknown objects, one small pile each, one pick) run through
``diagrams.campaign.run_campaign`` with 1 and 2 local workers and through a local Ray with
2 CPUs.  Trials per minute count the whole wall time, worker start-up (each spawned worker
imports Drake once) included; ``speedup_2_workers`` = rate(2) / rate(1) (goal >= 1.8 on 2
cores).  ``busy_fraction`` = the trials' summed wall time / (workers x campaign wall time):
what start-up (spawning workers, importing Drake, ~3-4 s per worker) and an uneven last
round leave idle; ``trial_cpu_per_wall`` tells a trial that waited for a core (< 1) from
one that used extra threads (> 1).  ``hardware_probe`` runs a fixed CPU workload alone and
twice at once: its ``speedup_ceiling_2_workers`` is what the machine itself allows.
``speedup_2_workers_same_cpu`` corrects the speedup for a drift of the machine's speed
between the 1- and 2-worker phases (the ratio of their mean trial CPU times).
Before the first phase the trials' piles are settled into ``out/.pile_cache`` (untimed,
reported as ``pile_warmup``): otherwise, on a cold cache, the 1-worker phase alone would pay
for the settling and the speedup would be overstated (session 20 measured 2.70x raw against
1.83x at equal CPU in such a run).
The default (12 trials of 3-part piles, one pick, 8 s simulated) is a
small campaign's mix; ``--trials 4 --parts 1 --max-time 6`` (1-2 s trials) measures mostly
start-up.  The machine is shared, so the numbers are provisional.
"""

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import json  # noqa: E402
import statistics  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

from diagrams.campaign import run_campaign  # noqa: E402
from diagrams.campaign_trial import TrialSettings  # noqa: E402


def _probe_work(n: int = 6_000_000) -> float:
    """A fixed single-thread CPU workload (Python loop + small numpy products, the mix of a
    trial's step); returns its CPU time [s]."""
    import numpy as np

    c0 = time.process_time()
    acc = 0
    for i in range(n):
        acc += i * i
    a = np.linspace(0.0, 1.0, 64 * 64).reshape(64, 64)
    for _ in range(n // 1000):
        a = a @ a
        a /= a.max()
    return time.process_time() - c0


def hardware_probe(repeats: int = 3) -> dict:
    """The machine's own ceiling for 2 workers: the same fixed workload in 1 process, then in
    2 processes at once (spawned, started together); median over ``repeats`` of each.  If the
    2 cores slow each other down by a fraction x (shared caches, a hypervisor's SMT siblings,
    clock), no campaign can scale beyond 2 / (1 + x)."""
    import concurrent.futures as cf
    import multiprocessing

    ctx = multiprocessing.get_context("spawn")
    alone, pair = [], []
    with cf.ProcessPoolExecutor(max_workers=2, mp_context=ctx) as pool:
        pool.submit(_probe_work, 10).result()
        list(pool.map(_probe_work, [10, 10]))  # both workers started
        for _ in range(repeats):
            t0 = time.perf_counter()
            pool.submit(_probe_work).result()
            alone.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            list(pool.map(_probe_work, [6_000_000, 6_000_000]))
            pair.append(time.perf_counter() - t0)
    a, p = statistics.median(alone), statistics.median(pair)
    return {"alone_s": a, "pair_s": p, "pair_slowdown": p / a - 1.0,
            "speedup_ceiling_2_workers": 2.0 * a / p, "repeats": repeats}


def warm_piles(seeds, settings) -> dict:
    """Settle (or load) the pile of every trial once, so that both timed phases find it in
    ``out/.pile_cache``.  Returns how many piles there were, how many had to be settled now
    and the wall time it took."""
    from diagrams.campaign_trial import cell_options_for
    from diagrams.pile import generate_pile

    t0 = time.perf_counter()
    settled = 0
    for seed in seeds:
        pile = generate_pile(cell_options_for("unknown-objects", seed, settings).pile)
        settled += not pile.from_cache
    return {"piles": len(seeds), "settled_now": settled,
            "wall_s": time.perf_counter() - t0}


def measure(seeds, settings, workers, ray_address=None) -> dict:
    with tempfile.TemporaryDirectory(prefix="campaign_bench_") as tmp:
        t0 = time.perf_counter()
        report = run_campaign("unknown-objects", seeds, settings, Path(tmp), workers=workers,
                              ray_address=ray_address, progress=False)
        wall = time.perf_counter() - t0
    per_trial = report["wall_s_per_trial"]
    cpu = report["cpu_s_per_trial"]
    busy = per_trial["mean"] * report["trials"] / (workers * wall)
    return {"workers": workers, "trials": report["trials"], "wall_s": wall,
            "trials_per_minute": 60.0 * report["trials"] / wall,
            "trial_wall_s_mean": per_trial["mean"], "trial_cpu_s_mean": cpu["mean"],
            # > 1: the trial used more than one thread; < 1: it waited for a core
            "trial_cpu_per_wall": cpu["mean"] / per_trial["mean"],
            "busy_fraction": round(busy, 3),
            "trials_by_status": report["trials_by_status"]}


def speedup(one: dict, many: dict) -> float:
    """Trials per minute with ``many`` workers / with ``one``."""
    return many["trials_per_minute"] / one["trials_per_minute"]


def same_cpu_speedup(one: dict, many: dict) -> float:
    """The speedup had a trial cost the same CPU time in both measurements: the rate ratio
    times (mean trial CPU with ``many`` workers / with ``one``).  On a shared machine whose
    speed drifts between the two phases (a trial's CPU time alone and in pairs differed
    by up to 30 % here in session 20), this tells the scaling from the drift."""
    return speedup(one, many) * many["trial_cpu_s_mean"] / one["trial_cpu_s_mean"]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.campaign", description=__doc__)
    ap.add_argument("--trials", type=int, default=12, help="trials per measurement (>= 2)")
    ap.add_argument("--parts", type=int, default=3, help="parts per pile")
    ap.add_argument("--max-time", type=float, default=8.0, help="simulated time per trial [s]")
    ap.add_argument("--no-ray", action="store_true", help="skip the Ray measurement")
    ap.add_argument("--no-probe", action="store_true",
                    help="skip the hardware probe (a fixed workload alone vs 2 at once)")
    args = ap.parse_args(argv)
    if args.trials < 2 or args.parts < 1 or not args.max_time > 0:
        ap.error("need --trials >= 2, --parts >= 1 and --max-time > 0")
    seeds = list(range(args.trials))
    settings = TrialSettings(n_parts=args.parts, picks=1, max_time=args.max_time)
    warmup = warm_piles(seeds, settings)
    one = measure(seeds, settings, 1)
    two = measure(seeds, settings, 2)
    out = {"machine": {"cpus": os.cpu_count(), "load_avg_1min": os.getloadavg()[0],
                       "note": "shared machine: provisional"},
           "trial": {"experiment": "unknown-objects", "parts": args.parts, "picks": 1,
                     "max_time_s": args.max_time},
           "pile_warmup": warmup,
           "local_1_worker": one, "local_2_workers": two,
           "speedup_2_workers": speedup(one, two)}
    out["speedup_2_workers_same_cpu"] = same_cpu_speedup(one, two)
    if not args.no_probe:
        out["hardware_probe"] = hardware_probe()
    if not args.no_ray:
        import ray

        try:
            ray2 = measure(seeds, settings, 2, ray_address="local")
        finally:
            ray.shutdown()
        out["ray_local_2_workers"] = ray2
        out["speedup_ray_2_workers"] = speedup(one, ray2)
        out["speedup_ray_2_workers_same_cpu"] = same_cpu_speedup(one, ray2)
    print(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
