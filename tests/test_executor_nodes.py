"""`--executor ray` on a real Ray cluster of two node processes on this machine (tests/ray_cluster.py),
each node with one CPU of its own: the split is byte-identical to one generated in one process, the
tasks run on both nodes, an evaluation on it gives the bytes of one process, a worker node killed
mid-render changes no byte (its task runs again on the head), and a cluster that is gone ends the run
with one line. In file order the four tests share one cluster (the third kills its worker node, the
fourth what is left); run alone or in another order, each starts what it needs."""

from __future__ import annotations

import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from topobench_sim.io.manifest import manifest

from tests.conftest import EXAMPLE_SPLIT, cut_to_one_round, one_of_each_type, topobench, write_tiny_recipe
from tests.ray_cluster import LocalCluster, Node, drive, title

pytestmark = pytest.mark.slow
pytest.importorskip("ray", reason="the ray extra: pip install 'topobench-sim[ray]'")


@pytest.fixture(scope="module")
def local_split(tmp_path_factory) -> tuple[Path, Path]:
    """(recipe, split): the one-round recipe generated in one process (`--jobs 1`), the reference bytes."""
    tmp = tmp_path_factory.mktemp("ray-nodes")
    recipe = cut_to_one_round(write_tiny_recipe(tmp / "recipe"))
    r = topobench("generate", recipe, "--out", tmp / "local", "--jobs", "1", "--quiet")
    assert r.returncode == 0 and one_of_each_type(tmp / "local"), r.stderr
    return recipe, tmp / "local"


@pytest.fixture(scope="module")
def clusters() -> Iterator[list[LocalCluster]]:
    """The clusters of this module's tests (one, when they run in order: each test takes what the one
    before left alive); every process of every node killed at the end, whatever happened."""
    made: list[LocalCluster] = []
    try:
        yield made
    finally:
        for c in made:
            c.stop()
        left = [p for c in made for p in c.strays()]
        assert not left, f"Ray processes left behind: {[(p, title(p)) for p in left]}"


def live(clusters: list[LocalCluster], nodes: int) -> tuple[LocalCluster, list[Node]]:
    """A cluster whose head lives with at least `nodes` live nodes of one CPU (worker nodes added as
    needed, a new cluster when the head is gone), and those nodes, head first."""
    alive = [n for n in clusters[-1].nodes if n.proc.poll() is None] if clusters else []
    if not alive or alive[0].name != "head":
        clusters.append(LocalCluster())
        alive = []
    while len(alive) < nodes:
        alive.append(clusters[-1].add_node(num_cpus=1))
    return clusters[-1], alive[:nodes]


def test_two_nodes_make_the_bytes_of_one_process(local_split, clusters, tmp_path):
    recipe, local = local_split
    cluster, nodes = live(clusters, 2)
    ran_on: set[str] = set()

    def watch() -> None:
        ran_on.update(n.name for n in nodes if n.running("run_unit"))

    # A relative --out from a folder of the driver's own: the workers resolve it as the driver does.
    r = drive(["generate", recipe, "--out", "split", "--executor", "ray", "--quiet"], tmp_path, cluster.env, watch)
    assert r.returncode == 0, r.stderr
    assert ran_on == {n.name for n in nodes}, ran_on  # the worker node rendered too
    assert manifest(tmp_path / "split") == manifest(local)  # sha256 of every file
    v = topobench("verify", tmp_path / "split", "--against", local / "manifest.json")
    assert v.returncode == 0 and "identical" in v.stdout, v.stdout + v.stderr


def test_evaluate_on_two_nodes_makes_the_bytes_of_one_process(clusters, tmp_path):
    # The example split's stand-in descriptors, the mappers on them ("reference"), RatSLAM among them.
    args = ["evaluate", EXAMPLE_SPLIT, "--mappers", "gm,sm-med,pbu,ratslam", "--model", "reference", "--quiet"]
    local = topobench(*args, "--out", tmp_path / "local", "--jobs", "1")
    assert local.returncode == 0, local.stderr
    cluster, _ = live(clusters, 2)
    r = drive([*args, "--out", tmp_path / "ray", "--executor", "ray"], tmp_path, cluster.env)
    assert r.returncode == 0, r.stderr
    for name in ("results.json", "sweep.csv", "table.md", "predictions/gm.npz", "predictions/ratslam.npz"):
        assert (tmp_path / "ray" / name).read_bytes() == (tmp_path / "local" / name).read_bytes(), name


def test_a_worker_node_killed_mid_render_changes_no_byte(local_split, clusters, tmp_path):
    recipe, local = local_split
    cluster, (head, worker) = live(clusters, 2)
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


def test_a_cluster_that_is_gone_ends_the_run_with_one_line(local_split, clusters, tmp_path):
    recipe, _ = local_split
    cluster, (head,) = live(clusters, 1)
    killed_at: list[float] = []

    def watch() -> None:
        if not killed_at and head.running("run_unit"):
            killed_at.append(time.time())
            for node in cluster.nodes[::-1]:  # every node, the head last
                if node.proc.poll() is None:
                    node.kill()

    # Ray ends a driver whose head is away for gcs_rpc_server_reconnect_timeout_s (60 s unless set); the
    # executor stops at half of it, which leaves Ray's disconnect (about 6 s here) time to finish.
    # 20 s here: the test waits 10 s.
    r = drive(["generate", recipe, "--out", tmp_path / "split", "--executor", "ray", "--quiet"], tmp_path,
              {**cluster.env, "RAY_gcs_rpc_server_reconnect_timeout_s": "20"}, watch)
    assert killed_at
    assert r.returncode == 2, r.stderr
    error = [line for line in r.stderr.splitlines() if line.startswith("topobench:")]
    assert error == [f"topobench: error: Ray cluster {cluster.address}: its head has not answered for 10 s "
                     "(start the cluster again and run the same command: generate resumes where it stopped)"]
    assert time.time() - killed_at[0] < 60  # Ray itself would have ended it at 20 s, with exit code 1
    assert not (tmp_path / "split" / "split.json").exists()
