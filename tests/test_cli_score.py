"""`topobench score` as a user runs it: the console script on real files, and its one-line errors."""

import json

import pytest

from topobench_sim.cli import main



from tests.conftest import topobench as run  # noqa: E402  (in-process: the CLI without process start-up)


def test_help_shows_an_example():
    out = run("score", "--help")
    assert out.returncode == 0 and "examples:" in out.stdout


def test_outcomes_without_thresholds_print_per_type_table(tmp_path):
    f = tmp_path / "o.csv"
    f.write_text("case_id,type,success\na,A+P,1\nb,A+P,0\nc,P.O.,1\nd,A.O.,1\n")
    out = run("score", str(f))
    assert out.returncode == 0, out.stderr
    assert "| A+P | 1 | 2 | 0.500 |" in out.stdout
    assert f"BLA = {((1.5 / 3) * (1.5 / 2) * (1.5 / 2)) ** (1 / 3):.3f}" in out.stdout


def test_json_schema(tmp_path, capsys):
    f = tmp_path / "o.csv"
    f.write_text("case_id,type,success\na,A+P,1\nc,P.O.,1\n")
    assert main(["score", str(f), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert set(doc) == {"types", "bla", "bla_reason", "headline", "sweep", "operating_points"}
    assert doc["types"]["A+P"] == {"k": 1, "n": 1, "rate": 1.0, "ci": [doc["types"]["A+P"]["ci"][0], 1.0]}
    assert doc["bla"] is None and "A.O." in doc["bla_reason"]
    assert doc["sweep"] == [] and doc["operating_points"] == {}


def test_sweep_prints_operating_points_and_json_has_all_three(example_split, capsys):
    assert main(["score", str(example_split / "outcomes.csv"), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert set(doc["operating_points"]) == {"ao@0.90", "ao@0.99", "bla_max"}
    op = doc["operating_points"]["ao@0.90"]
    assert set(op) == {"tau", "in_tolerance", "val", "test", "note"}
    assert set(op["test"]) == {"types", "bla", "bla_reason"}
    assert len(doc["sweep"]) == 101 and doc["sweep"][0]["tau"] == 0.0
    assert doc["headline"] == "test cases at bla_max"
    out = run("score", str(example_split / "outcomes.csv"))
    assert "## Operating points" in out.stdout and "## Per-threshold sweep" not in out.stdout and "sweep.csv" in out.stdout
    assert "| bla_max |" in out.stdout


def test_predictions_scored_against_the_split_equal_the_outcomes_file(example_split, capsys):
    assert main(["score", str(example_split / "outcomes.csv"), "--json"]) == 0
    from_outcomes = json.loads(capsys.readouterr().out)
    assert main(["score", str(example_split / "predictions.csv"), "--split", str(example_split), "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == from_outcomes


def test_out_writes_a_run_folder_refuses_overwrite_and_is_reproducible(example_split, tmp_path):
    args = ["score", str(example_split / "predictions.csv"), "--split", str(example_split)]
    first = tmp_path / "run1"
    assert run(*args, "--out", str(first)).returncode == 0
    assert sorted(p.name for p in first.iterdir()) == ["results.json", "run.json", "sweep.csv", "table.md"]
    again = run(*args, "--out", str(first))
    assert again.returncode == 2 and "already exists" in again.stderr
    second = tmp_path / "run2"
    assert run(*args, "--out", str(second)).returncode == 0
    for name in ("results.json", "sweep.csv", "table.md"):
        assert (first / name).read_bytes() == (second / name).read_bytes()
    assert run(*args, "--out", str(first), "--force").returncode == 0
    header = (first / "sweep.csv").read_text().splitlines()[0]
    assert header == "mapper,tau,role,A+P,P.O.,A.O.,bla"


BAD = {
    "missing column": ("case_id,type\na,A+P\n", "missing column 'success'"),
    "unknown type": ("case_id,type,success\na,AP,1\n", "line 2, column 'type': unknown type 'AP'"),
    "success not 0/1": ("case_id,type,success\na,A+P,yes\n", "line 2, column 'success': 'yes' is not 0 or 1"),
    "tau missing for a case": ("case_id,type,success,role,tau\na,A+P,1,val,0.1\na,A+P,1,val,0.2\nb,A.O.,0,test,0.1\n",
                               "case 'b' has no row for tau=0.2"),
    "empty file": ("", "empty file"),
    "header only": ("case_id,type,success\n", "no data rows"),
    "role without tau": ("case_id,type,success,role\na,A+P,1,val\n", "column 'role' without 'tau'"),
    "unknown role": ("case_id,type,success,role,tau\na,A+P,1,train,0.1\n", "unknown role 'train'"),
    "bad tau": ("case_id,type,success,role,tau\na,A+P,1,val,high\n", "column 'tau': not a number"),
    "duplicate row": ("case_id,type,success\na,A+P,1\na,A+P,0\n", "second row for case 'a'"),
    "type changes": ("case_id,type,success,role,tau\na,A+P,1,val,0.1\na,P.O.,1,val,0.2\n", "changes its type"),
    "unknown column": ("case_id,type,success,mapper\na,A+P,1,gm\n", "unknown column 'mapper'"),
    "ragged row": ("case_id,type,success\na,A+P\n", "line 2: 2 values for 3 columns"),
}


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_outcomes_exit_2_with_one_line_naming_the_file(tmp_path, name):
    text, expected = BAD[name]
    f = tmp_path / "outcomes.csv"
    f.write_text(text)
    out = run("score", str(f))
    assert out.returncode == 2
    assert out.stdout == ""
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1, out.stderr
    assert lines[0].startswith(f"topobench: error: {f}: ")
    assert expected in lines[0]


def test_missing_file_exits_2(tmp_path):
    out = run("score", str(tmp_path / "nope.csv"))
    assert out.returncode == 2 and "file not found" in out.stderr


@pytest.mark.parametrize("text,expected", [
    ("case_id,tau,prediction\nghost,0.1,3\n", "'ghost' is not a case"),
    ("case_id,tau,prediction\nrevisit-14-loop,0.1,9999\n", "is not -1 or a map index below 64"),
    ("case_id,tau,prediction\nrevisit-14-loop,0.1,3\n", "has no predictions"),
])
def test_bad_predictions_exit_2(example_split, tmp_path, text, expected):
    f = tmp_path / "pred.csv"
    f.write_text(text)
    out = run("score", str(f), "--split", str(example_split))
    assert out.returncode == 2 and len(out.stderr.strip().splitlines()) == 1
    assert expected in out.stderr


def test_failed_score_writes_nothing(tmp_path):
    f = tmp_path / "o.csv"
    f.write_text("case_id,type,success\na,XX,1\n")
    assert run("score", str(f), "--out", str(tmp_path / "run")).returncode == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["o.csv"]
