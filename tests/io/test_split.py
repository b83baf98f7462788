"""Split folders: the shipped example loads, round-trips, and bad cases fail with one line; schema 3 cases carry\ntheir difficulty factors, schema 2 files (none) are still read and written back as they were."""

import json
import shutil
from dataclasses import replace
from pathlib import Path

import pytest

from topobench_sim.errors import InputError
from topobench_sim.io.split import read_split, write_split_files
from topobench_sim.records import ViewpointGap

from tests.conftest import as_schema_2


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


def test_every_case_of_the_example_split_has_its_factors(example_split):
    split = read_split(example_split)
    assert split.params.schema_version == 3
    by_id = {c.id: c.factors for c in split.cases}
    assert all(f is not None and f.condition_pair == ("day", "dusk") for f in by_id.values())
    # The twins of map keyframes 10–19 at 40–49: the window ending at revisit row 19 stays A+P back to
    # the shortest full window (L − L_a + 1 = 9); a P.O. case's extent is 0; A.O. cases have no viewpoint gap.
    assert by_id["revisit-19-loop"].aliased_extent == 9 and by_id["revisit-23-loop"].aliased_extent == 0
    assert by_id["side-24-loop"].viewpoint_gap is None and by_id["side-24-loop"].aliased_extent == 6
    assert by_id["revisit-14-loop"].viewpoint_gap == ViewpointGap(0.0, 0.0) and by_id["revisit-14-loop"].spacing_ratio == 1.0


def test_a_schema_2_split_reads_without_factors_and_round_trips(example_split, tmp_path):
    old = as_schema_2(example_split, tmp_path / "old")
    split = read_split(old)
    assert split.params.schema_version == 2 and all(c.factors is None for c in split.cases)
    assert [replace(c, factors=None) for c in read_split(example_split).cases] == list(split.cases)
    out = tmp_path / "copy"
    shutil.copytree(old / "traversals", out / "traversals")
    write_split_files(split, out)  # written back as it was read: schema 2, no factors
    for name in ("split.json", "cases.jsonl"):
        assert (out / name).read_bytes() == (old / name).read_bytes()
    with pytest.raises(ValueError, match="lacks factors in a split of schema 3"):
        write_split_files(replace(split, params=replace(split.params, schema_version=3)), out)


def test_factors_must_match_the_schema(example_split, tmp_path):
    old = as_schema_2(example_split, tmp_path / "old")
    lines = (old / "cases.jsonl").read_text().splitlines()
    with_factors = json.loads((example_split / "cases.jsonl").read_text().splitlines()[0])
    (old / "cases.jsonl").write_text("\n".join([json.dumps(with_factors)] + lines[1:]) + "\n")
    with pytest.raises(InputError, match="line 1, field 'factors': unknown field"):
        read_split(old)
    doc = json.loads((example_split / "split.json").read_text())
    (old / "split.json").write_text(json.dumps({**doc, "schema_version": 3}))
    lines[0] = json.dumps(with_factors)
    (old / "cases.jsonl").write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError, match="line 2, field 'factors': missing in a split of schema 3"):
        read_split(old)
    (old / "split.json").write_text(json.dumps({**doc, "schema_version": 4}))
    with pytest.raises(InputError, match="schema version 4 is not supported.*reads versions 2, 3"):
        read_split(old)


@pytest.mark.parametrize("edit,expected", [
    (lambda f: f.update(aliased_extent=-1), "field 'aliased_extent': must be at least 0"),
    (lambda f: f.update(condition_pair=["day"]), "expected [map condition, test condition]"),
    (lambda f: f["viewpoint_gap"].update(yaw_deg=200.0), "field 'yaw_deg': must be at most 180.0"),
    (lambda f: f.update(spacing="x"), "field 'spacing': unknown field"),
    (lambda f: f.update(spacing_ratio="1"), "field 'spacing_ratio': expected a finite number"),
])
def test_bad_factors_name_the_field(example_split, tmp_path, edit, expected):
    out = _copy_with_case_edit(example_split, tmp_path, lambda c: edit(c["factors"]))
    with pytest.raises(InputError, match="line 1, field 'factors'") as err:
        read_split(out)
    assert expected in str(err.value)


def test_a_case_that_cannot_be_written_leaves_no_split_file(example_split, tmp_path):
    # split.json marks a finished split (generate resumes a folder without it): a case that cannot be
    # stored (here a route distance that is not a number) must fail before either file is written.
    split = read_split(example_split)
    revisit = next(i for i, c in enumerate(split.cases) if c.route_to_gt)
    bad = replace(split.cases[revisit], route_to_gt=(float("inf"),) + tuple(split.cases[revisit].route_to_gt[1:]))
    cases = split.cases[:revisit] + (bad,) + split.cases[revisit + 1:]
    out = tmp_path / "split"
    out.mkdir()
    with pytest.raises(ValueError):
        write_split_files(replace(split, cases=cases), out)
    assert list(out.iterdir()) == []
