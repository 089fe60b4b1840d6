"""Run campaign trials in parallel: a local spawn-process pool or a Ray cluster.

Both executors call ``on_result(record)`` as each trial ends (in completion order) and never
drop a trial: a worker that dies is recorded as ``status = "crashed"`` (after one retry, in
case it died for a neighbour's fault), one that overruns its hard wall-time limit as
``"timeout"`` (the worker is killed), each with its seed and error text.
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import os
import signal
import threading
import time
from collections.abc import Callable

from diagrams.campaign_trial import CampaignError, TrialSettings, _base, run_trial

HARD_TIMEOUT_GRACE = 120.0  # hard limit = settings.timeout_s + this (in-trial check first) [s]
POLL_S = 1.0  # how often the executors look at their running trials [s]
# A worker process is replaced after this many trials: a finished trial's Python systems are
# not freed (pydrake's C++-held references keep them alive, ~75 MB a trial, measured), so a
# long campaign in one worker would grow without bound; a fresh worker costs one import.
TRIALS_PER_WORKER = 10

Task = tuple[str, int, TrialSettings]


def failed_record(task: Task, status: str, error: str, wall_s: float) -> dict:
    out = _base(*task)
    out.update(status=status, error=error, wall_s=wall_s)
    return out


def _warm() -> None:
    """Pool initializer: each worker imports Drake and the cell once, one thread each (the
    parallelism is across trials)."""
    for name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
        os.environ.setdefault(name, "1")
    import diagrams.cell_run  # noqa: F401


def _kill_pool(pool: cf.ProcessPoolExecutor) -> None:
    for p in list(getattr(pool, "_processes", {}).values()):  # no public API to kill workers
        if p.is_alive():
            p.kill()
    pool.shutdown(wait=False, cancel_futures=True)


def _raise_system_exit(signum, frame):
    raise SystemExit(128 + signum)


def run_local(tasks: list[Task], workers: int, on_result: Callable[[dict], None],
              trials_per_worker: int = TRIALS_PER_WORKER) -> None:
    """Run ``tasks`` on ``workers`` spawned processes (at most ``workers`` in flight), each
    process replaced after ``trials_per_worker`` trials."""
    ctx = multiprocessing.get_context("spawn")
    if threading.current_thread() is threading.main_thread():
        # SIGTERM (kill, a batch scheduler) ends the campaign like Ctrl-C: the workers are
        # stopped, the trials recorded so far are kept and ``--resume`` continues
        signal.signal(signal.SIGTERM, _raise_system_exit)
    queue = list(tasks)
    crashes: dict[int, int] = {}
    while queue:
        pool = cf.ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_warm,
                                      max_tasks_per_child=trials_per_worker)
        running: dict[cf.Future, tuple[Task, float]] = {}
        broken = False
        try:
            while (queue or running) and not broken:
                while queue and len(running) < workers:
                    task = queue.pop(0)
                    running[pool.submit(run_trial, *task)] = (task, time.perf_counter())
                done, _ = cf.wait(running, timeout=POLL_S, return_when=cf.FIRST_COMPLETED)
                for fut in done:
                    task, t0 = running.pop(fut)
                    try:
                        on_result(fut.result())
                    except cf.process.BrokenProcessPool:
                        broken = True
                        running[fut] = (task, t0)  # counted with the others below
                now = time.perf_counter()
                for fut, (task, t0) in list(running.items()):
                    if now - t0 > task[2].timeout_s + HARD_TIMEOUT_GRACE:
                        running.pop(fut)
                        on_result(failed_record(task, "timeout", f"killed after {now - t0:.0f}"
                                                " s wall (hard limit)", now - t0))
                        broken = True  # the pool must go to stop that worker
            if broken:  # every trial in flight when a worker died: retry once, then record
                now = time.perf_counter()
                for fut, (task, t0) in running.items():
                    died = fut.done() and isinstance(fut.exception(), cf.process.BrokenProcessPool)
                    crashes[task[1]] = crashes.get(task[1], 0) + int(died)
                    if crashes[task[1]] >= 2:
                        on_result(failed_record(task, "crashed", "the worker process died "
                                                "(twice) while this trial ran", now - t0))
                    else:
                        queue.insert(0, task)
        except BaseException:  # Ctrl-C, SIGTERM (see below), an error in on_result
            _kill_pool(pool)  # no trial may run on in an orphaned worker
            raise
        finally:
            if broken:
                _kill_pool(pool)
            else:
                pool.shutdown(wait=True)


def init_ray(address: str | None, workers: int):
    import ray

    from models.gripper.user import GRIPPER_ENV

    # each Ray worker imports Drake and the cell when it starts, as the local pool's workers
    # do (``_warm``), not inside its first trial: that trial's ``cpu_s`` and ``wall_s`` would
    # carry the import (~1 s, measured); a user's gripper (diagrams.user_gripper) reaches the
    # workers as their environment
    runtime_env = {"worker_process_setup_hook": "diagrams.campaign_exec._warm"}
    if os.environ.get(GRIPPER_ENV):
        runtime_env["env_vars"] = {GRIPPER_ENV: os.environ[GRIPPER_ENV]}
    if not ray.is_initialized():
        if address:
            try:
                ray.init(address=address, log_to_driver=False, runtime_env=runtime_env)
            except Exception as error:  # noqa: BLE001 - ConnectionError, ValueError, ...
                raise CampaignError(f"--ray-address {address!r}: cannot connect to a Ray "
                                    f"cluster there ({type(error).__name__}: {error})") \
                    from None
        else:
            ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False,
                     runtime_env=runtime_env)
    return ray


def run_ray(tasks: list[Task], workers: int, on_result: Callable[[dict], None],
            address: str | None = None) -> None:
    """Run ``tasks`` as Ray tasks of the same ``run_trial`` (an existing cluster at
    ``address``, else a local Ray with ``workers`` CPUs); at most ``workers`` in flight."""
    ray = init_ray(address, workers)
    from ray.exceptions import GetTimeoutError, RayError

    remote = ray.remote(num_cpus=1, max_retries=1, max_calls=TRIALS_PER_WORKER)(run_trial)
    queue = list(tasks)
    running: dict = {}
    while queue or running:
        while queue and len(running) < workers:
            task = queue.pop(0)
            running[remote.remote(*task)] = (task, time.perf_counter())
        done, _ = ray.wait(list(running), num_returns=1, timeout=POLL_S)
        for ref in done:
            task, t0 = running.pop(ref)
            try:
                on_result(ray.get(ref, timeout=60))
            except (RayError, GetTimeoutError) as error:
                on_result(failed_record(task, "crashed", f"{type(error).__name__}: "
                                        f"{str(error)[:500]}", time.perf_counter() - t0))
        now = time.perf_counter()
        for ref, (task, t0) in list(running.items()):
            if now - t0 > task[2].timeout_s + HARD_TIMEOUT_GRACE:
                ray.cancel(ref, force=True)
                running.pop(ref)
                on_result(failed_record(task, "timeout", f"cancelled after {now - t0:.0f} s "
                                        "wall (hard limit)", now - t0))
