"""Manifests and pins: a split verifies against its own manifest and against the pinned (per-traversal)
form, a changed, missing or extra traversal is named, and a pin's row sketches estimate cosines; pins of
schema 2 (no factors, as the shipped one) are still read and compared on what they hold."""

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from topobench_sim.io.manifest import (SKETCH_DIM, manifest, model_family, model_key, normal_path, one_minus_cos,
                                       pinned_form, read_pin, sketch, verify)

from tests.conftest import as_schema_2
from tests.conftest import topobench as run  # in-process: the CLI without process start-up

EXAMPLE = Path(__file__).resolve().parents[1] / "data" / "example-split"


def _split(tmp_path: Path) -> Path:
    split = tmp_path / "split"
    shutil.copytree(EXAMPLE, split)
    (split / "manifest.json").write_text(json.dumps(manifest(split)))
    return split


def test_verify_names_what_changed(tmp_path):
    split = _split(tmp_path)
    pin = tmp_path / "pinned.json"
    pin.write_text(json.dumps(pinned_form(manifest(split))))
    assert verify(split) == [] and verify(split, pin) == []
    image = next((split / "traversals" / "corridor-map" / "images").iterdir())
    data = bytearray(image.read_bytes())
    data[-20] ^= 1
    image.write_bytes(bytes(data))
    shutil.rmtree(split / "traversals" / "corridor-side")
    (split / "notes.txt").write_text("x")
    expected = ["differs: traversals/corridor-map", "missing: traversals/corridor-side", "extra:   notes.txt"]
    assert verify(split, pin) == expected
    assert verify(split) == expected  # the split's own full manifest says the same


def test_cli_pin_then_verify(tmp_path):
    split = _split(tmp_path)
    pin = tmp_path / "pinned.json"
    r = run("verify", str(split), "--pin", str(pin))
    assert r.returncode == 0 and "pinned" in r.stdout and pin.with_suffix(".npz").is_file()
    doc = json.loads(pin.read_text())
    assert doc["schema_version"] == 3 and "traversals/corridor-map" in doc["groups"] and "cases.jsonl" in doc["groups"]
    assert len(doc["cases"]) == 26 and all(p.startswith("descriptors/") for p in doc["descriptors"])
    r = run("verify", str(split), "--against", str(pin))
    assert r.returncode == 0 and "identical to" in r.stdout
    # A blank line at the end changes the bytes of cases.jsonl, not a case: the same benchmark.
    (split / "cases.jsonl").write_text((split / "cases.jsonl").read_text() + "\n")
    r = run("verify", str(split), "--against", str(pin))
    assert r.returncode == 0 and "equivalent to" in r.stdout, r.stdout
    r = run("verify", str(split), "--pin", str(pin))
    assert r.returncode == 2 and r.stderr.count("\n") == 1


def test_a_schema_1_pin_compares_bytes_only_and_says_so(tmp_path):
    split = _split(tmp_path)
    old = tmp_path / "old.json"
    old.write_text(json.dumps(pinned_form(manifest(split))))
    (split / "cases.jsonl").write_text((split / "cases.jsonl").read_text() + "\n")
    r = run("verify", str(split), "--against", str(old))
    assert r.returncode == 1
    assert "differs: cases.jsonl" in r.stdout and "holds only sha256s (schema 1), so only bytes are compared" in r.stdout


def test_a_pin_without_its_sketches_is_one_line(tmp_path):
    split = _split(tmp_path)
    pin = tmp_path / "pinned.json"
    assert run("verify", str(split), "--pin", str(pin)).returncode == 0
    pin.with_suffix(".npz").unlink()
    r = run("verify", str(split), "--against", str(pin))
    assert r.returncode == 2 and "the pin's row sketches are missing" in r.stderr and r.stderr.count("\n") == 1


