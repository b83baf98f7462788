"""`topobench generate` end to end on a tiny recipe: counts, bands, re-derivable types, resume."""

import json
import os
import re
import shutil
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest

from topobench_sim.check import check_split
from topobench_sim.errors import InputError
from topobench_sim.generate.pipeline import _round_plans
from topobench_sim.generate.recipe import load_generator
from topobench_sim.generate.units import run_unit
from topobench_sim.io.descriptors import read_descriptors
from topobench_sim.io.split import read_split
from topobench_sim.vpr.split_models import split_model
from topobench_sim.world import load_recipe

from tests.conftest import TINY_SCENE, TOPOBENCH, write_tiny_recipe
from tests.conftest import topobench as run  # in-process: the CLI without process start-up

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def recipe(tmp_path) -> Path:
    return write_tiny_recipe(tmp_path)


def _check(split_dir: Path, recipe) -> dict:
    split = read_split(split_dir)
    counts = {t: sum(c.type == t for c in split.cases) for t in ("A+P", "P.O.", "A.O.")}
    assert check_split(split_dir) == []  # every type re-derived from poses and descriptors; roles apart
    for c in split.cases:
        value = c.s_minus if c.type == "A.O." else c.ratio
        lo, hi = recipe.bands[c.type]
        assert lo <= value <= hi
    assert {c.role for c in split.cases} == {"val", "test"}
    assert "+vlad16-" in split.params.model  # the reference model carries its vocabulary
    # The mapping model (≠ the typing model) is fitted on the training worlds and stored for every traversal.
    mapping = split_model(split_dir, recipe.mapping_model)
    assert mapping is not None and mapping.id != split.params.model
    names = {c.test.traversal for c in split.cases} | {c.map.traversal for c in split.cases}
    assert {p.name for p in (split_dir / "traversals").iterdir()} == names  # unused traversals are pruned
    for n in names:
        read_descriptors(split_dir, mapping.id, n)
    return counts


def _manifest(split: Path) -> dict:
    return json.loads((split / "manifest.json").read_text())


@pytest.mark.slow
def test_generate_fills_the_counts_in_band_with_every_case_what_its_type_says(tiny_split, tmp_path):
    counts = _check(tiny_split, load_generator(write_tiny_recipe(tmp_path)))
    assert counts == {"A+P": 2, "P.O.": 4, "A.O.": 2}
    assert (tiny_split / "generation" / "report.md").is_file() and (tiny_split / "generation" / "ratios.png").is_file()


def test_the_generation_report_counts_fragile_windows_and_cases(tiny_split):
    report = json.loads((tiny_split / "generation" / "report.json").read_text())
    fragile = report["fragile"]
    assert fragile["tolerance"] == {"score": 1e-5, "ratio": 1e-5}
    cases = read_split(tiny_split).cases
    assert set(fragile["cases"]) <= {c.id for c in cases}
    # From the stored numbers alone: a kept case whose r lies within the tolerance of α, or S⁻ of τ_a, is listed.
    near = {c.id for c in cases if (c.ratio is not None and abs(c.ratio - 0.9) <= 1e-5)
            or (c.type == "A.O." and abs(c.s_minus - 0.35) <= 1e-5)}
    assert near <= set(fragile["cases"]) and fragile["windows"].get("any", 0) >= len(fragile["cases"])
    assert "Fragile: " in (tiny_split / "generation" / "report.md").read_text()
    printed = (tiny_split.parent / "generate.out").read_text()
    assert re.search(r"^fragile: \d+ of 8 cases and \d+ of \d+ judged windows lie within 1e-05 of a threshold",
                     printed, re.M)


def test_candidates_keep_their_order_when_another_one_comes_or_goes():
    # One window judged the other way on another host adds or removes one candidate: the others' order holds.
    from topobench_sim.ambiguity.mining import Candidate
    from topobench_sim.generate.pipeline import Chosen, selection_order

    def chosen(row: int) -> Chosen:
        c = Candidate("m", "t", "loop", row, (), (), (), (), (), (row,), None)
        return Chosen("env", None, c, np.zeros((1, 2)))

    found = [chosen(r) for r in range(40)]
    order = [found[i].cand.case_id for i in selection_order(found, 7)]
    fewer = found[:17] + found[18:]
    kept = [x for x in order if x != found[17].cand.case_id]
    assert [fewer[i].cand.case_id for i in selection_order(fewer, 7)] == kept
    assert order != sorted(order) and order != [found[i].cand.case_id for i in selection_order(found, 8)]


