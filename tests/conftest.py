from __future__ import annotations

import contextlib
import io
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


TINY_SCENE = """name: tiny-corridor
layout: corridor
size: [24, 8]
seed: 4
rooms: 6
furniture_density: 0.8
camera: {width: 96, height: 72, fov_deg: 75, height_m: 1.3}
unmapped: [corridor-2, room-4, room-5]
twins: [{source: room-0, target: room-4, fidelity: 1.0}, {source: room-1, target: room-5, fidelity: 1.0},
        {source: room-0, target: room-3, fidelity: 1.0}]
"""
TINY_GENERATOR = """name: tiny
seed: 3
scenes: [tiny-corridor.yaml]
cases: {A+P: 2, P.O.: 4, A.O.: 2}
max_rounds: 4
whitening_dim: 16
mapping_model: seqslam
test_conditions: [{lighting: dusk}]
"""


def write_tiny_recipe(folder: Path) -> Path:
    """A tiny generator recipe (one 24 × 8 m corridor world with an unmapped east end) in `folder`."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "tiny-corridor.yaml").write_text(TINY_SCENE)
    (folder / "tiny.yaml").write_text(TINY_GENERATOR)
    return folder / "tiny.yaml"


@pytest.fixture(scope="session")
def tiny_split(tmp_path_factory) -> Path:
    """The tiny recipe generated once per test session by the console script, as a user runs it."""
    tmp = tmp_path_factory.mktemp("tiny")
    r = topobench_process("generate", write_tiny_recipe(tmp / "recipe"), "--out", tmp / "split", "--quiet")
    assert r.returncode == 0, r.stderr
    return tmp / "split"
