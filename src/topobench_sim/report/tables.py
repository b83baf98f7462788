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


def summary_markdown(summary: ScoreSummary, *, sweep: bool = True) -> str:
    """A scored file as markdown: headline, then (for sweeps) operating points and, unless `sweep` is
    False (what `topobench score` prints), the per-τ table."""
    parts = []
    if summary.headline is not None:
        parts.append(f"## Accuracy per type ({summary.headline_source})\n\n" + figures_table(summary.headline))
    if summary.operating_points:
        parts.append("## Operating points (chosen on val, applied to test)\n\n" + operating_points_table(summary))
    if summary.sweep and sweep:
        parts.append("## Per-threshold sweep\n\n" + sweep_table(summary))
    return "\n\n".join(parts) + "\n"


def agreement_table(result) -> str:
    """Correlation matrix of models' similarity scores, then the mean pairwise correlation."""
    names = list(result.models)
    rows = [[n] + [f"{result.correlation[i, j]:.3f}" for j in range(len(names))] for i, n in enumerate(names)]
    mean = result.mean_correlation
    return (_md(["model"] + names, rows) + f"\n\n{len(result.pairs)} image pairs; mean pairwise correlation = "
            + ("—" if mean != mean else f"{mean:.3f}"))


_TABLE_OPS = (("ao@0.90", "L_A.O.@90"), ("ao@0.99", "L_A.O.@99"), ("bla_max", "BLA_max"))


def _cells(fig: dict | None) -> list[str]:
    if fig is None:
        return ["—"] * 4
    rates = [fig["types"][t]["rate"] for t in CASE_TYPES]
    return [_num(r) for r in rates] + [_num(fig["bla"])]


def table_ii_markdown(mappers: dict) -> str:
    """The paper's Table II: per mapper, test accuracy per type and BLA at each operating point (τ in brackets)."""
    header = ["method"]
    for _, label in _TABLE_OPS:
        header += [f"{label} A+P", "P.O.", "A.O.", "BLA", "τ"]
    rows = []
    for name, doc in mappers.items():
        row = [name]
        for key, _ in _TABLE_OPS:
            op = doc["operating_points"].get(key) or {}
            tau = op.get("tau")
            flag = "" if op.get("in_tolerance") in (None, True) else "*"
            row += _cells(op.get("test")) + ["—" if tau is None else f"{tau:.3g}{flag}"]
        rows.append(row)
    counts, why = {}, ""  # test cases per run ("gm@run-a": run-a), in the order the runs come
    for name, doc in mappers.items():
        sweep = doc.get("sweep") or []
        if sweep:
            run = name.split("@", 1)[1] if "@" in name else ""
            counts.setdefault(run, ", ".join(f"{t} {sweep[0]['test']['types'][t]['n']}" for t in CASE_TYPES))
        notes = {op.get("note") for op in doc["operating_points"].values() if op and op.get("tau") is None}
        why = why or next((x for x in notes if x), "")
    if len(set(counts.values())) > 1:
        cases = "; ".join(f"{run} {text}" for run, text in counts.items())
    else:
        cases = next(iter(counts.values()), ", ".join(f"{t} 0" for t in CASE_TYPES))
    note = ("\n\nTest cases: " + cases +
            ". Operating points chosen on validation cases; * = no threshold within 0.03 of ρ (fallback)."
            + (f" Undefined operating points (—): {why}." if why else "") + "\n")
    return _md(header, rows) + note


def _latex_cell(fig: dict | None, key: str) -> tuple[float | None, str]:
    """(value, LaTeX) of one rate (with its 95% Jeffreys interval below it) or of BLA."""
    if fig is None:
        return None, "--"
    if key == "bla":
        v = fig["bla"]
        return v, "--" if v is None else f"{v:.3f}"
    r = fig["types"][key]
    if r["rate"] is None:
        return None, "--"
    lo, hi = r["ci"]
    return r["rate"], rf"\makecell{{{r['rate']:.3f}\\ \scriptsize[{lo:.2f}, {hi:.2f}]}}"


def _latex_label(label: str) -> str:
    return label.replace("L_A.O.@", r"L_{\mathrm{A.O.}}@").replace("BLA_max", r"\mathrm{BLA}_{\max}")


def table_ii_latex(mappers: dict) -> str:
    """The same table as LaTeX (booktabs, makecell): each rate with its 95% Jeffreys interval, the best
    value of every column in bold."""
    cols = "l" + "cccc" * len(_TABLE_OPS)
    keys = list(CASE_TYPES) + ["bla"]
    cells = {name: [_latex_cell((doc["operating_points"].get(op) or {}).get("test"), k) for op, _ in _TABLE_OPS
                    for k in keys] for name, doc in mappers.items()}
    best = [max((c[i][0] for c in cells.values() if c[i][0] is not None), default=None) for i in range(len(keys) * 3)]
    lines = [r"\begin{tabular}{" + cols + "}", r"\toprule",
             " & " + " & ".join(rf"\multicolumn{{4}}{{c}}{{${_latex_label(label)}$}}" for _, label in _TABLE_OPS)
             + r" \\",
             "Method & " + " & ".join(["A+P & P.O. & A.O. & BLA"] * len(_TABLE_OPS)) + r" \\", r"\midrule"]
    for name, row in cells.items():
        text = [rf"\textbf{{{t}}}" if v is not None and best[i] is not None and abs(v - best[i]) < 1e-12 else t
                for i, (v, t) in enumerate(row)]
        lines.append(name.replace("_", r"\_") + " & " + " & ".join(text) + r" \\")
    lines += [r"\bottomrule", r"\end{tabular}",
              "% Test accuracy per type (95% Jeffreys interval below) and BLA at each operating point chosen on",
              "% validation cases; best per column in bold. Needs \\usepackage{booktabs,makecell}."]
    return "\n".join(lines) + "\n"