def test_model_key_drops_only_the_whitening_digest():
    assert model_key("effnet-lite0-gem-57934424+pw64-aea510d7") == "effnet-lite0-gem-57934424+pw64"
    assert model_key("seqslam+lw16-0123abcd") == "seqslam+lw16"
    assert model_key("effnet-lite0-gem-57934424") == "effnet-lite0-gem-57934424"  # no whitening: as it is
    assert normal_path("training/descriptors/m+pw8-0123abcd/t.npy") == "training/descriptors/m+pw8/t.npy"
    assert normal_path("traversals/x+pw8-0123abcd/frames.csv") == "traversals/x+pw8-0123abcd/frames.csv"


def test_a_model_family_keeps_a_vocabularys_k_but_not_a_whitenings_size():
    # A whitening to fewer dimensions (few frames) is the same scale; a vocabulary of another k is not.
    assert model_family("effnet-lite0-gem-57934424+pw64-aea510d7") == "effnet-lite0-gem-57934424+pw"
    assert model_family("effnet-lite0-gem-57934424+pw32-0123abcd") == "effnet-lite0-gem-57934424+pw"
    vlad16 = model_family("dinov2s-b6-vlad-140x182-198644e3+vlad16-97fe242b")
    assert vlad16 == model_family("dinov2s-b6-vlad-140x182-198644e3+vlad16-a367fbda") == "dinov2s-b6-vlad-140x182-198644e3+vlad16"
    assert vlad16 != model_family("dinov2s-b6-vlad-140x182-198644e3+vlad32-a367fbda")
    assert model_family("seqslam") == "seqslam"


@pytest.mark.parametrize("dim", [16, 64, 1280])
def test_the_sketch_estimates_one_minus_cos_of_every_row(dim):
    # Against the exact cosine of each perturbed row (brute force): unbiased over many rows, and within
    # the spread of a chi-square with SKETCH_DIM degrees of freedom row by row.
    rng = np.random.default_rng(dim)
    a = rng.standard_normal((2000, dim))
    a /= np.linalg.norm(a, axis=1, keepdims=True)
    for scale in (1e-6, 1e-3):
        b = a + scale * rng.standard_normal(a.shape) / np.sqrt(dim)
        b /= np.linalg.norm(b, axis=1, keepdims=True)
        exact = 1.0 - np.sum(a * b, axis=1)
        est = one_minus_cos(b, sketch(a))
        assert np.mean(est) == pytest.approx(np.mean(exact), rel=0.1)
        ratio = est / exact
        assert np.quantile(ratio, 0.99) < 4.0 and np.quantile(ratio, 0.01) > 0.02
    assert sketch(a).shape == (2000, SKETCH_DIM)
    assert np.max(one_minus_cos(a.astype(np.float32), sketch(a).astype(np.float32))) < 1e-12  # the same rows


def test_a_damaged_pin_is_one_line(tmp_path):
    split = _split(tmp_path)
    pin = tmp_path / "pinned.json"
    assert run("verify", str(split), "--pin", str(pin)).returncode == 0
    doc = json.loads(pin.read_text())
    first = next(iter(doc["cases"]))
    del doc["cases"][first]["ratio"]
    pin.write_text(json.dumps(doc))
    r = run("verify", str(split), "--against", str(pin))
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and f"entry '{first}' is not a record of" in r.stderr
    assert run("verify", str(split), "--pin", str(pin), "--force").returncode == 0
    np.savez(pin.with_suffix(".npz"), other=np.zeros((1, SKETCH_DIM)))  # sketches of another pin
    r = run("verify", str(split), "--against", str(pin))
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "the .npz and .json belong together" in r.stderr


def _as_schema_2_pin(pin: Path) -> None:
    """A pin (of a schema-2 split) as schema 2 wrote it: case records without factors."""
    doc = json.loads(pin.read_text())
    doc["schema_version"] = 2
    for record in doc["cases"].values():
        del record["factors"]
    pin.write_text(json.dumps(doc))


