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
    """A scored file as markdown: headline, then (for sweeps) operating points — with each type's best
    over the sweep where a point is undefined — and, unless `sweep` is False (what `topobench score`
    prints), the per-τ table."""
    parts = []
    if summary.headline is not None:
        parts.append(f"## Accuracy per type ({summary.headline_source})\n\n" + figures_table(summary.headline))
    if summary.operating_points:
        parts.append("## Operating points (chosen on val, applied to test)\n\n" + operating_points_table(summary))
        best = best_over_sweep_markdown({"this file": summary.to_json()}, level="##")
        if best:
            parts.append(best.strip("\n"))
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
        why = why or _undefined_note(doc)
    if len(set(counts.values())) > 1:
        cases = "; ".join(f"{run} {text}" for run, text in counts.items())
    else:
        cases = next(iter(counts.values()), ", ".join(f"{t} 0" for t in CASE_TYPES))
    best = best_over_sweep_markdown(mappers)
    note = ("\n\nTest cases: " + cases +
            ". Operating points chosen on validation cases; * = no threshold within 0.03 of ρ (fallback)."
            + (f" Undefined operating points (—): {why}." if why else "")
            + (" Each type's best over the τ sweep is given below instead." if best else "") + "\n")
    return _md(header, rows) + note + best


def undefined_points(doc: dict) -> list[str]:
    """The operating points of a mapper document (results.json) that are undefined (no τ)."""
    return [k for k, _ in _TABLE_OPS if ((doc.get("operating_points") or {}).get(k) or {}).get("tau") is None]


def best_over_sweep(doc: dict) -> dict[str, dict | None]:
    """Per type, the best test accuracy over a mapper document's stored τ sweep: that threshold's Rate
    ({k, n, rate, ci}) plus its "tau", ties to the smallest τ; None for a type without test cases.
    Chosen on the test cases, each type on its own: what a mapper can reach, not an operating point."""
    best: dict[str, dict | None] = {}
    for t in CASE_TYPES:
        top = None
        for row in doc.get("sweep") or []:
            r = row["test"]["types"][t]
            if not r["n"]:
                continue
            better = top is None or r["k"] * top["n"] > top["k"] * r["n"]  # exact: counts, not floats
            tie = top is not None and r["k"] * top["n"] == top["k"] * r["n"] and row["tau"] < top["tau"]
            if better or tie:
                top = {**r, "tau": row["tau"]}
        best[t] = top
    return best


def _missing_val(doc: dict) -> str:
    """Why a mapper document's operating points are undefined: the types without validation cases."""
    sweep = doc.get("sweep") or []
    missing = [t for t in CASE_TYPES if sweep and not sweep[0]["val"]["types"][t]["n"]]
    if missing:
        return f"no {', '.join(missing)} validation cases"
    return _undefined_note(doc) or "undefined"


def _undefined_note(doc: dict) -> str:
    """The note of a mapper document's first undefined operating point that has one, in the document's
    order of points (never a set's: the same run must give the same table bytes), or ""."""
    return next((op["note"] for op in doc["operating_points"].values()
                 if op and op.get("tau") is None and op.get("note")), "")


def _needs_best(mappers: dict) -> dict[str, dict]:
    """The mapper documents with a sweep and an undefined operating point, each type's best over it."""
    return {name: best_over_sweep(doc) for name, doc in mappers.items() if doc.get("sweep") and undefined_points(doc)}


def _best_reason(mappers: dict, names) -> str:
    """The reason the operating points are undefined, per run when the runs differ."""
    why = {}
    for name in names:
        why.setdefault(name.split("@", 1)[1] if "@" in name else "", _missing_val(mappers[name]))
    if len(set(why.values())) == 1:
        return next(iter(why.values()))
    return "; ".join(f"{run}: {text}" for run, text in why.items())


def _best_cell(r: dict | None) -> str:
    if r is None:
        return "—"
    lo, hi = r["ci"]
    return f"{r['rate']:.3f} [{lo:.3f}, {hi:.3f}] @ {r['tau']:.3g}"


def best_over_sweep_markdown(mappers: dict, level: str = "###") -> str:
    """For the mappers whose operating points are undefined (a split without A.O. validation cases, say),
    each type's best test accuracy over the τ sweep as `rate [lo, hi] @ τ`, marked as such; "" when
    every operating point is defined. No BLA: it stays undefined (docs/protocol.md)."""
    best = _needs_best(mappers)
    if not best:
        return ""
    rows = [[name] + [_best_cell(b[t]) for t in CASE_TYPES] for name, b in best.items()]
    return (f"\n{level} Best over the τ sweep (no operating point: {_best_reason(mappers, best)})\n\n"
            "Each type's best test accuracy over the τ sweep, its 95% Jeffreys interval and the smallest τ that "
            "reaches it (rate [lo, hi] @ τ; — = no test cases of the type). Every type is maximised on its own, "
            "on the test cases: what the mapper can reach, not an operating point; no BLA, which needs all three "
            "types.\n\n" + _md(["method"] + list(CASE_TYPES), rows) + "\n")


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
    return "\n".join(lines + _best_latex(mappers)) + "\n"


def _best_latex(mappers: dict) -> list[str]:
    """The best-over-the-sweep block as a second tabular (lines), or none when every point is defined."""
    best = _needs_best(mappers)
    if not best:
        return []

    def cell(r: dict | None) -> str:
        if r is None:
            return "--"
        lo, hi = r["ci"]
        return rf"\makecell{{{r['rate']:.3f}\\ \scriptsize[{lo:.2f}, {hi:.2f}]\\ \scriptsize$\tau = {r['tau']:.3g}$}}"

    lines = [r"\par\medskip", r"\begin{tabular}{lccc}", r"\toprule",
             rf" & \multicolumn{{3}}{{c}}{{Best over the $\tau$ sweep (no operating point: "
             rf"{_best_reason(mappers, best)})}} \\", r"Method & A+P & P.O. & A.O. \\", r"\midrule"]
    lines += [name.replace("_", r"\_") + " & " + " & ".join(cell(b[t]) for t in CASE_TYPES) + r" \\"
              for name, b in best.items()]
    return lines + [r"\bottomrule", r"\end{tabular}",
                    "% Each type's best test accuracy over the tau sweep (95% Jeffreys interval, smallest tau that",
                    "% reaches it), chosen on the test cases: not an operating point, and no BLA (it needs all types)."]
