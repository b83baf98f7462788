"""`topobench evaluate` on the shipped example split, as a user runs it."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from topobench_sim.io.results import read_results
from topobench_sim.io.split import read_split
from topobench_sim.io.split_view import SplitData
from topobench_sim.mappers import default_taus, get_mapper

TOPOBENCH = str(Path(sys.executable).parent / "topobench")
EXAMPLE = Path(__file__).resolve().parent / "data" / "example-split"
N_CASES = len(read_split(EXAMPLE).cases)
# The example split's descriptors are numerical stand-ins, not a VPR model's: its mappers run on them
# ("reference"), which for a real split would be circular (DESIGN §3: typing model ≠ mapping model).
REF = ("--model", "reference")


from tests.conftest import topobench as run  # noqa: E402  (in-process: the CLI without process start-up)


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory, ):
    from tests.conftest import EXAMPLE_SPLIT

    out = tmp_path_factory.mktemp("eval") / "run"
    r = run("evaluate", str(EXAMPLE_SPLIT), "--mappers", "gm,sm-med,sm-all,pbu,ratslam", "--out", str(out), "--quiet", *REF)
    assert r.returncode == 0, r.stderr
    return out


def test_run_folder_has_every_artifact(run_dir):
    names = sorted(p.name for p in run_dir.iterdir())
    assert names == ["ambiguity.png", "curves.png", "predictions", "results.json", "run.json", "sweep.csv", "table.md", "table.tex"]
    res = read_results(run_dir)
    assert list(res.mappers) == ["gm", "sm-med", "sm-all", "pbu", "ratslam"]
    gm = res.mappers["gm"]
    assert set(gm["operating_points"]) == {"ao@0.90", "ao@0.99", "bla_max"}
    assert set(gm["by_split"]) == {"example-split"} and set(gm["by_env"]) == {"corridor-example"}
    assert set(gm["consistency"]["bla_max"]) == {"edge_precision", "edge_recall", "cases"}
    z = np.load(run_dir / "predictions" / "gm.npz")
    assert z["pred"].shape == (N_CASES, 101) and z["pred"].dtype.kind == "i" and len(z["case_ids"]) == N_CASES
    assert "\\toprule" in (run_dir / "table.tex").read_text()
    assert (run_dir / "curves.png").read_bytes()[:4] == b"\x89PNG"


@pytest.mark.slow
def test_worker_processes_give_the_same_bytes(run_dir, tmp_path):
    # (On a Ray cluster of two nodes: tests/test_executor_nodes.py.)
    out = tmp_path / "run"
    r = run("evaluate", str(EXAMPLE), "--mappers", "gm,sm-med,sm-all,pbu,ratslam",
            "--out", str(out), "--quiet", *REF, "--jobs", "2")
    assert r.returncode == 0, r.stderr
    for name in ["results.json", "sweep.csv", "table.md", "predictions/gm.npz", "predictions/ratslam.npz"]:
        assert (out / name).read_bytes() == (run_dir / name).read_bytes(), name


def test_gm_predictions_equal_the_shipped_greedy_predictions(run_dir, example_split):
    # The example split's predictions.csv was made by an independent GM loop (tests/data/make_example_split.py).
    z = np.load(run_dir / "predictions" / "gm.npz")
    rows = {}
    for line in (example_split / "predictions.csv").read_text().splitlines()[1:]:
        cid, tau, p = line.split(",")
        rows[(cid, round(float(tau), 6))] = int(p)
    for i, cid in enumerate(z["case_ids"]):
        for j, tau in enumerate(z["taus"]):
            assert z["pred"][i, j] == rows[(str(cid), round(float(tau), 6))]


def test_external_predictions_score_like_topobench_score(example_split, tmp_path):
    out = tmp_path / "ext"
    r = run("evaluate", str(example_split), "--predictions", str(example_split / "predictions.csv"), "--out", str(out),
            "--quiet")
    assert r.returncode == 0, r.stderr
    s = run("score", str(example_split / "predictions.csv"), "--split", str(example_split), "--json")
    want = json.loads(s.stdout)
    got = read_results(out).mappers["predictions"]
    assert got["operating_points"] == want["operating_points"] and got["sweep"] == want["sweep"]


def test_predictions_whose_tau_runs_the_wrong_way_are_refused_in_one_line(example_split, tmp_path):
    # The shipped predictions with the τ column reversed: an error-like score that was not negated.
    lines = (example_split / "predictions.csv").read_text().splitlines()
    rows = [ln.split(",") for ln in lines[1:]]
    taus = sorted({float(r[1]) for r in rows})
    flip = {t: f for t, f in zip(taus, reversed(taus))}
    body = [f"{r[0]},{flip[float(r[1])]:.10g},{r[2]}" for r in rows]
    bad = tmp_path / "reversed.csv"
    bad.write_text("\n".join([lines[0], *body]) + "\n")
    r = run("evaluate", str(example_split), "--predictions", str(bad), "--out", str(tmp_path / "run"), "--quiet")
    assert r.returncode == 2 and "Traceback" not in r.stderr, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and "reversed.csv" in r.stderr and "larger τ" in r.stderr
    assert not (tmp_path / "run").exists()


def test_orientation_problem_allows_a_wiggle_not_a_rise():
    from topobench_sim.evaluation import orientation_problem

    assert orientation_problem([1.0, 0.8, 0.5, 0.0]) is None
    assert orientation_problem([0.5, 0.52, 0.53, 0.1]) is None  # τ-dependent state: a few cases up and down
    assert orientation_problem([0.5, 0.6, 0.53]) is None
    assert "larger τ" in orientation_problem([0.1, 0.5, 0.9])


def test_one_pass_equals_per_tau_rerun_for_every_descriptor_mapper(example_split):
    data = SplitData(example_split)
    for name in ("gm", "sm-med", "sm-all", "pbu", "ratslam"):
        mapper = get_mapper(name)
        taus = default_taus(mapper, 21)
        for case in data.split.cases[::9]:
            view = data.view(case)
            full = mapper.run(view, taus).pred
            each = [get_mapper(name).run(view, np.array([t])).pred[0] for t in taus]
            assert full.tolist() == each, (name, case.id)


def test_unknown_mapper_and_existing_output(example_split, tmp_path):
    r = run("evaluate", str(example_split), "--mappers", "netvlad", "--out", str(tmp_path / "x"), *REF)
    assert r.returncode == 2 and "unknown mapper" in r.stderr
    (tmp_path / "y").mkdir()
    r = run("evaluate", str(example_split), "--mappers", "gm", "--out", str(tmp_path / "y"), *REF)
    assert r.returncode == 2 and "already exists" in r.stderr


def test_another_vpr_model_recomputes_the_similarities_without_writing_into_the_split(example_split, tmp_path):
    import os
    import shutil

    split = tmp_path / "split"
    shutil.copytree(example_split, split)
    before = sorted(p.relative_to(split).as_posix() for p in split.rglob("*"))
    out = tmp_path / "seq"
    env = {**os.environ, "TOPOBENCH_CACHE": str(tmp_path / "cache")}
    r = subprocess.run([TOPOBENCH, "evaluate", str(split), "--mappers", "gm", "--model", "seqslam", "--out", str(out),
                        "--quiet"], capture_output=True, text=True, timeout=600, env=env)
    assert r.returncode == 0, r.stderr
    assert sorted(p.relative_to(split).as_posix() for p in split.rglob("*")) == before  # the input is untouched
    assert list((tmp_path / "cache" / "splits").glob("*/descriptors/seqslam*"))  # the descriptors went to the cache
    res = read_results(out)
    assert res.params["model"] == "seqslam" and "+pw" in res.params["model_ids"][0]  # whitened on the map
    ref = np.load(out / "predictions" / "gm.npz")["pred"]
    assert ref.shape == (N_CASES, 101)
    # The thumbnails are colour swatches: their SeqSLAM similarities differ from the example's descriptors.
    shipped = np.array([[int(p) for p in line.split(",")[2:]] for line in
                        (example_split / "predictions.csv").read_text().splitlines()[1:]]).reshape(N_CASES, 101)
    assert not np.array_equal(ref, shipped)


def test_fabmap_on_a_split_without_training_traversals_uses_the_default_codebook(example_split, tmp_path):
    r = run("evaluate", str(example_split), "--mappers", "fabmap", "--out", str(tmp_path / "f"), "--quiet", *REF)
    assert r.returncode == 0, r.stderr
    doc = read_results(tmp_path / "f").mappers["fabmap"]
    assert doc["params"] == {} and len(doc["answered"]) == 101