def test_a_schema_3_split_against_a_schema_2_pin_is_equivalent_and_says_the_factors_are_not_compared(tmp_path):
    # The shipped benchmark's pin is of schema 2 until it is re-pinned: a regeneration that only gained
    # the factors is still the same benchmark, compared on everything the pin holds.
    split = _split(tmp_path)
    pin = tmp_path / "pinned.json"
    old = as_schema_2(split, tmp_path / "old")  # the split as schema 2 wrote it, pinned as schema 2 pinned it
    assert run("verify", str(old), "--pin", str(pin)).returncode == 0
    assert all(r["factors"] is None for r in json.loads(pin.read_text())["cases"].values())
    _as_schema_2_pin(pin)
    r = run("verify", str(split), "--against", str(pin))
    assert r.returncode == 0 and "equivalent to" in r.stdout, r.stdout
    assert "note: the pin is of a split of schema 2, which stores no difficulty factors" in r.stdout
    assert "26 cases the same (types, roles, variants, frames, ground truth);" in r.stdout
    assert "26 cases with their difficulty factors re-checked against DESIGN §3" in r.stdout
    # A case typed otherwise is still different.
    cases = [json.loads(x) for x in (split / "cases.jsonl").read_text().splitlines()]
    cases[0]["role"] = "val"
    (split / "cases.jsonl").write_text("".join(json.dumps(c) + "\n" for c in cases))
    r = run("verify", str(split), "--against", str(pin))
    assert r.returncode == 1 and f"different: {cases[0]['id']} role test → val" in r.stdout


def test_a_schema_2_split_against_a_schema_3_pin_is_different_in_one_line(tmp_path):
    split = _split(tmp_path)
    pin = tmp_path / "pinned.json"
    assert run("verify", str(split), "--pin", str(pin)).returncode == 0
    old = as_schema_2(split, tmp_path / "old")
    r = run("verify", str(old), "--against", str(pin))
    assert r.returncode == 1
    assert "different: split.json: schema_version 3 → 2 (the split stores no difficulty factors)" in r.stdout
    assert f"{old}: different from {pin}: 1 difference" in r.stdout
    assert "(schema 2: no difficulty factors stored) re-checked" in r.stdout


def test_a_changed_factor_is_named_against_the_pin(tmp_path):
    split = _split(tmp_path)
    pin = tmp_path / "pinned.json"
    assert run("verify", str(split), "--pin", str(pin)).returncode == 0
    cases = [json.loads(x) for x in (split / "cases.jsonl").read_text().splitlines()]
    cases[0]["factors"]["aliased_extent"] += 1
    cases[1]["factors"]["viewpoint_gap"]["lateral_m"] = 0.25
    (split / "cases.jsonl").write_text("".join(json.dumps(c) + "\n" for c in cases))
    r = run("verify", str(split), "--against", str(pin))
    assert r.returncode == 1
    assert f"different: {cases[0]['id']} aliased_extent 4 → 5" in r.stdout
    assert f"different: {cases[1]['id']} viewpoint_gap.lateral_m 0.0 → 0.25" in r.stdout


def test_the_shipped_pin_is_read_and_a_schema_2_pin_too(tmp_path):
    import json
    import shutil

    shipped = Path(__file__).resolve().parents[2] / "generators" / "topobench-sim.manifest.json"
    pin = read_pin(shipped)
    assert pin.version == 3 and pin.equivalence is not None and len(pin.equivalence["cases"]) == 629
    assert all(r["factors"] is not None for r in pin.equivalence["cases"].values())
    # The same pin as schema 2 wrote it (before the difficulty factors): read, with no factors.
    doc = json.loads(shipped.read_text())
    doc["schema_version"] = 2
    for r in doc["cases"].values():
        del r["factors"]
    old = tmp_path / "old.manifest.json"
    old.write_text(json.dumps(doc))
    shutil.copyfile(shipped.with_suffix(".npz"), old.with_suffix(".npz"))
    pin = read_pin(old)
    assert pin.version == 2 and len(pin.equivalence["cases"]) == 629
    assert all("factors" not in r for r in pin.equivalence["cases"].values())
