"""Where independent tasks run: in this process, in local worker processes (`--jobs N`), or as
Ray tasks (`--executor ray`) on a local Ray instance or a cluster (RAY_ADDRESS). The same tasks
and the same results in the same order whichever is chosen: the executor never changes a byte.
On Ray a task lost with its node runs again on another (tasks are idempotent), each task runs in
the driver's working folder, and a cluster that is not there, or goes away, is one line."""

from __future__ import annotations

import os
import socket
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from topobench_sim.errors import InputError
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
            _check_address()  # before a command writes anything


def _check_address() -> None:
    """A plain HOST:PORT in RAY_ADDRESS where nothing listens is one line now, not a hang in ray.init."""
    address = os.environ.get("RAY_ADDRESS")
    gcs = _host_port(address) if address else None
    if gcs is not None and not _answers(*gcs):
        raise InputError(f"RAY_ADDRESS={address}", "no Ray cluster answers there", "start its head with "
                         "`ray start --head --port=PORT`, or unset RAY_ADDRESS for a local instance")


def run_tasks(fn: Callable[[Any], Any], tasks: Sequence[Any], executor: Executor, *, label: str, unit: str,
              weights: Sequence[int] | None = None, progress: bool = True,
              on_result: Callable[[int, Any], None] | None = None) -> list:
    """fn(task) for every task; results in task order; a progress bar counts `weights` (1 per task by default).
    `on_result(i, result)` runs in this process as each task's result arrives (in any order), while the
    workers go on with the others: work that needs a result can start before the last task ends."""
    from tqdm import tqdm

    weights = list(weights) if weights is not None else [1] * len(tasks)
    bar = tqdm(total=sum(weights), desc=label, unit=unit, disable=None if progress and tasks else True)
    results: list = [None] * len(tasks)

    def arrived(i: int, result: Any) -> None:
        results[i] = result
        bar.update(weights[i])
        if on_result is not None:
            on_result(i, result)

    try:
        if executor.kind == "ray":
            _run_ray(fn, tasks, executor, arrived)
        elif executor.jobs <= 1 or len(tasks) <= 1:
            for i, t in enumerate(tasks):
                arrived(i, fn(t))
        else:
            import multiprocessing as mp
            from concurrent.futures import ProcessPoolExecutor, as_completed

            with ProcessPoolExecutor(max_workers=executor.jobs, mp_context=mp.get_context("spawn"),
                                     initializer=_die_with_parent) as pool:
                futures = {pool.submit(fn, t): i for i, t in enumerate(tasks)}
                try:
                    for fut in as_completed(futures):
                        arrived(futures[fut], fut.result())
                except BaseException:
                    pool.shutdown(cancel_futures=True)  # a failed task or callback: start nothing more
                    raise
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


RAY_RETRIES = 2  # a task lost with its node or worker process runs again, on any node, at most this often
PROBE_S = 5.0  # how often a driver waiting on Ray tasks checks that the cluster's head still answers


def ray_connect(jobs: int = 1) -> None:
    """Join the Ray instance RAY_ADDRESS names, or start a local one; once per process. A cluster
    that does not answer or refuses this driver is one line (InputError), not a hang or a traceback."""
    import ray

    if ray.is_initialized():
        return
    address = os.environ.get("RAY_ADDRESS")
    if not address:
        ray.init(num_cpus=jobs if jobs > 1 else None, include_dashboard=False, log_to_driver=False)
        return
    _check_address()
    try:
        ray.init(log_to_driver=False)
    except ConnectionError as err:  # Ray's AuthenticationError is one too
        fix = ("give this process the cluster's token: RAY_AUTH_TOKEN, or ~/.ray/auth_token (docs/scale-out.md)"
               if "token" in str(err).lower() else "check the address, and that this machine runs the cluster's Ray")
        raise InputError(f"RAY_ADDRESS={address}", f"cannot join the Ray cluster: {_first_sentence(err)}",
                         fix) from None


def _host_port(address: str) -> tuple[str, int] | None:
    """(host, port) of a plain `HOST:PORT` address; None for `auto`, `local` and `ray://…` (Ray resolves those)."""
    host, _, port = address.rpartition(":")
    return (host.strip("[]"), int(port)) if host and "://" not in address and port.isdigit() else None


def _answers(host: str, port: int, timeout: float = 2.0) -> bool:
    """Whether something accepts a TCP connection at host:port (a Ray head's GCS listens there)."""
    try:
        with socket.create_connection((host, port), timeout=timeout):
            return True
    except OSError:
        return False


def _first_sentence(err: BaseException) -> str:
    """The first sentence of an error's first line (Ray's messages run over many lines)."""
    line = (str(err).strip().splitlines() or [type(err).__name__])[0]
    return line.split(". ")[0].rstrip(".")[:200]


def _in_folder(folder: str, fn: Callable[[Any], Any], task: Any) -> Any:
    """fn(task) in the driver's working folder where the node has it (a folder every node mounts at the
    same path), so that a relative path in a task means on every node what it means to the driver."""
    if os.getcwd() != folder and os.path.isdir(folder):
        os.chdir(folder)
    return fn(task)


def _run_ray(fn, tasks, executor: Executor, arrived: Callable[[int, Any], None]) -> None:
    """Tasks are idempotent (a retried render finds or replaces what its lost attempt left), so Ray may
    run a task lost with its node again elsewhere; a head that stops answering ends the run with one line."""
    import ray

    ray_connect(executor.jobs)
    name = getattr(fn, "__name__", "task")  # what the worker's process title and `ray status` show
    remote = ray.remote(num_cpus=1, max_retries=RAY_RETRIES)(_in_folder).options(name=name)
    cwd = os.getcwd()
    pending = {remote.remote(cwd, fn, t): i for i, t in enumerate(tasks)}
    head = _host_port(ray.get_runtime_context().gcs_address)
    # Ray ends the driver process itself when the head is away this long; stop first, with one line,
    # leaving Ray's disconnect (about 6 s) the other half.
    patience = float(os.environ.get("RAY_gcs_rpc_server_reconnect_timeout_s", 60)) / 2
    seen = time.monotonic()  # when the head last answered
    while pending:
        away = time.monotonic() - seen > PROBE_S + 1  # then look every second
        done, _ = ray.wait(list(pending), num_returns=1, timeout=1.0 if away else PROBE_S)
        if not done:
            if head is None or _answers(*head):
                seen = time.monotonic()
            elif time.monotonic() - seen >= patience:
                raise InputError(f"Ray cluster {head[0]}:{head[1]}", f"its head has not answered for {patience:.0f} s",
                                 "start the cluster again and run the same command: generate resumes where it stopped")
            continue
        seen = time.monotonic()  # a result came: the cluster works
        for ref in done:
            i = pending.pop(ref)
            try:
                result = ray.get(ref)
            except ray.exceptions.RayTaskError as err:  # the task's own error, as the local executors raise it
                raise (err.cause if isinstance(err.cause, BaseException) else err) from None
            except ray.exceptions.RayError as err:  # lost with its node or worker more often than Ray retries
                raise InputError(f"Ray task {name}",
                                 f"lost {RAY_RETRIES + 1} times: {type(err).__name__}: {_first_sentence(err)}",
                                 "check the cluster (`ray status`) and run the same command again: generate "
                                 "resumes where it stopped") from None
            arrived(i, result)
