"""Model agreement: correlations of similarity scores, via the CLI on real files."""

from pathlib import Path

import cv2
import numpy as np

from topobench_sim.vpr import get_model
from topobench_sim.vpr.agreement import agreement

from tests.conftest import topobench as run  # in-process: the CLI without process start-up


def _pairs(folder: Path, n: int = 12) -> Path:
    # Pairs spanning the range: an image with itself brightened (alike) to two unrelated patterns.
    rng = np.random.default_rng(3)
    lines = ["image_a,image_b"]
    for i in range(n):
        base = cv2.resize(rng.integers(0, 256, (6, 8, 3), dtype=np.uint8), (160, 120), interpolation=cv2.INTER_CUBIC)
        mix = i / (n - 1)
        other = cv2.resize(rng.integers(0, 256, (6, 8, 3), dtype=np.uint8), (160, 120), interpolation=cv2.INTER_CUBIC)
        b = (base * (1 - mix) + other * mix).astype(np.uint8)
        cv2.imwrite(str(folder / f"a{i}.png"), base)
        cv2.imwrite(str(folder / f"b{i}.png"), b)
        lines.append(f"a{i}.png,b{i}.png")
    (folder / "pairs.csv").write_text("\n".join(lines) + "\n")
    return folder / "pairs.csv"


def test_models_agree_on_a_graded_set_of_pairs(tmp_path):
    pairs_csv = _pairs(tmp_path)
    from topobench_sim.vpr.agreement import read_pairs

    res = agreement([get_model("seqslam"), get_model("ratslam")], read_pairs(pairs_csv))
    assert res.scores.shape == (2, 12)
    assert res.correlation.shape == (2, 2) and res.correlation[0, 0] == 1.0
    assert res.mean_correlation > 0.5  # both see the blend fade from identical to unrelated
    assert res.mean_correlation == res.correlation[0, 1]


def test_cli_writes_table_scores_and_plot(tmp_path):
    pairs_csv = _pairs(tmp_path)
    out = tmp_path / "agree"
    r = run("vpr", "agreement", str(pairs_csv),
                        "--models", "seqslam,ratslam", "--out", str(out), "--quiet")
    assert r.returncode == 0, r.stderr
    assert "mean pairwise correlation" in r.stdout
    assert sorted(p.name for p in out.iterdir()) == ["agreement.md", "agreement.png", "scores.csv"]
    assert (out / "agreement.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert len((out / "scores.csv").read_text().splitlines()) == 13


def test_cli_bad_pairs_file(tmp_path):
    (tmp_path / "p.csv").write_text("a,b\nx.png,y.png\n")
    r = run("vpr", "agreement", str(tmp_path / "p.csv"),
                        "--models", "seqslam")
    assert r.returncode == 2 and "header must be image_a,image_b" in r.stderr


def test_export_without_torch_fails_clearly():
    r = run("vpr", "export", "megaloc", "--out", "/tmp/x")
    assert r.returncode == 2
    assert r.stderr.strip().splitlines() == [r.stderr.strip()]
    assert "torch" in r.stderr
