"""`topobench generate` end to end on a tiny recipe: counts, bands, re-derivable types, resume."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from topobench_sim.ambiguity.rederive import rederive
from topobench_sim.errors import InputError
from topobench_sim.generate.recipe import load_generator
from topobench_sim.io.descriptors import read_descriptors
from topobench_sim.io.split import read_split

TOPOBENCH = str(Path(sys.executable).parent / "topobench")
ROOT = Path(__file__).resolve().parents[2]
SCENE = """name: tiny-corridor
layout: corridor
size: [24, 8]
seed: 4
rooms: 6
furniture_density: 0.8
camera: {width: 96, height: 72, fov_deg: 75, height_m: 1.3}
twins: [{source: room-0, target: room-4, fidelity: 1.0}, {source: room-1, target: room-3, fidelity: 0.5}]
"""
GENERATOR = """name: tiny
seed: 3
scenes: [tiny-corridor.yaml]
cases: {A+P: 2, P.O.: 4, A.O.: 2}
max_rounds: 4
whitening_dim: 16
test_conditions: [{lighting: dusk}]
"""


@pytest.fixture
def recipe(tmp_path) -> Path:
    (tmp_path / "tiny-corridor.yaml").write_text(SCENE)
    (tmp_path / "tiny.yaml").write_text(GENERATOR)
    return tmp_path / "tiny.yaml"


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([TOPOBENCH, *args], capture_output=True, text=True, timeout=900)


def _check(split_dir: Path, recipe) -> dict:
    split = read_split(split_dir)
    counts = {t: sum(c.type == t for c in split.cases) for t in ("A+P", "P.O.", "A.O.")}
    names = {c.test.traversal for c in split.cases} | {c.map.traversal for c in split.cases}
    desc = {n: read_descriptors(split_dir, split.params.model, n)[0] for n in names}
    for c in split.cases:
        m = rederive(c, desc, split.params)
        assert m.type == c.type, c.id
        value = c.s_minus if c.type == "A.O." else c.ratio
        lo, hi = recipe.bands[c.type]
        assert lo <= value <= hi
    assert "+pw" in split.params.model  # the reference model carries its whitening
    return counts


@pytest.mark.slow
def test_generate_fills_counts_in_band_and_resumes_to_the_same_manifest(recipe, tmp_path):
    whole = tmp_path / "whole"
    r = run("generate", str(recipe), "--out", str(whole), "--quiet")
    assert r.returncode == 0, r.stderr
    counts = _check(whole, load_generator(recipe))
    assert counts == {"A+P": 2, "P.O.": 4, "A.O.": 2}
    assert (whole / "generation" / "report.md").is_file() and (whole / "generation" / "ratios.png").is_file()
    again = run("generate", str(recipe), "--out", str(whole), "--quiet")
    assert again.returncode == 2 and "already exists" in again.stderr

    # Interrupt a second run once its first traversal is on disk, then start it again.
    cut = tmp_path / "cut"
    proc = subprocess.Popen([TOPOBENCH, "generate", str(recipe), "--out", str(cut), "--quiet"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.time() + 300
    while time.time() < deadline and not list((cut / "traversals").glob("*/frames.csv")):
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not (cut / "split.json").exists()
    r = run("generate", str(recipe), "--out", str(cut), "--quiet")
    assert r.returncode == 0, r.stderr
    assert json.loads((cut / "manifest.json").read_text()) == json.loads((whole / "manifest.json").read_text())

    # Rendering on worker processes or as Ray tasks makes the same bytes, from a copy of the
    # recipe in another folder (split.json records the scenes as the recipe names them).
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    for name in ("tiny.yaml", "tiny-corridor.yaml"):
        (elsewhere / name).write_text((recipe.parent / name).read_text())
    recipe = elsewhere / "tiny.yaml"
    executors = [("--jobs", "2")]
    try:
        import ray  # noqa: F401
        executors.append(("--executor", "ray", "--jobs", "2"))
    except ImportError:
        pass
    for k, how in enumerate(executors):
        other = tmp_path / f"other-{k}"
        r = run("generate", str(recipe), "--out", str(other), "--quiet", *how)
        assert r.returncode == 0, (how, r.stderr)
        assert json.loads((other / "manifest.json").read_text()) == json.loads((whole / "manifest.json").read_text()), how


def test_recipe_errors(tmp_path):
    p = tmp_path / "g.yaml"
    p.write_text("name: g\nscenes: [nowhere.yaml]\ncases: {A+P: 1}\n")
    with pytest.raises(InputError, match="field 'scenes': nowhere.yaml not found"):
        load_generator(p)
    (tmp_path / "s.yaml").write_text(SCENE)
    p.write_text("name: g\nscenes: [" + "x" * 5000 + ".yaml]\ncases: {A+P: 1}\n")  # found by fuzzing
    with pytest.raises(InputError, match="not found"):
        load_generator(p)
    p.write_text("name: g\nscenes: [{a: 1}]\ncases: {A+P: 1}\n")
    with pytest.raises(InputError, match="field 'scenes': expected a list of strings"):
        load_generator(p)
    p.write_text("name: g\nscenes: [s.yaml]\ncases: {AP: 1}\n")
    with pytest.raises(InputError, match="field 'AP': unknown field"):
        load_generator(p)
    p.write_text("name: g\nscenes: [s.yaml]\ncases: {A+P: 1}\nbands: {A+P: [1.1, 0.9]}\n")
    with pytest.raises(InputError, match="expected \\[low, high\\]"):
        load_generator(p)


def test_refuses_a_folder_that_is_not_a_generation(recipe, tmp_path):
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "keep.txt").write_text("x")
    r = run("generate", str(recipe), "--out", str(tmp_path / "other"), "--quiet")
    assert r.returncode == 2 and "is not an interrupted generation" in r.stderr
    assert (tmp_path / "other" / "keep.txt").read_text() == "x"


def test_shipped_generator_recipes_load():
    from topobench_sim.generate.real import is_real_recipe, load_real

    for p in sorted((ROOT / "generators").glob("*.yaml")):
        assert load_real(p).pairs if is_real_recipe(p) else load_generator(p).cases
