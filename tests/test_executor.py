"""The executors run the same tasks to the same results in the same order; a task's own error
comes back as itself (so the CLI still prints one line), not wrapped by the executor. Ray runs a
task whose worker died again, and a task lost too often or a cluster nobody answers at is one
line. (A real cluster of two node processes: tests/test_executor_nodes.py.)"""

import os
import signal
import socket
import time
from pathlib import Path

import pytest

from topobench_sim.errors import InputError
from topobench_sim.executor import Executor, _host_port, run_tasks

from tests.conftest import topobench


def square_or_fail(x: int) -> int:
    if x < 0:
        raise InputError(f"task-{x}.yaml", "field 'x': negative")
    return x * x


def die_once(marker: str) -> str:
    """Kill the worker process running it the first time (as a node lost mid-task), succeed when run again."""
    if not Path(marker).exists():
        Path(marker).write_text("the first attempt died here")
        os.kill(os.getpid(), signal.SIGKILL)
    return Path(marker).read_text()


def die_always(x: int) -> int:
    os.kill(os.getpid(), signal.SIGKILL)
    return x


TASKS = list(range(7))


@pytest.mark.parametrize("executor", [Executor("local", 1), Executor("local", 2)])
def test_local_executors_keep_task_order(executor):
    assert run_tasks(square_or_fail, TASKS, executor, label="t", unit="task", progress=False) == [x * x for x in TASKS]


def test_local_pool_raises_the_tasks_own_error():
    with pytest.raises(InputError, match="field 'x': negative"):
        run_tasks(square_or_fail, [1, -1, 2], Executor("local", 2), label="t", unit="task", progress=False)


def wait_for(marker: str) -> str:
    """Finish only once `marker` exists: a task that can end only if an earlier result was taken in first."""
    deadline = time.monotonic() + 60
    while not Path(marker).exists():
        if time.monotonic() > deadline:
            raise TimeoutError(f"{marker} never came")
        time.sleep(0.05)
    return "waited"


@pytest.mark.parametrize("executor", [Executor("local", 1), Executor("local", 2)])
def test_each_result_is_handed_over_as_it_arrives(executor, tmp_path):
    seen = []
    results = run_tasks(square_or_fail, TASKS, executor, label="t", unit="task", progress=False,
                        on_result=lambda i, r: seen.append((i, r)))
    assert results == [x * x for x in TASKS] and sorted(seen) == list(enumerate(results))


def test_a_result_is_handed_over_while_the_workers_go_on(tmp_path):
    # The second task ends only after the first task's result has been taken in (the callback writes its
    # marker): had the callbacks waited for the last task, it would never end.
    marker = tmp_path / "first-result-taken"
    tasks = [(square_or_fail, 3), (wait_for, str(marker))]
    got = run_tasks(call, tasks, Executor("local", 2), label="t", unit="task", progress=False,
                    on_result=lambda i, r: i == 0 and marker.write_text(str(r)))
    assert got == [9, "waited"]


def test_a_failing_callback_starts_no_more_tasks(tmp_path):
    def stop(i, r):
        raise InputError("callback", "stops the run")

    with pytest.raises(InputError, match="stops the run"):
        run_tasks(call, [(touch, str(tmp_path / f"t{i}")) for i in range(40)], Executor("local", 2), label="t",
                  unit="task", progress=False, on_result=stop)
    assert len(list(tmp_path.iterdir())) < 40


def call(task):
    fn, arg = task
    return fn(arg)


def touch(path: str) -> str:
    time.sleep(0.05)
    Path(path).touch()
    return path


@pytest.mark.slow
def test_ray_executor_on_a_local_instance():
    pytest.importorskip("ray", reason="the ray extra: pip install 'topobench-sim[ray]'")
    ray_ex = Executor("ray", 2)
    seen = []
    assert run_tasks(square_or_fail, TASKS, ray_ex, label="t", unit="task", progress=False,
                     on_result=lambda i, r: seen.append((i, r))) == [x * x for x in TASKS]
    assert sorted(seen) == [(x, x * x) for x in TASKS]
    with pytest.raises(InputError, match="field 'x': negative") as info:
        run_tasks(square_or_fail, [1, -1], ray_ex, label="t", unit="task", progress=False)
    assert str(info.value).startswith("task--1.yaml")


@pytest.mark.slow
def test_ray_runs_a_task_whose_worker_died_again_and_gives_up_with_one_line(tmp_path):
    pytest.importorskip("ray", reason="the ray extra: pip install 'topobench-sim[ray]'")
    ray_ex = Executor("ray", 2)
    marker = tmp_path / "attempt"
    assert run_tasks(die_once, [str(marker)], ray_ex, label="t", unit="task", progress=False) == \
        ["the first attempt died here"]
    with pytest.raises(InputError) as info:  # the first attempt and two retries all die
        run_tasks(die_always, [1], ray_ex, label="t", unit="task", progress=False)
    assert str(info.value).startswith("Ray task die_always: lost 3 times: WorkerCrashedError: ")
    assert "\n" not in str(info.value) and "run the same command again" in str(info.value)


def test_a_ray_address_nobody_answers_at_is_one_line_before_anything_is_written(tmp_path, monkeypatch):
    pytest.importorskip("ray", reason="the ray extra: pip install 'topobench-sim[ray]'")
    with socket.socket() as s:  # a port nothing listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    monkeypatch.setenv("RAY_ADDRESS", f"127.0.0.1:{port}")
    r = topobench("generate", "tiny", "--out", tmp_path / "split", "--executor", "ray", "--quiet")
    assert r.returncode == 2
    assert r.stderr == (f"topobench: error: RAY_ADDRESS=127.0.0.1:{port}: no Ray cluster answers there (start its "
                        "head with `ray start --head --port=PORT`, or unset RAY_ADDRESS for a local instance)\n")
    assert not (tmp_path / "split").exists()


def test_only_plain_host_port_addresses_are_probed():
    assert _host_port("10.0.0.5:6379") == ("10.0.0.5", 6379)
    assert _host_port("[::1]:6379") == ("::1", 6379)
    assert _host_port("auto") is None and _host_port("ray://head:10001") is None and _host_port("head") is None


def test_unknown_executor_is_refused():
    with pytest.raises(ValueError, match="unknown executor"):
        Executor("dask")


def test_local_workers_end_when_their_parent_is_killed():
    """A killed `generate` must not leave orphan workers rendering on into its output folder."""
    import signal
    import subprocess
    import sys
    import time
    from pathlib import Path

    script = ("import time\nfrom topobench_sim.executor import Executor, run_tasks\n"
              "run_tasks(time.sleep, [60] * 4, Executor('local', 2), label='t', unit='task', progress=False)\n")
    proc = subprocess.Popen([sys.executable, "-c", script])

    def children() -> list[int]:
        out = []
        for d in Path("/proc").iterdir():
            try:
                if d.name.isdigit() and int((d / "stat").read_text().rsplit(")", 1)[1].split()[1]) == proc.pid:
                    out.append(int(d.name))
            except (OSError, IndexError, ValueError):
                continue
        return out

    deadline = time.time() + 60
    while len(children()) < 3 and time.time() < deadline:  # two workers and the resource tracker
        time.sleep(0.2)
    time.sleep(5)  # the workers have started their tasks
    workers = children()
    assert len(workers) >= 2
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    deadline = time.time() + 20
    alive = workers
    while alive and time.time() < deadline:
        time.sleep(0.2)
        alive = [p for p in workers if Path(f"/proc/{p}").exists()
                 and Path(f"/proc/{p}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"]
    assert not alive, f"orphan workers {alive}"
