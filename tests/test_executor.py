"""The executors run the same tasks to the same results in the same order; a task's own error
comes back as itself (so the CLI still prints one line), not wrapped by the executor."""

import pytest

from topobench_sim.errors import InputError
from topobench_sim.executor import Executor, run_tasks


def square_or_fail(x: int) -> int:
    if x < 0:
        raise InputError(f"task-{x}.yaml", "field 'x': negative")
    return x * x


TASKS = list(range(7))


@pytest.mark.parametrize("executor", [Executor("local", 1), Executor("local", 2)])
def test_local_executors_keep_task_order(executor):
    assert run_tasks(square_or_fail, TASKS, executor, label="t", unit="task", progress=False) == [x * x for x in TASKS]


def test_local_pool_raises_the_tasks_own_error():
    with pytest.raises(InputError, match="field 'x': negative"):
        run_tasks(square_or_fail, [1, -1, 2], Executor("local", 2), label="t", unit="task", progress=False)


@pytest.mark.slow
def test_ray_executor_on_a_local_instance():
    pytest.importorskip("ray", reason="the ray extra: pip install 'topobench-sim[ray]'")
    ray_ex = Executor("ray", 2)
    assert run_tasks(square_or_fail, TASKS, ray_ex, label="t", unit="task", progress=False) == [x * x for x in TASKS]
    with pytest.raises(InputError, match="field 'x': negative") as info:
        run_tasks(square_or_fail, [1, -1], ray_ex, label="t", unit="task", progress=False)
    assert str(info.value).startswith("task--1.yaml")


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
