"""The real-data path on a real pair: the Milford 2013 corridor (tests/data/corridor, MIT via VPR-Bench),
written in the TUM RGB-D layout, imported, mined (validation cases of both its types), evaluated with the
shipped suite (all six baselines, FAB-MAP on its default codebook: the split has no training
traversals) and re-checked. The sim-to-real flow's parts are tested on their own (generate --match:
tests/generate/test_match.py; transfer onto a split without A.O. cases: tests/report/test_transfer.py);
scripts/sim-to-real.sh runs it on this pair."""

import shutil
from pathlib import Path

import pytest

from tests.conftest import topobench
from topobench_sim.check import check_split
from topobench_sim.io.results import read_results
from topobench_sim.io.split import read_split
from topobench_sim.vpr.names import DEFAULT_MAPPING_MODEL

ROOT = Path(__file__).resolve().parents[1]
CORRIDOR = ROOT / "tests" / "data" / "corridor"
SUITE = ROOT / "eval" / "topobench.yaml"
pytestmark = pytest.mark.slow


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
    """A command that must succeed, run in this process as the console script would (start-up once)."""
    r = topobench(*args)
    assert r.returncode == 0, r.stderr
    return r


@pytest.fixture(scope="module")
def corridor(tmp_path_factory) -> Path:
    """The corridor pair imported, mined, and evaluated with the shipped suite: the folder holding
    `split` and `run`, and what `mine` printed."""
    tmp = tmp_path_factory.mktemp("corridor")
    for name in ("ref", "query"):
        write_tum(CORRIDOR / name, tmp / "tum" / f"corridor-{name}")
        run("import", "tum", tmp / "tum" / f"corridor-{name}", "--out", tmp / f"corridor-{name}")
    mined = run("mine", tmp / "corridor-ref", tmp / "corridor-query", "--out", tmp / "split", "--quiet")
    (tmp / "mine.txt").write_text(mined.stdout)
    # The shipped suite on a coarser τ grid (21 thresholds, not 101): every mapper, a fifth of RatSLAM's work.
    suite = tmp / "suite.yaml"
    suite.write_text(SUITE.read_text().replace("\ngrid: 101\n", "\ngrid: 21\n"))
    assert "grid: 21" in suite.read_text()
    run("evaluate", tmp / "split", "--suite", suite, "--out", tmp / "run", "--quiet")
    return tmp


def test_a_mined_real_pair_runs_every_shipped_mapper_and_re_checks(corridor):
    split = read_split(corridor / "split")
    assert not (corridor / "split" / "training").exists()
    # Every query frame revisits the map: no window is novel; A.O. cases can only be derived, and are novel.
    assert all(c.id.endswith("-ao") for c in split.cases if c.type == "A.O.")
    # (This short corridor leaves nothing that aliases a window once its overlap is deleted, so it has
    # no derived A.O. case; tests/ambiguity/test_mining.py derives them on tracks made to have some.)
    assert check_split(corridor / "split") == []
    # Validation blocks are drawn where the cases are: both of the corridor's types are validated.
    types = {c.type for c in split.cases}
    assert types == {"A+P", "P.O."}
    for t in types:
        assert any(c.type == t and c.role == "val" for c in split.cases), t
        assert any(c.type == t and c.role == "test" for c in split.cases), t
    assert "  val  A+P " in (corridor / "mine.txt").read_text()
    res = read_results(corridor / "run")
    assert set(res.mappers) == {"gm", "sm-med", "sm-all", "pbu", "fabmap", "ratslam"}
    assert res.params["model"] == DEFAULT_MAPPING_MODEL and res.params["model_ids"][0] != split.params.model
    # No A.O. case: every operating point is undefined, so Table II gives each type's best over the sweep.
    table = (corridor / "run" / "table.md").read_text().split("### Best over the τ sweep (no operating point: "
                                                             "no A.O. validation cases)")[1]
    for mapper in res.mappers:
        row = next(ln for ln in table.splitlines() if ln.startswith(f"| {mapper} |")).split(" | ")
        assert all(" @ " in cell for cell in row[1:3]) and row[3] == "— |", row
    stats = run("stats", corridor / "split").stdout
    assert "## Roles" in stats and "| corridor-ref-mined | val |" in stats



def test_the_typing_model_with_the_vocabulary_of_the_map_finds_most_query_places(corridor):
    # The rows `mine` stored for the split's typing model (VLAD over block-6 values, its vocabulary fitted
    # on the ref traversal only): the query's true place (±1 frame) is the best match for most queries,
    # unrelated places score near 0 and the same place clearly above them.
    import numpy as np

    from topobench_sim.io.descriptors import read_descriptors

    split = read_split(corridor / "split")
    assert split.params.model.startswith("dinov2s-b6-vlad-")
    r, _ = read_descriptors(corridor / "split", split.params.model, "corridor-ref")
    q, _ = read_descriptors(corridor / "split", split.params.model, "corridor-query")
    sim = q @ r.T
    recall = float(np.mean(np.abs(np.argmax(sim, axis=1) - np.arange(len(q))) <= 1))
    assert recall >= 0.65, recall  # measured 0.70 (benchmarks/vpr_quality.py); lite0 raw 0.50
    i, j = np.meshgrid(np.arange(len(q)), np.arange(len(r)), indexing="ij")
    unrelated = sim[np.abs(i - j) >= 10].mean()
    assert abs(unrelated) < 0.15 and np.diag(sim).mean() > unrelated + 0.15


def test_mining_with_a_given_vocabulary_types_the_same_cases(corridor, tmp_path):
    # The vocabulary the split fitted on its map, given back to `mine`: stored in the new split, the same
    # model id and the same cases (what a user does who fits one vocabulary for all of a robot's runs).
    split = read_split(corridor / "split")
    (vocab,) = (corridor / "split" / "vocabulary").glob("*.npz")
    run("mine", corridor / "corridor-ref", corridor / "corridor-query", "--vocabulary", vocab, "--out",
        tmp_path / "again", "--quiet")
    again = read_split(tmp_path / "again")
    assert (tmp_path / "again" / "vocabulary" / vocab.name).read_bytes() == vocab.read_bytes()
    assert again.params.model == split.params.model and again.cases == split.cases
