"""Where independent tasks run: in this process, in local worker processes (`--jobs N`), or as
Ray tasks (`--executor ray`) on a local Ray instance or a cluster (RAY_ADDRESS). The same tasks
and the same results in the same order whichever is chosen: the executor never changes a byte."""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from topobench_sim.extras import require

EXECUTORS = ("local", "ray")


@dataclass(frozen=True)
class Executor:
    """`local` with jobs = 1 runs in this process, jobs > 1 in that many spawned processes; `ray`
    submits one Ray task per unit to the instance RAY_ADDRESS names, or starts a local one with
    `jobs` CPUs (all cores when jobs = 1)."""

    kind: str = "local"
    jobs: int = 1

    def __post_init__(self) -> None:
        if self.kind not in EXECUTORS:
            raise ValueError(f"unknown executor {self.kind!r}; use one of {', '.join(EXECUTORS)}")
        if self.jobs < 1:
            raise ValueError("jobs must be at least 1")
        if self.kind == "ray":
            require("ray", "--executor ray")


def run_tasks(fn: Callable[[Any], Any], tasks: Sequence[Any], executor: Executor, *, label: str, unit: str,
              weights: Sequence[int] | None = None, progress: bool = True) -> list:
    """fn(task) for every task; results in task order; a progress bar counts `weights` (1 per task by default)."""
    from tqdm import tqdm

    weights = list(weights) if weights is not None else [1] * len(tasks)
    bar = tqdm(total=sum(weights), desc=label, unit=unit, disable=None if progress and tasks else True)
    results: list = [None] * len(tasks)
    try:
        if executor.kind == "ray":
            _run_ray(fn, tasks, executor, weights, bar, results)
        elif executor.jobs <= 1 or len(tasks) <= 1:
            for i, t in enumerate(tasks):
                results[i] = fn(t)
                bar.update(weights[i])
        else:
            import multiprocessing as mp
            from concurrent.futures import ProcessPoolExecutor, as_completed

            with ProcessPoolExecutor(max_workers=executor.jobs, mp_context=mp.get_context("spawn"),
                                     initializer=_die_with_parent) as pool:
                futures = {pool.submit(fn, t): i for i, t in enumerate(tasks)}
                for fut in as_completed(futures):
                    i = futures[fut]
                    results[i] = fut.result()
                    bar.update(weights[i])
    finally:
        bar.close()
    return results


def _die_with_parent() -> None:
    """A worker ends when the process that started it is killed (Linux), instead of rendering on as an orphan."""
    import ctypes
    import signal
    import sys

    if sys.platform.startswith("linux"):
        PR_SET_PDEATHSIG = 1
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)


def ray_connect(jobs: int = 1) -> None:
    """Join the Ray instance RAY_ADDRESS names, or start a local one; once per process."""
    import ray

    if ray.is_initialized():
        return
    if os.environ.get("RAY_ADDRESS"):
        ray.init(log_to_driver=False)
    else:
        ray.init(num_cpus=jobs if jobs > 1 else None, include_dashboard=False, log_to_driver=False)


def _run_ray(fn, tasks, executor: Executor, weights, bar, results) -> None:
    import ray

    ray_connect(executor.jobs)
    remote = ray.remote(num_cpus=1, max_retries=2)(fn)
    pending = {remote.remote(t): i for i, t in enumerate(tasks)}
    while pending:
        done, _ = ray.wait(list(pending), num_returns=1)
        for ref in done:
            i = pending.pop(ref)
            try:
                results[i] = ray.get(ref)
            except ray.exceptions.RayTaskError as err:  # the task's own error, as the local executors raise it
                raise (err.cause if isinstance(err.cause, BaseException) else err) from None
            bar.update(weights[i])
