"""Split folders: the shipped example loads, round-trips, and bad cases fail with one line."""

import json
import shutil
from pathlib import Path

import pytest

from topobench_sim.errors import InputError
from topobench_sim.io.split import read_split, write_split_files


def test_example_split_loads(example_split):
    split = read_split(example_split)
    assert split.params.measure.L == 10 and split.params.d == 3.0 and split.params.measure.halo == 3.0
    assert {c.type for c in split.cases} == {"A+P", "P.O.", "A.O."}
    assert {c.variant for c in split.cases} == {"loop", "kidnapped"}
    assert {c.role for c in split.cases} == {"val", "test"}


def test_round_trip_is_byte_identical(example_split, tmp_path):
    split = read_split(example_split)
    out = tmp_path / "copy"
    shutil.copytree(example_split / "traversals", out / "traversals")
    write_split_files(split, out)
    for name in ("split.json", "cases.jsonl"):
        assert (out / name).read_bytes() == (example_split / name).read_bytes()
    assert read_split(out) == split


def _copy_with_case_edit(example_split: Path, tmp_path: Path, edit) -> Path:
    out = tmp_path / "split"
    shutil.copytree(example_split, out)
    lines = (out / "cases.jsonl").read_text().splitlines()
    case = json.loads(lines[0])
    edit(case)
    lines[0] = json.dumps(case)
    (out / "cases.jsonl").write_text("\n".join(lines) + "\n")
    return out


@pytest.mark.parametrize("edit,expected", [
    (lambda c: c.update(type="AP"), "field 'type': unknown value 'AP'"),
    (lambda c: c.update(typo=1), "field 'typo': unknown field"),
    (lambda c: c.update(variant="kidnapped"), "a kidnapped case has no intermediate keyframes"),
    (lambda c: c["gt"].pop(), "lists for 10 test keyframes"),
    (lambda c: c.update(type="A.O."), "a novel (A.O.) case has a mapping keyframe in its ground truth"),
    (lambda c: c["test"]["frames"].__setitem__(0, 999), "row 999 is past the end of corridor-revisit"),
    (lambda c: c["route_to_gt"].pop(), "distances for 64 map indices"),
    (lambda c: c.update(distractor=500), "field 'distractor'"),
    (lambda c: c["map"].update(traversal="elsewhere"), "traversal 'elsewhere' is not in the split"),
])
def test_bad_case_names_file_line_and_field(example_split, tmp_path, edit, expected):
    out = _copy_with_case_edit(example_split, tmp_path, edit)
    with pytest.raises(InputError) as err:
        read_split(out)
    msg = str(err.value)
    assert msg.startswith(str(out / "cases.jsonl") + ": line 1")
    assert expected in msg


def test_duplicate_case_id(example_split, tmp_path):
    out = tmp_path / "split"
    shutil.copytree(example_split, out)
    lines = (out / "cases.jsonl").read_text().splitlines()
    (out / "cases.jsonl").write_text("\n".join(lines + [lines[0]]) + "\n")
    with pytest.raises(InputError, match="duplicate case id"):
        read_split(out)


def test_unknown_split_parameter_is_an_error(example_split, tmp_path):
    out = tmp_path / "split"
    shutil.copytree(example_split, out)
    doc = json.loads((out / "split.json").read_text())
    doc["alhpa"] = 0.8
    (out / "split.json").write_text(json.dumps(doc))
    with pytest.raises(InputError, match="field 'alhpa': unknown field"):
        read_split(out)
