"""`topobench verify --against` in three levels, on the tiny generated split: identical as generated;
equivalent when the stored descriptors move in their last bits (and the vocabulary's digest with them);
different when a case's type, role or scores, a traversal or a descriptor file changes — each named."""

import json
import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from topobench_sim.io.atomic import write_json_atomic
from topobench_sim.io.descriptors import read_descriptors, write_descriptors
from topobench_sim.vpr.vlad import load_vocabulary

from tests.conftest import topobench as run  # in-process: the CLI without process start-up


@pytest.fixture
def pinned(tiny_split, tmp_path) -> tuple[Path, Path]:
    """A copy of the tiny split and its pin."""
    split, pin = tmp_path / "split", tmp_path / "tiny.manifest.json"
    shutil.copytree(tiny_split, split)
    r = run("verify", split, "--pin", pin)
    assert r.returncode == 0, r.stderr
    return split, pin


def _cases(split: Path) -> list[dict]:
    return [json.loads(line) for line in (split / "cases.jsonl").read_text().splitlines()]


def _write_cases(split: Path, cases: list[dict]) -> None:
    (split / "cases.jsonl").write_text("".join(json.dumps(c) + "\n" for c in cases))


def _perturb_descriptors(split: Path, relative: float) -> int:
    """Scale every component of every stored descriptor row by 1 ± `relative` (rows L2-normalised again);
    returns the number of files changed."""
    rng = np.random.default_rng(0)
    files = sorted(split.glob("descriptors/*/*.npy")) + sorted(split.glob("training/descriptors/*/*.npy"))
    for f in files:
        rows = np.load(f) * (1 + relative * rng.choice([-1.0, 1.0], np.load(f).shape))
        np.save(f, (rows / np.linalg.norm(rows, axis=1, keepdims=True)).astype(np.float32))
    return len(files)


def test_as_generated_the_split_is_identical_to_its_pin(pinned):
    split, pin = pinned
    r = run("verify", split, "--against", pin)
    assert r.returncode == 0 and f"{split}: identical to {pin}" in r.stdout, r.stdout


def test_descriptors_moved_by_1e_6_are_equivalent_and_a_flipped_type_is_different(pinned):
    # The acceptance: numeric drift is the same benchmark (exit 0), a case typed otherwise is not (exit 1).
    split, pin = pinned
    assert _perturb_descriptors(split, 1e-6) > 0
    r = run("verify", split, "--against", pin)
    assert r.returncode == 0, r.stdout
    assert f"{split}: equivalent to {pin}: traversals identical, 8 cases the same" in r.stdout
    assert "no violations" in r.stdout  # the DESIGN §3 re-check holds on the moved descriptors too

    cases = _cases(split)
    flipped = next(c for c in cases if c["type"] == "A+P")
    flipped["type"] = "P.O."
    _write_cases(split, cases)
    r = run("verify", split, "--against", pin)
    assert r.returncode == 1
    assert f"different: {flipped['id']} type A+P → P.O." in r.stdout
    assert f"{split}: different from {pin}: 1 difference" in r.stdout


def test_a_vocabulary_with_other_last_bits_is_equivalent(pinned):
    # Another host's vocabulary differs in the last bits of its centres, so the typing model's id (which
    # hashes it) and the descriptor folder's name differ too: the model is paired with the pinned one by name.
    split, pin = pinned
    doc = json.loads((split / "split.json").read_text())
    old_id = doc["model"]
    base_id = old_id.split("+")[0]
    path = split / "vocabulary" / f"{base_id}.npz"
    v = load_vocabulary(path)
    rng = np.random.default_rng(1)
    moved = replace(v, centres=(v.centres * (1 + 1e-7 * rng.choice([-1.0, 1.0], v.centres.shape))).astype(np.float32))
    new_id = f"{base_id}+{moved.tag}-{moved.digest}"
    assert new_id != old_id
    moved.save(path)
    for index in sorted((split / "descriptors" / old_id).glob("*.index.json")):
        name = index.name[: -len(".index.json")]
        rows, hashes = read_descriptors(split, old_id, name)
        write_descriptors(split, new_id, name, rows, hashes)  # rows within the tolerance: the same here
    shutil.rmtree(split / "descriptors" / old_id)
    write_json_atomic(split / "split.json", {**doc, "model": new_id})
    r = run("verify", split, "--against", pin)
    assert r.returncode == 0 and "equivalent to" in r.stdout, r.stdout


def test_a_traversal_with_other_bytes_is_different(pinned):
    split, pin = pinned
    name = _cases(split)[0]["test"]["traversal"]
    image = sorted((split / "traversals" / name / "images").iterdir())[3]
    data = bytearray(image.read_bytes())
    data[-20] ^= 1
    image.write_bytes(bytes(data))
    r = run("verify", split, "--against", pin)
    assert r.returncode == 1 and f"different: traversals/{name} (its bytes differ)" in r.stdout, r.stdout


def test_descriptors_beyond_the_tolerance_are_different(pinned):
    split, pin = pinned
    _perturb_descriptors(split, 1e-2)
    r = run("verify", split, "--against", pin)
    assert r.returncode == 1
    lines = [x for x in r.stdout.splitlines() if x.startswith("different: descriptors/")]
    assert lines and all("rows beyond the tolerance" in x and "to its pinned row, tolerance 1e-09" in x for x in lines)


def test_scores_roles_and_missing_cases_are_named(pinned):
    split, pin = pinned
    cases = _cases(split)
    a, b, gone = cases[0], cases[1], cases[-1]
    key = "ratio" if a["ratio"] is not None else "s_minus"
    a[key] = round(a[key] + 1e-3, 9)
    b["role"] = "test" if b["role"] == "val" else "val"
    _write_cases(split, cases[:-1])
    r = run("verify", split, "--against", pin)
    assert r.returncode == 1
    assert f"different: {a['id']} {key} " in r.stdout and "(|Δ| 1.0e-03 > 1e-05)" in r.stdout
    assert f"different: {b['id']} role {'val' if b['role'] == 'test' else 'test'} → {b['role']}" in r.stdout
    assert f"different: {gone['id']} missing (pinned {gone['type']})" in r.stdout
