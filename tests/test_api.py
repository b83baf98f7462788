"""The Python API, as a notebook or a script uses it: the docs/examples script evaluates its own mapper
object and writes a run folder that `topobench report` and `topobench inspect` read."""

import subprocess
import sys
from pathlib import Path

import numpy as np

import topobench_sim as tb
from topobench_sim.io.results import read_results

from tests.conftest import EXAMPLE_SPLIT
from tests.conftest import topobench as run

EXAMPLE = Path(__file__).resolve().parents[1] / "docs" / "examples" / "my_mapper.py"


def test_the_example_script_evaluates_its_own_mapper_and_the_cli_reads_its_run(tmp_path):
    out = tmp_path / "my-run"
    r = subprocess.run([sys.executable, EXAMPLE, EXAMPLE_SPLIT, out], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert "two-frame-vote" in r.stdout and "BLA_max of two-frame-vote" in r.stdout
    res = read_results(out)
    assert set(res.mappers) == {"gm", "two-frame-vote"} and res.mappers["two-frame-vote"]["score_label"]
    rep = run("report", out, "--out", tmp_path / "report")
    assert rep.returncode == 0, rep.stderr
    assert "two-frame-vote" in (tmp_path / "report" / "table.md").read_text()
    ins = run("inspect", out, "--mapper", "two-frame-vote", "--failures", "--out", tmp_path / "f.rrd")
    assert ins.returncode == 0, ins.stderr
    assert (tmp_path / "f.rrd").stat().st_size > 1000


def test_load_evaluate_and_score_in_process(tmp_path):
    split = tb.load_split(EXAMPLE_SPLIT)
    assert len(split.cases) > 10 and split.params.measure.L == 10
    result = tb.evaluate(EXAMPLE_SPLIT, {"gm": {}, "sm-med": {"h": 4}}, model="reference")
    assert set(result.mappers) == {"gm", "sm-med"} and result.mappers["sm-med"].params == {"h": 4}
    assert "| gm |" in result.table()
    assert [p.suffix for p in result.curves(tmp_path / "c.png", ("png", "svg"))] == [".png", ".svg"]
    saved = result.save(tmp_path / "run")
    assert read_results(saved).mappers["gm"] == result.results.mappers["gm"]
    summary = tb.score(EXAMPLE_SPLIT / "predictions.csv", EXAMPLE_SPLIT)
    assert summary.operating_points["bla_max"].tau is not None
    # The shipped suite by name, narrowed to one of its mappers.
    only = tb.evaluate(EXAMPLE_SPLIT, ["pbu"], suite="topobench", model="reference")
    assert list(only.mappers) == ["pbu"] and only.mappers["pbu"].params["s_new"] == 0.22
    assert np.array_equal(only.predictions["pbu"].taus, np.round(np.linspace(0, 1, 101), 10))
