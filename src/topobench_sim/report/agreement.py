"""The model-agreement folder: a table, every pair's scores under every model, and a scatter plot."""

from __future__ import annotations

from pathlib import Path

from topobench_sim.io.atomic import staged_dir
from topobench_sim.report.plots import agreement_scatter
from topobench_sim.report.tables import agreement_table


def write_agreement(result, out: Path, force: bool = False) -> Path:
    """agreement.md, scores.csv (image_a, image_b, one column per model) and agreement.png."""
    with staged_dir(out, force) as tmp:
        (tmp / "agreement.md").write_text(agreement_table(result) + "\n", encoding="utf-8")
        lines = ["image_a,image_b," + ",".join(result.models)]
        lines += [f"{a},{b}," + ",".join(f"{s:.6f}" for s in result.scores[:, i]) for i, (a, b) in enumerate(result.pairs)]
        (tmp / "scores.csv").write_text("\n".join(lines) + "\n", encoding="utf-8")
        agreement_scatter(result.models, result.scores, result.correlation, tmp / "agreement.png")
    return Path(out)
