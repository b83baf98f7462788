from __future__ import annotations

import contextlib
import io
import re
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

DATA = Path(__file__).parent / "data"
EXAMPLE_SPLIT = DATA / "example-split"
TOPOBENCH = str(Path(sys.executable).parent / "topobench")


@pytest.fixture
def example_split() -> Path:
    """The small example split shipped with the tests (made by tests/data/make_example_split.py)."""
    return EXAMPLE_SPLIT


def as_schema_2(split: Path, out: Path) -> Path:
    """A copy of a split as a schema-2 split was written (before the difficulty factors): split.json
    says schema_version 2 and no case has `factors`; key order and formatting as the writer's."""
    import json
    import shutil

    from topobench_sim.io.atomic import dumps_json

    shutil.copytree(split, out)
    doc = json.loads((out / "split.json").read_text())
    doc["schema_version"] = 2
    (out / "split.json").write_text(dumps_json(doc))
    lines = [json.loads(line) for line in (out / "cases.jsonl").read_text().splitlines()]
    (out / "cases.jsonl").write_text("".join(json.dumps({k: v for k, v in c.items() if k != "factors"}) + "\n"
                                             for c in lines))
    return out


@dataclass(frozen=True)
class Ran:
    """What a command line run gave: exit code and what it printed."""

    returncode: int
    stdout: str
    stderr: str


def topobench(*args, timeout: int = 1500) -> Ran:
    """Run `topobench ARGS` in this process through `cli.main`, as the console script would (exit code,
    stdout, stderr); an argparse refusal is its exit code 2."""
    from topobench_sim.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main([str(a) for a in args])
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else 2
    return Ran(code, out.getvalue(), err.getvalue())


def topobench_process(*args, timeout: int = 1500, env: dict | None = None) -> Ran:
    """Run the installed console script `topobench ARGS` as a separate process (the end-to-end path)."""
    r = subprocess.run([TOPOBENCH, *map(str, args)], capture_output=True, text=True, timeout=timeout, env=env)
    return Ran(r.returncode, r.stdout, r.stderr)


TINY_SCENE = (Path(__file__).parents[1] / "scenes" / "tiny-corridor.yaml").read_text()


def write_tiny_recipe(folder: Path) -> Path:
    """The shipped `tiny` generator recipe (one 24 × 8 m corridor world with an unmapped east end) copied
    into `folder`, its mapping model swapped for the cheap SeqSLAM thumbnail."""
    from topobench_sim.recipes import copy_recipe

    recipe = copy_recipe("tiny", folder, force=True)[0]
    recipe.write_text(recipe.read_text() + "mapping_model: seqslam\n")
    return recipe


def cut_to_one_round(recipe: Path) -> Path:
    """Cut a copy of the `tiny` recipe, in place, to one round at 1 m spacing: three traversals (a training
    tour, a mapping and a test tour) and three cases, one of each type (seed 6: the shipped seed's one
    round finds none at this spacing); the smallest real generation. Tests that rely on the three cases
    check them (`one_of_each_type`)."""
    text = recipe.read_text()
    for line in ("max_rounds: 4", "seed: 3"):
        assert re.search(f"^{line}$", text, re.M), f"{recipe}: no line '{line}': not the tiny recipe this cut was made for"
    text = re.sub("^max_rounds: 4$", "max_rounds: 1", text, flags=re.M)
    recipe.write_text(re.sub("^seed: 3$", "seed: 6", text, flags=re.M) + "spacing: 1.0\n")
    return recipe


def one_of_each_type(split: Path) -> bool:
    """Whether a split holds exactly one case of each type (what `cut_to_one_round` generates)."""
    from topobench_sim import load_split

    return sorted(c.type for c in load_split(split).cases) == ["A+P", "A.O.", "P.O."]


@contextlib.contextmanager
def shared_folder(tmp_path_factory, name: str):
    """A folder every test worker of this session shares (pytest-xdist), held under a lock while the
    block runs: what one worker builds there, the others find built. Readers must not write into it."""
    from filelock import FileLock

    root = tmp_path_factory.getbasetemp()
    if root.name.startswith("popen-gw"):
        root = root.parent  # the workers' folders are siblings under the session's
    with FileLock(str(root / f"{name}.lock")):
        yield root / name


@pytest.fixture(scope="session")
def tiny_split(tmp_path_factory) -> Path:
    """The tiny recipe generated once per test session by the console script, as a user runs it (what it
    printed kept beside the split, in generate.out); one generation shared by all test workers."""
    with shared_folder(tmp_path_factory, "tiny") as tmp:
        if not (tmp / "generate.out").is_file():
            r = topobench_process("generate", write_tiny_recipe(tmp / "recipe"), "--out", tmp / "split", "--quiet")
            assert r.returncode == 0, r.stderr
            (tmp / "generate.out").write_text(r.stdout)
    return tmp / "split"


def pytest_collection_modifyitems(config, items):
    """A module whose tests share a module-scoped fixture runs on one worker (`--dist loadgroup`), so no
    other worker builds the fixture again."""
    for item in items:
        info = getattr(item, "_fixtureinfo", None)
        defs = info.name2fixturedefs.values() if info is not None else ()
        if any(d.scope == "module" for ds in defs for d in ds):
            item.add_marker(pytest.mark.xdist_group(item.module.__name__))


def plain_camera(width: int, height: int, fov_deg: float = 75.0, height_m: float = 1.3):
    """A pinhole camera without sensor effects: tests of geometry, twins and typing see exact renders."""
    from topobench_sim.render.camera import CameraEffects
    from topobench_sim.render.lens import Lens
    from topobench_sim.world import CameraSpec

    return CameraSpec(width, height, fov_deg, height_m, Lens("pinhole", fov_deg), CameraEffects.off())


@pytest.fixture(scope="session")
def fixture_libraries(tmp_path_factory) -> Path:
    """Tiny Sweet Home 3D libraries in the real layout (tests/assets/sh3d_fixture.py), installed with
    `assets install --from` into a folder of their own; the path of that install."""
    from topobench_sim.assets.install import install
    from tests.assets.sh3d_fixture import write_libraries

    root = tmp_path_factory.mktemp("sh3d")
    install(write_libraries(root / "libraries"), progress=False, root=root / "installed")
    return root / "installed"


@pytest.fixture
def fixture_assets(fixture_libraries, monkeypatch) -> Path:
    """The fixture libraries as the installed ones, for one test."""
    monkeypatch.setenv("TOPOBENCH_ASSETS", str(fixture_libraries))
    return fixture_libraries
