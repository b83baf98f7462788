"""Score streams from any language: a per-keyframe file written by a separate process scores like the
same mapper run built-in, at every τ of the grid; its graph file gives topological consistency; the
report and inspect read the run like any other."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from topobench_sim.errors import InputError
from topobench_sim.io.results import load_predictions, read_results
from topobench_sim.io.split import read_split
from topobench_sim.io.streams import read_stream
from topobench_sim.scoring.streams import stream_decisions

from tests.conftest import topobench as run

FOREIGN = Path(__file__).parent / "data" / "foreign_gm.py"


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    from tests.conftest import EXAMPLE_SPLIT

    tmp = tmp_path_factory.mktemp("streams")
    model = read_split(EXAMPLE_SPLIT).params.model
    subprocess.run([sys.executable, FOREIGN, EXAMPLE_SPLIT, model, tmp / "foreign.csv", tmp / "graphs.csv"], check=True,
                   timeout=120)
    built = run("evaluate", EXAMPLE_SPLIT, "--mappers", "gm", "--model", "reference", "--out", tmp / "built", "--quiet")
    assert built.returncode == 0, built.stderr
    ext = run("evaluate", EXAMPLE_SPLIT, "--stream", tmp / "foreign.csv", "--graphs", tmp / "graphs.csv",
              "--score-range", "0,1", "--model", "reference", "--out", tmp / "ext", "--quiet")
    assert ext.returncode == 0, ext.stderr
    return tmp


def test_a_stream_from_another_process_scores_like_the_built_in_mapper_at_every_tau(runs):
    built, ext = load_predictions(runs / "built", "gm"), load_predictions(runs / "ext", "foreign")
    assert built.case_ids == ext.case_ids and np.array_equal(built.taus, ext.taus)
    assert np.array_equal(built.pred, ext.pred) and np.array_equal(built.per_frame, ext.per_frame)
    a, b = read_results(runs / "built").mappers["gm"], read_results(runs / "ext").mappers["foreign"]
    assert a["sweep"] == b["sweep"] and a["operating_points"] == b["operating_points"] and a["answered"] == b["answered"]
    assert b["consistency"]["bla_max"]["cases"] > 0  # the graph file gives its graphs


def test_report_and_inspect_read_an_external_mapper(runs, tmp_path):
    r = run("report", runs / "ext", "--out", tmp_path / "report")
    assert r.returncode == 0, r.stderr
    assert "failure strip" in r.stdout and (tmp_path / "report" / "index.html").is_file()
    r = run("inspect", runs / "ext", "--mapper", "foreign", "--failures", "--out", tmp_path / "f.rrd")
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "f.rrd").stat().st_size > 1000


def test_the_hold_rule_by_hand():
    node = np.array([[3, -1, 5, 5]])
    score = np.array([[0.9, -np.inf, 0.4, 0.7]])
    got = stream_decisions(node, score, np.array([0.3, 0.4, 0.5, 0.95]))
    # A score equal to τ is not accepted (0.4 at τ = 0.4), as greedy matching accepts only above τ.
    assert got[0].tolist() == [[3, 3, 5, 5], [3, 3, 3, 5], [3, 3, 3, 5], [-1, -1, -1, -1]]


def test_rounded_scores_follow_greedy_matching_s_own_rule():
    # Scores a program printed with two decimals tie with the grid's thresholds: the stream's decisions
    # are those of GM's accept-and-hold on the same proposals.
    from topobench_sim.mappers.base import hold_last

    rng = np.random.default_rng(0)
    node = rng.integers(0, 20, size=(5, 10))
    score = np.round(rng.random((5, 10)), 2)
    taus = np.round(np.linspace(0, 1, 101), 10)
    got = stream_decisions(node, score, taus)
    for c in range(5):
        assert np.array_equal(got[c], hold_last(score[c][None, :] > taus[:, None], node[c]))
    assert (score[:, :, None] == taus[None, None, :]).any()  # ties do occur


def test_stream_errors_name_the_line(example_split, tmp_path):
    cases = list(read_split(example_split).cases)
    p = tmp_path / "s.csv"
    p.write_text("case_id,frame,node,score\n" + f"{cases[0].id},0,99999,0.5\n")
    with pytest.raises(InputError, match="line 2: node 99999 is not −1 or a map index"):
        read_stream(p, cases)
    p.write_text("case_id,frame,node,score\n" + f"{cases[0].id},0,1,0.5\n")
    with pytest.raises(InputError, match=f"case {cases[0].id}: no row for test keyframe 1"):
        read_stream(p, cases)
    j = tmp_path / "s.jsonl"
    j.write_text('{"case_id": "x", "frame": 0, "node": 1, "score": 0.5}\n')
    with pytest.raises(InputError, match="line 1: case 'x' is not in the split"):
        read_stream(j, cases)
