"""A throwaway Ray cluster of several node processes on this machine, for tests and
benchmarks/ray_nodes.py: a head (`ray start --head`) and worker nodes (`ray start --address`),
each with its own CPUs, temp folder and ports, all stopped by killing exactly the processes they
started (never `ray stop`, which ends every Ray process of the user, other people's included).

Every process of a node, the Ray workers it spawns too, inherits the environment variable
`TOPOBENCH_RAY_NODE` naming the node, so a node is found and killed whole from /proc even after
its processes lost their parent. Ray 2.52+ turns token authentication on: the cluster gets a token
of its own through RAY_AUTH_TOKEN (nothing is written to ~/.ray). Linux only (/proc)."""

from __future__ import annotations

import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

RAY = str(Path(sys.executable).parent / "ray")
TOPOBENCH = str(Path(sys.executable).parent / "topobench")
MARK = "TOPOBENCH_RAY_NODE"
START_S = 120  # a node starts in 10-20 s on a busy 2-core machine
MESA_EGL = "libEGL_mesa"  # mapped once a worker has made its offscreen OpenGL context: it renders


def free_port() -> int:
    """A TCP port nobody listens on now (the kernel's pick)."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _read(pid: int, what: str) -> bytes:
    try:
        return Path(f"/proc/{pid}/{what}").read_bytes()
    except OSError:
        return b""


def _alive(pid: int) -> bool:
    stat = _read(pid, "stat")
    return bool(stat) and stat.rsplit(b")", 1)[1].split()[0] != b"Z"


def marked(mark: str) -> list[int]:
    """The live processes whose environment names `mark` (a node) or a node under it (a cluster's root)."""
    want, under = f"{MARK}={mark}".encode(), f"{MARK}={mark}/".encode()
    found = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            env = _read(int(d.name), "environ").split(b"\0")
            if any(v == want or v.startswith(under) for v in env) and _alive(int(d.name)):
                found.append(int(d.name))
    return found


def title(pid: int) -> str:
    """A process's first argument: Ray names a worker `ray::TASK` while it runs TASK, `ray::IDLE` otherwise."""
    return _read(pid, "cmdline").split(b"\0")[0].decode(errors="replace")


def maps_library(pid: int, name: str) -> bool:
    """Whether a process has the shared library `name` loaded (Mesa's EGL driver: it renders)."""
    return name.encode() in _read(pid, "maps")


def kill(pids: list[int]) -> None:
    """SIGKILL each process, as a machine that loses power: nothing cleans up."""
    for pid in pids:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            continue


@dataclass
class Node:
    """One `ray start --block` process and every process it started (raylet, agents, Ray workers)."""

    name: str
    mark: str
    proc: subprocess.Popen
    log: Path
    _pids: list[int] = field(default_factory=list)
    _listed_at: float = -1e9

    def processes(self) -> list[int]:
        """The node's live processes, also those whose parent died first (a scan of /proc)."""
        return marked(self.mark)

    def running(self, task: str) -> list[int]:
        """The node's Ray workers executing a task named `task` now. Cheap enough to ask ten times a
        second: the node's processes are looked up again every 0.2 s (a scan of /proc, 2–3 ms here). A
        render unit of the one-round recipe lasts about a second, so a slower look can miss a whole one."""
        if time.monotonic() - self._listed_at > 0.2:
            self._pids, self._listed_at = self.processes(), time.monotonic()
        return [p for p in self._pids if title(p) == f"ray::{task}"]

    def rendering(self) -> list[int]:
        """The node's workers inside a render unit (`run_unit`) with their renderer made."""
        return [p for p in self.running("run_unit") if maps_library(p, MESA_EGL)]

    def kill(self) -> None:
        """Kill the whole node at once (its raylet, its workers mid-task) and reap the `ray start` process."""
        kill(self.processes())
        self.proc.wait(timeout=30)


@dataclass
class LocalCluster:
    """A head and worker nodes under one short temp folder (Ray's socket paths must stay under 107
    characters); `env` is what a driver needs to join it (RAY_ADDRESS and the token)."""

    root: Path = field(default_factory=lambda: Path(tempfile.mkdtemp(prefix="tb-ray-", dir="/tmp")))
    token: str = field(default_factory=lambda: secrets.token_hex(32))
    nodes: list[Node] = field(default_factory=list)
    address: str = ""

    @property
    def env(self) -> dict[str, str]:
        """The environment of a driver (or a node) of this cluster: no RAY_* of the caller's."""
        env = plain_env()
        env.update(RAY_AUTH_TOKEN=self.token, RAY_USAGE_STATS_ENABLED="0")
        if self.address:
            env["RAY_ADDRESS"] = self.address
        return env

    def add_node(self, num_cpus: int = 1, attempts: int = 3) -> Node:
        """Start the head (first call) or a worker node with `num_cpus` CPUs; returns once it has joined.
        A start that fails is tried again with other ports (another process may take a port between
        its pick and Ray's bind: this machine is shared)."""
        name = "head" if not self.nodes else f"w{len(self.nodes)}"
        for attempt in range(attempts):
            node, port = self._start(name, num_cpus, attempt)
            deadline = time.time() + START_S
            while "Ray runtime started" not in node.log.read_text():
                if node.proc.poll() is not None or time.time() > deadline:
                    break
                time.sleep(0.2)
            else:
                self.nodes.append(node)
                if name == "head":
                    self.address = f"{_node_ip(node.log)}:{port}"
                return node
            kill(marked(node.mark))
            node.proc.kill()
            node.proc.wait(timeout=30)
        raise RuntimeError(f"ray start of {name} failed {attempts} times; the last said:\n"
                           f"{node.log.read_text()[-3000:]}")

    def _start(self, name: str, num_cpus: int, attempt: int) -> tuple[Node, int]:
        """One `ray start --block` of a node, in a temp folder of its own."""
        args = [RAY, "start", f"--num-cpus={num_cpus}", f"--temp-dir={self.root / name}", "--block",
                "--disable-usage-stats", "--object-store-memory=100000000",
                f"--dashboard-agent-listen-port={free_port()}"]
        port = free_port()
        if not self.nodes:
            args += ["--head", f"--port={port}", "--include-dashboard=false", f"--dashboard-port={free_port()}"]
        else:
            args += [f"--address={self.address}"]
        mark, log = f"{self.root}/{name}", self.root / f"{name}.{attempt}.log"
        with open(log, "w") as fh:
            proc = subprocess.Popen(args, stdout=fh, stderr=subprocess.STDOUT, env={**self.env, MARK: mark},
                                    cwd=self.root, start_new_session=True)
        return Node(name, mark, proc, log), port

    def strays(self) -> list[int]:
        """Processes of this cluster still alive (none after `stop`)."""
        return marked(str(self.root))

    def stop(self) -> None:
        """Kill every process of every node (those whose parent died first too) and remove the temp folder."""
        deadline = time.time() + 30  # a raylet may spawn a worker while it is killed; a killed process takes a moment
        while (left := self.strays()) and time.time() < deadline:
            kill(left)
            time.sleep(0.2)
        for node in self.nodes:
            if node.proc.poll() is None:
                node.proc.kill()
            node.proc.wait(timeout=30)
        shutil.rmtree(self.root, ignore_errors=True)

    def __enter__(self) -> "LocalCluster":
        return self

    def __exit__(self, *exc) -> None:
        self.stop()


def plain_env() -> dict[str, str]:
    """This process's environment without any RAY_* variable (a driver of no cluster)."""
    return {k: v for k, v in os.environ.items() if not k.startswith("RAY_")}


def drive(args: list, cwd: Path, env: dict[str, str], watch: Callable[[], None] = lambda: None,
          timeout: float = 900) -> subprocess.CompletedProcess:
    """Run `topobench ARGS` from `cwd` with `env` (a cluster's, to drive it), calling watch() every 0.1 s."""
    proc = subprocess.Popen([TOPOBENCH, *map(str, args)], cwd=cwd, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    deadline = time.time() + timeout
    while proc.poll() is None and time.time() < deadline:
        watch()
        time.sleep(0.1)
    if proc.poll() is None:
        proc.kill()
    out, err = proc.communicate()
    return subprocess.CompletedProcess(proc.args, proc.returncode, out, err)


def _node_ip(log: Path) -> str:
    """The IP the head registered under, from what `ray start` printed ('Local node IP: …')."""
    for line in log.read_text().splitlines():
        if "Local node IP:" in line:
            return line.rsplit(":", 1)[1].strip()
    return "127.0.0.1"
