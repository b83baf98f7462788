"""Run folders: results.json round-trips and refuses unknown schema versions."""

import json

import pytest

from topobench_sim.errors import InputError
from topobench_sim.io.results import read_results
from topobench_sim.score_files import score_file, write_score_run


def test_results_round_trip(example_split, tmp_path):
    src = example_split / "outcomes.csv"
    run = write_score_run(score_file(src), src, tmp_path / "run")
    res = read_results(run)
    assert list(res.mappers) == ["outcomes"]
    assert res.mappers["outcomes"]["operating_points"]["bla_max"]["tau"] == score_file(src).operating_points["bla_max"].tau
    assert res.provenance["inputs"][str(src)].startswith("sha256:")
    assert "wall_s" not in json.dumps(res.to_json())  # varying facts live in run.json
    assert "wall_s" in json.loads((run / "run.json").read_text())


def test_results_with_newer_schema_is_refused(example_split, tmp_path):
    src = example_split / "outcomes.csv"
    run = write_score_run(score_file(src), src, tmp_path / "run")
    doc = json.loads((run / "results.json").read_text())
    doc["schema_version"] = 2
    (run / "results.json").write_text(json.dumps(doc))
    with pytest.raises(InputError, match="results.json: field 'schema_version': schema version 2"):
        read_results(run)
