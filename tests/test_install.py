"""The package as a user installs it: the wheel, installed into a fresh virtual environment with the
core dependencies only, scores and evaluates the example split from a folder outside the checkout
(recipes found by name, data shipped inside); a command that needs an extra says which. With every
extra then present (the installed ones of this environment), the same install loads the shipped tiny
recipe by name (its scene from inside the install), copies it out of itself and generates the copy, cut
to one round (the smallest real generation)."""

import os
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

from tests.conftest import EXAMPLE_SPLIT, cut_to_one_round, one_of_each_type
from topobench_sim.cache import cache_dir

ROOT = Path(__file__).resolve().parents[1]


def sh(*args, cwd=None, env=None, timeout=900) -> subprocess.CompletedProcess:
    return subprocess.run([str(a) for a in args], capture_output=True, text=True, cwd=cwd, env=env, timeout=timeout)


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("wheel")
    r = sh(sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w", out, ROOT)
    assert r.returncode == 0, r.stderr
    (whl,) = out.glob("topobench_sim-*.whl")
    return whl


@pytest.mark.slow
def test_a_core_install_scores_and_evaluates_from_outside_the_checkout_and_with_the_extras_generates(wheel, tmp_path):
    # A venv without a pip of its own, filled by this environment's pip (`--python`): the same install,
    # without ensurepip's copy. Nothing is compiled at install; the first import of each module writes its
    # .pyc (PYTHONDONTWRITEBYTECODE dropped below), as a user's machine does.
    venv = tmp_path / "core"
    assert sh(sys.executable, "-m", "venv", "--without-pip", venv).returncode == 0
    pip = (sys.executable, "-m", "pip", "--python", venv / "bin" / "python", "--disable-pip-version-check")
    r = sh(*pip, "install", "-q", "--no-compile", wheel)
    assert r.returncode == 0, r.stderr
    installed = sh(*pip, "list", "--format=freeze").stdout.lower()
    for extra_only in ("pyrender", "trimesh", "rerun-sdk", "rosbags", "ray"):
        assert f"{extra_only}==" not in installed, extra_only
    work = tmp_path / "elsewhere"
    work.mkdir()
    # A cache of its own, but the VPR graphs the suite has built already (building them is tested where
    # they are used, tests/vpr/): a fresh install finds them by file name.
    (tmp_path / "cache").mkdir()
    models = cache_dir() / "models"
    models.mkdir(parents=True, exist_ok=True)
    (tmp_path / "cache" / "models").symlink_to(models, target_is_directory=True)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    env["TOPOBENCH_CACHE"] = str(tmp_path / "cache")
    bin_ = venv / "bin" / "topobench"
    r = sh(bin_, "score", EXAMPLE_SPLIT / "predictions.csv", "--split", EXAMPLE_SPLIT, cwd=work, env=env)
    assert r.returncode == 0 and "BLA" in r.stdout, r.stderr
    # (On the split's own stand-in descriptors: the VPR graphs are run by the generation below.)
    r = sh(bin_, "evaluate", EXAMPLE_SPLIT, "--suite", "topobench", "--mappers", "gm", "--model", "reference",
           "--out", "run", "--quiet", cwd=work, env=env)
    assert r.returncode == 0, r.stderr
    assert (work / "run" / "results.json").is_file() and "| gm |" in r.stdout
    r = sh(bin_, "recipes", "list", cwd=work, env=env)
    assert r.returncode == 0 and "topobench-sim" in r.stdout and "tiny" in r.stdout
    for args, extra in ((("generate", "tiny", "--out", "s"), "sim"), (("inspect", "run", "--failures"), "viz")):
        r = sh(bin_, *args, cwd=work, env=env)
        assert r.returncode == 2 and f"pip install 'topobench-sim[{extra}]'" in r.stderr, r.stderr
        assert len(r.stderr.strip().splitlines()) == 1

    # With every extra: the extras' packages this environment already has, put behind the core install
    # (a path entry, not its .pth files: the checkout's editable install stays out of reach).
    site = Path(sh(venv / "bin" / "python", "-c", "import sysconfig; print(sysconfig.get_path('purelib'))").stdout.strip())
    (site / "zz-extras.pth").write_text(sysconfig.get_path("purelib") + "\n")
    where = sh(venv / "bin" / "python", "-c", "import topobench_sim; print(topobench_sim.__file__)").stdout
    assert str(site) in where and str(ROOT) not in where
    requires = sh(venv / "bin" / "python", "-c",
                  "from importlib.metadata import requires; print('\\n'.join(requires('topobench-sim')))").stdout
    for extra in ("sim", "viz", "ros", "ray", "models", "all"):
        assert f'extra == "{extra}"' in requires, extra
    # The shipped recipe by name, its scene found inside the install (as `generate tiny` loads it); then
    # a copy of it out of the wheel, generated cut to one round.
    r = sh(venv / "bin" / "python", "-c", "from topobench_sim.generate.recipe import load_generator; "
           "print(load_generator('tiny').scenes[0])", cwd=work, env=env)
    scene = Path(r.stdout.strip())
    assert r.returncode == 0 and scene.name == "tiny-corridor.yaml" and scene.is_relative_to(site), r.stderr
    r = sh(bin_, "recipes", "copy", "tiny", "recipes", cwd=work, env=env)
    assert r.returncode == 0 and (work / "recipes" / "scenes" / "tiny-corridor.yaml").is_file(), r.stderr
    r = sh(bin_, "generate", cut_to_one_round(work / "recipes" / "tiny.yaml"), "--out", "split", "--quiet", cwd=work, env=env)
    assert r.returncode == 0, r.stderr
    assert one_of_each_type(work / "split")
