"""`--executor ray` on a real Ray cluster of two node processes on this machine (tests/ray_cluster.py),
each node with one CPU of its own: the split is byte-identical to one generated in one process, the
tasks run on both nodes, a worker node killed mid-render changes no byte (its task runs again on
the head), and a head that is gone ends the run with one line."""

from __future__ import annotations

import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

from topobench_sim.io.manifest import manifest

from tests.conftest import topobench, write_tiny_recipe
from tests.ray_cluster import LocalCluster, drive

pytestmark = pytest.mark.slow
pytest.importorskip("ray", reason="the ray extra: pip install 'topobench-sim[ray]'")


def one_round_recipe(folder: Path) -> Path:
    """The tiny recipe cut to one round at 1 m spacing: three traversals (a training tour, a mapping
    and a test tour), two cases; the smallest real generation."""
    recipe = write_tiny_recipe(folder)
    recipe.write_text(recipe.read_text().replace("max_rounds: 4", "max_rounds: 1") + "spacing: 1.0\n")
    return recipe


@pytest.fixture(scope="module")
def local_split(tmp_path_factory) -> tuple[Path, Path]:
    """(recipe, split): the one-round recipe generated in one process (`--jobs 1`), the reference bytes."""
    tmp = tmp_path_factory.mktemp("ray-nodes")
    recipe = one_round_recipe(tmp / "recipe")
    r = topobench("generate", recipe, "--out", tmp / "local", "--jobs", "1", "--quiet")
    assert r.returncode == 0, r.stderr
    return recipe, tmp / "local"


@contextmanager
def started(nodes: int) -> Iterator[LocalCluster]:
    """A cluster of `nodes` node processes of one CPU each (the first the head); every process of every
    node killed afterwards, whatever happened."""
    c = LocalCluster()
    try:
        for _ in range(nodes):
            c.add_node(num_cpus=1)
        yield c
    finally:
        c.stop()
        assert not c.strays(), "Ray processes left behind"


@pytest.fixture
def cluster() -> Iterator[LocalCluster]:
    """A head and a worker node."""
    with started(2) as c:
        yield c


@pytest.fixture
def head() -> Iterator[LocalCluster]:
    """A head node alone."""
    with started(1) as c:
        yield c


def test_two_nodes_make_the_bytes_of_one_process(local_split, cluster, tmp_path):
    recipe, local = local_split
    ran_on: set[str] = set()

    def watch() -> None:
        ran_on.update(n.name for n in cluster.nodes if n.running("run_unit"))

    # A relative --out from a folder of the driver's own: the workers resolve it as the driver does.
    r = drive(["generate", recipe, "--out", "split", "--executor", "ray", "--quiet"], tmp_path, cluster.env, watch)
    assert r.returncode == 0, r.stderr
    assert ran_on == {"head", "w1"}, ran_on  # the worker node rendered too
    assert manifest(tmp_path / "split") == manifest(local)  # sha256 of every file
    v = topobench("verify", tmp_path / "split", "--against", local / "manifest.json")
    assert v.returncode == 0 and "identical" in v.stdout, v.stdout + v.stderr


def test_a_worker_node_killed_mid_render_changes_no_byte(local_split, cluster, tmp_path):
    recipe, local = local_split
    head, worker = cluster.nodes
    killed: list[int] = []

    def watch() -> None:
        if not killed and (victims := worker.rendering()):
            killed.extend(victims)
            worker.kill()  # its raylet and its workers at once, mid-render

    r = drive(["generate", recipe, "--out", tmp_path / "split", "--executor", "ray", "--quiet"], tmp_path,
              cluster.env, watch)
    assert killed, "the worker node never rendered"
    assert r.returncode == 0, r.stderr  # Ray ran the lost task again, on the head
    assert "will be retried" in r.stdout + r.stderr  # Ray says so as it happens
    assert not worker.processes()
    assert manifest(tmp_path / "split") == manifest(local)
    assert not list((tmp_path / "split").rglob(".*.tmp-*"))  # the half-written folder of the lost attempt is gone


def test_a_head_that_is_gone_ends_the_run_with_one_line(local_split, head, tmp_path):
    recipe, _ = local_split
    killed_at: list[float] = []

    def watch() -> None:
        if not killed_at and head.nodes[0].running("run_unit"):
            killed_at.append(time.time())
            head.nodes[0].kill()

    # Ray ends a driver whose head is away for gcs_rpc_server_reconnect_timeout_s (60 s unless set); the
    # executor stops at half of it, which leaves Ray's disconnect (about 6 s here) time to finish.
    r = drive(["generate", recipe, "--out", tmp_path / "split", "--executor", "ray", "--quiet"], tmp_path,
              {**head.env, "RAY_gcs_rpc_server_reconnect_timeout_s": "30"}, watch)
    assert killed_at
    assert r.returncode == 2, r.stderr
    error = [line for line in r.stderr.splitlines() if line.startswith("topobench:")]
    assert error == [f"topobench: error: Ray cluster {head.address}: its head has not answered for 15 s "
                     "(start the cluster again and run the same command: generate resumes where it stopped)"]
    assert time.time() - killed_at[0] < 30  # before Ray's own end of the process, with rc 1
    assert not (tmp_path / "split" / "split.json").exists()