def test_a_finished_split_is_not_overwritten(tiny_split, recipe):
    again = run("generate", str(recipe), "--out", str(tiny_split), "--quiet")
    assert again.returncode == 2 and "already exists" in again.stderr


@pytest.mark.slow
def test_an_interrupted_generation_resumes_in_worker_processes_to_the_same_bytes(tiny_split, tmp_path):
    # Kill a run once its first traversal is on disk, then start it again with two worker processes and
    # the recipe copied into another folder: split.json records the scenes as the recipe names them, so
    # the copy is the same split. (Ray makes the same bytes too, on a real cluster of two node processes:
    # tests/test_executor_nodes.py.)
    recipe = write_tiny_recipe(tmp_path / "elsewhere")
    cut = tmp_path / "cut"
    proc = subprocess.Popen([TOPOBENCH, "generate", str(recipe), "--out", str(cut), "--quiet"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.time() + 300
    while time.time() < deadline and not list((cut / "traversals").glob("*/frames.csv")):
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not (cut / "split.json").exists()
    r = run("generate", str(recipe), "--out", str(cut), "--quiet", "--jobs", "2")
    assert r.returncode == 0, r.stderr
    assert _manifest(cut) == _manifest(tiny_split)


@pytest.mark.slow
def test_a_round_found_partly_on_disk_is_judged_after_its_renders_to_the_same_bytes(tiny_split, tmp_path):
    # The finished split turned back into an interrupted one: its split files gone, round 0 whole on disk
    # (judged once the round's renders are done), round 1's test tour gone (its map found on disk: judged
    # when the test tour is written) and round 2's two tours gone (judged when the second is written).
    recipe = write_tiny_recipe(tmp_path / "elsewhere")
    cut = tmp_path / "cut"
    shutil.copytree(tiny_split, cut)
    for name in ("split.json", "cases.jsonl", "manifest.json"):
        (cut / name).unlink()
    for name in ("tiny-corridor-v1-dusk", "tiny-corridor-v2-map", "tiny-corridor-v2-dusk"):
        shutil.rmtree(cut / "traversals" / name)
    g = load_generator(recipe)
    (cut / "generation" / "progress.json").write_text(json.dumps({"recipe": g.name, "recipe_digest": g.digest()}))
    r = run("generate", str(recipe), "--out", str(cut), "--quiet", "--jobs", "2")
    assert r.returncode == 0, r.stderr
    assert _manifest(cut) == _manifest(tiny_split)
    # The merged window counts live in the report, which the manifest leaves out.
    assert (cut / "generation" / "report.json").read_bytes() == (tiny_split / "generation" / "report.json").read_bytes()


def test_recipe_errors(tmp_path):
    p = tmp_path / "g.yaml"
    p.write_text("name: g\nscenes: [nowhere.yaml]\ncases: {A+P: 1}\n")
    with pytest.raises(InputError, match="field 'scenes': nowhere.yaml not found"):
        load_generator(p)
    (tmp_path / "s.yaml").write_text(TINY_SCENE)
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
    p.write_text("name: g\nscenes: [s.yaml]\ncases: {P.O.: 1}\nbands: {P.O.: [0.0, 0.95]}\n")  # P.O. is r < α
    with pytest.raises(InputError, match="leaves the type's definition"):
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


@pytest.mark.slow
def test_verify_measures_route_distances_afresh_from_the_rebuilt_worlds(tiny_split, tmp_path):
    # A revisit case whose stored routes put the true place's neighbours beyond the halo (so that they
    # would count as distractors) passes no longer: verify rebuilds each world's floor plan and measures.
    from topobench_sim.check import SplitRoutes, verify_split

    split_dir = tmp_path / "split"
    shutil.copytree(tiny_split, split_dir)
    assert SplitRoutes(split_dir, read_split(split_dir)).note is None  # the worlds were rebuilt
    lines = (split_dir / "cases.jsonl").read_text().splitlines()
    i = next(k for k, line in enumerate(lines) if json.loads(line)["type"] in ("A+P", "P.O."))
    case = json.loads(lines[i])
    case["route_to_gt"] = [r if r == 0 else r + 4.0 for r in case["route_to_gt"]]
    lines[i] = json.dumps(case)
    (split_dir / "cases.jsonl").write_text("\n".join(lines) + "\n")
    out, ok = verify_split(split_dir)
    assert not ok
    assert any(line.startswith(f"violation: {case['id']}: route_to_gt[") and "measured afresh" in line for line in out), out


@pytest.mark.slow
def test_verify_does_not_fall_back_quietly_when_a_world_cannot_be_rebuilt(tiny_split, tmp_path):
    from topobench_sim.check import verify_split

    split_dir = tmp_path / "split"
    shutil.copytree(tiny_split, split_dir)
    lines = (split_dir / "cases.jsonl").read_text().splitlines()
    case = json.loads(lines[0])
    case["env"] = case["env"] + "-x"  # a world the recipe never builds
    (split_dir / "cases.jsonl").write_text("\n".join([json.dumps(case), *lines[1:]]) + "\n")
    out, ok = verify_split(split_dir)
    assert not ok and any(f"{case['id']}: environment" in line for line in out), out
    # Without the scenes' sha256 the worlds are not rebuilt, and verify says so instead of claiming fresh routes.
    (split_dir / "cases.jsonl").write_text("\n".join(lines) + "\n")
    doc = json.loads((split_dir / "split.json").read_text())
    del doc["recipe"]["scene_sha256"]
    (split_dir / "split.json").write_text(json.dumps(doc))
    out, _ = verify_split(split_dir)
    assert any("straight line only" in line for line in out) and not any("measured afresh" in line for line in out), out


def test_a_generated_split_records_what_computed_it(tiny_split):
    from topobench_sim.io.generation_report import read_generation_report

    built = read_generation_report(tiny_split).details["built_with"]
    assert built["numpy"] == np.__version__ and built["machine"] and built["cpu"]
    assert built["onnxruntime"] and built["pyrender"] and built["trimesh"] and built["opencv"]
    assert {"numpy_simd", "openblas_core"} <= set(built)  # None where this NumPy cannot say


def test_once_ao_is_filled_later_rounds_are_test_sessions_through_the_first_world(tmp_path):
    # One A.O. case wanted: round 0 fills it. A later round that wants P.O. most builds no world: it drives
    # another test session through round 0's world (one world, roles per block), whose mapping traversal
    # is the one round 0 rendered; one that wants A+P most builds a new world with exact twins. Every case
    # still re-derives from poses and descriptors, validation and test cases apart.
    recipe = write_tiny_recipe(tmp_path / "recipe")
    recipe.write_text(recipe.read_text().replace("cases: {A+P: 2, P.O.: 4, A.O.: 2}", "cases: {A+P: 1, P.O.: 6, A.O.: 1}"))
    out = tmp_path / "split"
    r = run("generate", recipe, "--out", out, "--quiet")
    assert r.returncode == 0, r.stderr
    rounds = json.loads((out / "generation" / "report.json").read_text())["rounds"]
    sessions = [x for x in rounds if "worlds_of" in x]
    assert sessions and "worlds_of" not in rounds[0]
    assert all(x["twins"] == "as-is" and x["revisited"] == 1.0 for x in sessions)
    assert all(x["twins"] == "raise" for x in rounds[1:] if "worlds_of" not in x)  # for A+P: exact twins
    assert _check(out, load_generator(recipe)) == {"A+P": 1, "P.O.": 6, "A.O.": 1}
    split = read_split(out)
    named = {f"-s{x['round']}" for x in sessions}
    of_sessions = [c for c in split.cases if re.search(r"-s[1-9]$", c.test.traversal)]
    assert of_sessions and all(c.test.traversal[-3:] in named for c in of_sessions)
    assert {c.map.traversal for c in of_sessions} == {"tiny-corridor-map"}  # round 0's map, not a new one
    first_map = (out / "traversals" / "tiny-corridor-map" / "frames.csv").stat().st_mtime
    assert first_map < min((out / "traversals" / c.test.traversal / "frames.csv").stat().st_mtime for c in of_sessions)
    assert all(x["frames"] < rounds[0]["frames"] for x in sessions)  # a session: its test frames only
    # What a session reuses equals a full render: its own mapping unit, rendered afresh elsewhere, gives the
    # same bytes, file for file, as the map on disk that round 0 wrote.
    gen = load_generator(recipe)
    scenes = [(str(p), load_recipe(p)) for p in gen.scenes]
    first = sessions[0]["round"]
    _, units, _ = _round_plans(gen, scenes, first, "as-is", tmp_path / "fresh", None, True, {scenes[0][1].name: [0]})
    fresh = Path(run_unit(units[0]))
    reused = out / "traversals" / "tiny-corridor-map"
    assert fresh != reused and fresh.name == reused.name
    names = sorted(p.relative_to(reused) for p in reused.rglob("*") if p.is_file())
    assert names and names == sorted(p.relative_to(fresh) for p in fresh.rglob("*") if p.is_file())
    assert all((reused / n).read_bytes() == (fresh / n).read_bytes() for n in names)
