"""The real-data path on a real pair: the Milford 2013 corridor (tests/data/corridor, MIT via VPR-Bench),
written in the TUM RGB-D layout, imported, mined, evaluated with the shipped suite (all six baselines,
FAB-MAP on its default codebook: the split has no training traversals), and re-checked."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from topobench_sim.check import check_split
from topobench_sim.io.results import read_results
from topobench_sim.io.split import read_split

TOPOBENCH = str(Path(sys.executable).parent / "topobench")
ROOT = Path(__file__).resolve().parents[1]
CORRIDOR = ROOT / "tests" / "data" / "corridor"


def write_tum(src: Path, root: Path) -> None:
    """One traversal in TUM's layout: frames 0.2 s apart, laid 1 m apart along x (the corridor README's
    approximation: no metric poses are published)."""
    (root / "rgb").mkdir(parents=True)
    rgb, gt = ["# timestamp filename"], ["# timestamp tx ty tz qx qy qz qw"]
    for i, img in enumerate(sorted(src.glob("*.jpg"))):
        t = f"{0.2 * i:.6f}"
        shutil.copy(img, root / "rgb" / f"{t}.jpg")
        rgb.append(f"{t} rgb/{t}.jpg")
        gt.append(f"{t} {float(i):.3f} 0 0 0 0 0 1")
    (root / "rgb.txt").write_text("\n".join(rgb) + "\n")
    (root / "groundtruth.txt").write_text("\n".join(gt) + "\n")


def run(*args):
    return subprocess.run([TOPOBENCH, *args], capture_output=True, text=True, timeout=1500)


@pytest.mark.slow
def test_a_mined_real_pair_runs_every_shipped_mapper_and_re_checks(tmp_path):
    for name in ("ref", "query"):
        write_tum(CORRIDOR / name, tmp_path / "tum" / f"corridor-{name}")
        r = run("import", "tum", str(tmp_path / "tum" / f"corridor-{name}"), "--out", str(tmp_path / f"corridor-{name}"))
        assert r.returncode == 0, r.stderr
    r = run("mine", str(tmp_path / "corridor-ref"), str(tmp_path / "corridor-query"), "--out", str(tmp_path / "split"),
            "--quiet")
    assert r.returncode == 0, r.stderr
    split = read_split(tmp_path / "split")
    assert not (tmp_path / "split" / "training").exists()
    # Every query frame revisits the map: no window is novel; A.O. cases can only be derived, and are novel.
    assert all(c.id.endswith("-ao") for c in split.cases if c.type == "A.O.")
    # (This short corridor leaves nothing that aliases a window once its overlap is deleted, so it has
    # no derived A.O. case; tests/ambiguity/test_mining.py derives them on tracks made to have some.)
    assert check_split(tmp_path / "split") == []
    r = run("evaluate", str(tmp_path / "split"), "--suite", str(ROOT / "eval" / "topobench.yaml"),
            "--out", str(tmp_path / "run"), "--quiet")
    assert r.returncode == 0, r.stderr
    res = read_results(tmp_path / "run")
    assert set(res.mappers) == {"gm", "sm-med", "sm-all", "pbu", "fabmap", "ratslam"}
    assert res.params["model"] == "effnet-lite1-gem" and res.params["model_ids"][0] != split.params.model
