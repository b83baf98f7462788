"""Markdown tables of score summaries: what the CLI prints and what a run writes as table.md."""

from __future__ import annotations

from topobench_sim.records import CASE_TYPES
from topobench_sim.scoring.rates import Figures
from topobench_sim.scoring.summary import ScoreSummary


def _num(x: float | None, digits: int = 3) -> str:
    return "—" if x is None else f"{x:.{digits}f}"


def _md(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def figures_table(fig: Figures) -> str:
    """Per-type k, n, rate and 95% Jeffreys interval, then BLA (or why it is undefined)."""
    rows = []
    for t in CASE_TYPES:
        r = fig.rates[t]
        ci = r.ci
        rows.append([t, str(r.k), str(r.n), _num(r.rate), f"[{ci[0]:.3f}, {ci[1]:.3f}]" if ci else "—"])
    bla_line = f"BLA = {fig.bla:.3f}" if fig.bla is not None else f"BLA = null ({fig.bla_reason})"
    return _md(["type", "k", "n", "rate", "95% CI (Jeffreys)"], rows) + "\n\n" + bla_line


def _compact(fig: Figures | None) -> list[str]:
    if fig is None:
        return ["—"] * 4
    return [_num(fig.rates[t].rate) for t in CASE_TYPES] + [_num(fig.bla)]


def sweep_table(summary: ScoreSummary) -> str:
    """One row per threshold: validation and test accuracy per type and BLA."""
    header = ["τ"] + [f"val {t}" for t in CASE_TYPES] + ["val BLA"] + [f"test {t}" for t in CASE_TYPES] + ["test BLA"]
    rows = [[f"{r.tau:.4g}"] + _compact(r.val) + _compact(r.test) for r in summary.sweep]
    return _md(header, rows)


def operating_points_table(summary: ScoreSummary) -> str:
    """The operating points: chosen τ, whether it met the tolerance, validation and test figures."""
    header = (["point", "τ", "in tol."] + [f"val {t}" for t in CASE_TYPES] + ["val BLA"]
              + [f"test {t}" for t in CASE_TYPES] + ["test BLA"])
    rows, notes = [], []
    for name, op in summary.operating_points.items():
        tol = "—" if op.in_tolerance is None else ("yes" if op.in_tolerance else "NO")
        rows.append([name, "—" if op.tau is None else f"{op.tau:.4g}", tol] + _compact(op.val) + _compact(op.test))
        if op.note:
            notes.append(f"- {name}: {op.note}")
        for label, fig in (("val", op.val), ("test", op.test)):
            if fig is not None and fig.bla_reason:
                notes.append(f"- {name} {label}: BLA null, {fig.bla_reason}")
    return _md(header, rows) + ("\n\n" + "\n".join(notes) if notes else "")


def summary_markdown(summary: ScoreSummary) -> str:
    """Everything `topobench score` prints: headline, then (for sweeps) operating points and the per-τ table."""
    parts = []
    if summary.headline is not None:
        parts.append(f"## Accuracy per type ({summary.headline_source})\n\n" + figures_table(summary.headline))
    if summary.operating_points:
        parts.append("## Operating points (chosen on val, applied to test)\n\n" + operating_points_table(summary))
    if summary.sweep:
        parts.append("## Per-threshold sweep\n\n" + sweep_table(summary))
    return "\n\n".join(parts) + "\n"


def agreement_table(result) -> str:
    """Correlation matrix of models' similarity scores, then the mean pairwise correlation."""
    names = list(result.models)
    rows = [[n] + [f"{result.correlation[i, j]:.3f}" for j in range(len(names))] for i, n in enumerate(names)]
    mean = result.mean_correlation
    return (_md(["model"] + names, rows) + f"\n\n{len(result.pairs)} image pairs; mean pairwise correlation = "
            + ("—" if mean != mean else f"{mean:.3f}"))
