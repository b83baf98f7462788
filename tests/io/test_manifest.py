"""Manifests: a split verifies against its own manifest and against the pinned (per-traversal)
form, and a changed, missing or extra traversal is named."""

import json
import shutil
from pathlib import Path

from topobench_sim.io.manifest import manifest, pinned_form, verify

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
    assert r.returncode == 0 and "pinned" in r.stdout
    groups = json.loads(pin.read_text())["groups"]
    assert "traversals/corridor-map" in groups and "cases.jsonl" in groups
    r = run("verify", str(split), "--against", str(pin))
    assert r.returncode == 0 and "matches" in r.stdout
    (split / "cases.jsonl").write_text((split / "cases.jsonl").read_text() + "\n")
    r = run("verify", str(split), "--against", str(pin))
    assert r.returncode == 1 and "differs: cases.jsonl" in r.stdout
    r = run("verify", str(split), "--pin", str(pin))
    assert r.returncode == 2 and r.stderr.count("\n") == 1
