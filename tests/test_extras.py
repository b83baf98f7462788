"""A command that needs an optional extra, run without it, says which extra in one line and exits 2.
The extra's modules are hidden from a separate Python process (as if never installed)."""

import subprocess
import sys

import pytest

from tests.conftest import EXAMPLE_SPLIT

HIDE = """
import importlib.abc, sys
class Hide(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] in {hidden}:
            raise ModuleNotFoundError(name)
        return None
sys.meta_path.insert(0, Hide())
import importlib.util
_find = importlib.util.find_spec
def find_spec(name, package=None):
    if name.split('.')[0] in {hidden}:
        return None
    return _find(name, package)
importlib.util.find_spec = find_spec
from topobench_sim.cli import main
sys.exit(main(sys.argv[1:]))
"""


def without(modules: set[str], *args) -> subprocess.CompletedProcess:
    code = HIDE.replace("{hidden}", repr(modules))
    return subprocess.run([sys.executable, "-c", code, *map(str, args)], capture_output=True, text=True, timeout=300)


@pytest.mark.parametrize("extra, modules, args", [
    ("sim", {"pyrender", "trimesh"}, ("generate", "tiny", "--out", "{tmp}/s")),
    ("sim", {"pyrender", "trimesh"}, ("world", "build", "tiny-corridor", "--out", "{tmp}/w")),
    ("sim", {"pyrender", "trimesh"}, ("world", "render", "tiny-corridor", "--route", "room-0,room-3", "--out", "{tmp}/t")),
    ("sim", {"pyrender", "trimesh"}, ("import", "habitat", "{tmp}/scene.glb", "--out", "{tmp}/h")),
    ("ros", {"rosbags"}, ("import", "rosbag", "{tmp}/x.bag", "--out", "{tmp}/b")),
    ("ray", {"ray"}, ("evaluate", EXAMPLE_SPLIT, "--mappers", "gm", "--model", "reference", "--executor", "ray",
                      "--out", "{tmp}/r")),
    ("viz", {"rerun"}, ("inspect", "{tmp}", "--failures")),
], ids=["generate", "world-build", "world-render", "import-habitat", "import-rosbag", "executor-ray", "inspect"])
def test_a_command_needing_a_missing_extra_names_it(tmp_path, extra, modules, args):
    (tmp_path / "scene.glb").write_bytes(b"glTF")
    (tmp_path / "x.bag").write_bytes(b"#ROSBAG")
    r = without(modules, *[str(a).replace("{tmp}", str(tmp_path)) for a in args])
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and f"pip install 'topobench-sim[{extra}]'" in lines[0], r.stderr
    assert not any((tmp_path / n).exists() for n in ("s", "w", "t", "h", "b", "r"))
