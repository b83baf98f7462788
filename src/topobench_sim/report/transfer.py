"""`topobench transfer RUN_A RUN_B`: does what a mapper scored on A's cases hold on B's (say: tuned
on synthetic data, run on a robot)? For every mapper of both runs, at BLA_max and L_A.O.@90, each
run at its own operating points and A's thresholds applied to B's test cases, accuracy in bins of
measured ambiguity (or of one difficulty factor, `--bin-by`) side by side with a verdict per bin, the share of bins that agree and Kendall's
τ-b between the mappers' orderings (scoring/transfer.py); written as transfer.json, transfer.md
and transfer.png."""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import Sequence

import numpy as np

from topobench_sim.errors import InputError
from topobench_sim.io.results import Results, load_predictions, read_results
from topobench_sim.records import CASE_TYPES, REVISIT_TYPES, Case, MeasureParams
from topobench_sim.scoring.bins import AMBIGUITY, Edges, binning_edges, case_value
from topobench_sim.scoring.success import success_matrix
from topobench_sim.report.tables import _md
from topobench_sim.scoring.transfer import A_ON_B, OWN, POINTS, Comparison, Scored, Transfer, compare_bins

POINT_LABELS = {"bla_max": "BLA_max", "ao@0.90": "L_A.O.@90"}
MODE_LABELS = {OWN: "each run at its own operating points", A_ON_B: "A's thresholds applied to B's cases"}
TRANSFER_SCHEMA = 1


@dataclass(frozen=True)
class RunCases:
    """A run folder with the test cases of its splits, their success radii and its typing model family."""

    path: Path
    results: Results
    cases: tuple[Case, ...]
    d: np.ndarray
    family: str
    measure: MeasureParams
    note: str | None = None   # how the cases were re-typed, when they were

    @property
    def name(self) -> str:
        """The run folder's name."""
        return self.path.name


def read_run_cases(run: Path) -> RunCases:
    """A run, its splits' test cases and the one typing model family they share (else an error)."""
    from topobench_sim.io.split import read_split
    from topobench_sim.io.manifest import model_family

    run = Path(run)
    res = read_results(run)
    splits = [read_split(Path(p)) for p in res.params.get("splits", [])]
    if not splits:
        raise InputError(run / "results.json", "names no split", "evaluate the run again")
    families = sorted({model_family(s.params.model) for s in splits})
    if len(families) > 1:
        raise InputError(run, f"its splits were typed with different models ({', '.join(families)})",
                         "compare runs whose splits share one typing model")
    cases = tuple(c for s in splits for c in s.cases if c.role == "test")
    d = np.array([s.params.d for s in splits for c in s.cases if c.role == "test"])
    return RunCases(run, res, cases, d, families[0], splits[0].params.measure)


def _remeasured_extent(case: Case, src, measure: MeasureParams, route) -> Case:
    """A re-typed case with its aliased extent measured again under the new descriptors (`src`); its
    factors dropped where a revisit's routes cannot be measured (its worlds not rebuilt)."""
    from topobench_sim.ambiguity.factors import case_extent

    if case.factors is None:
        return case
    if case.is_revisit and route is None:
        return replace(case, factors=None)
    return replace(case, factors=replace(case.factors, aliased_extent=case_extent(case, src, measure, route)))


def retyped(run: RunCases, family: str, progress: bool = True) -> RunCases:
    """The run with its test cases re-typed by another model family (fitted on the split's own training
    or map traversals): types, S⁻, r and the aliased extent measured again by the window kernel;
    windows that are no case under it are left out."""
    from topobench_sim.ambiguity.factors import FactorSources
    from topobench_sim.ambiguity.rederive import rederive
    from topobench_sim.check import SplitRoutes
    from topobench_sim.io.descriptors import read_descriptors
    from topobench_sim.io.split import read_split
    from topobench_sim.io.split_view import case_traversals, factor_sources, traversal_poses
    from topobench_sim.vpr.registry import name_of
    from topobench_sim.vpr.split_models import prepare_split_model
    from topobench_sim.vpr.vlad import KIND

    base, _, kind = family.partition("+")
    if kind not in ("", "pw") and not kind.startswith(KIND):
        raise InputError(family, f"cannot re-type with a {kind} whitening",
                         "re-type with a PCA-whitened (pw) or a VLAD model")
    name = name_of(base)
    kept, d, dropped = [], [], 0
    for p in run.results.params["splits"]:
        split = read_split(Path(p))
        model_id, root = prepare_split_model(Path(p), name, progress)
        names = case_traversals(split)
        desc = {n: read_descriptors(root, model_id, n)[0] for n in names}
        poses = traversal_poses(Path(p), names)
        src = factor_sources(Path(p), names, split.params.model) if any(c.factors for c in split.cases) else None
        src = src and FactorSources(src.poses, src.travelled, desc, src.conditions)  # the new model's descriptors
        routes = SplitRoutes(Path(p), split) if src is not None else None
        for c in split.cases:
            if c.role != "test":
                continue
            v = rederive(c, poses, desc, split.params.measure)
            if v.type is None or (v.type in REVISIT_TYPES) != c.is_revisit:
                dropped += 1
                continue
            m = v.measure
            c = replace(c, type=v.type, s_plus=m.s_plus, s_minus=m.s_minus, ratio=m.ratio)
            kept.append(c if src is None else _remeasured_extent(c, src, split.params.measure, routes.for_case(c)))
            d.append(split.params.d)
    note = f"B's test cases re-typed with {name} ({family}): {len(kept)} kept, {dropped} no case under it"
    return replace(run, cases=tuple(kept), d=np.array(d), family=family, note=note)


def _scored(run: RunCases, mapper: str, tau: float, by: str = AMBIGUITY) -> tuple[Scored, float]:
    """A run's test cases at the grid threshold nearest `tau` for one mapper, valued by `by` (ambiguity or
    a factor), and that threshold."""
    p = load_predictions(run.path, mapper)
    ti = int(np.argmin(np.abs(p.taus - tau)))
    index = {cid: i for i, cid in enumerate(p.case_ids)}
    missing = [c.id for c in run.cases if c.id not in index]
    if missing:
        raise InputError(run.path / "predictions" / f"{mapper}.npz", f"no prediction for case {missing[0]}",
                         "evaluate the run again")
    pred = p.pred[[index[c.id] for c in run.cases], ti:ti + 1]
    ok = success_matrix(pred, list(run.cases), run.d)[:, 0] if run.cases else np.zeros(0, bool)
    types = np.array([CASE_TYPES.index(c.type) for c in run.cases], dtype=np.int64)
    values = np.array([case_value(c, by) for c in run.cases], dtype=float)  # undefined: NaN
    return Scored(types, values, ok), float(p.taus[ti])


def _point(doc: dict, point: str) -> tuple[float | None, str | None]:
    op = (doc.get("operating_points") or {}).get(point) or {}
    return op.get("tau"), op.get("note")


def compare_runs(a: RunCases, b: RunCases, edges: Edges) -> Transfer:
    """Every comparison of the mappers both runs scored (scoring/transfer.py), with a line for each
    that could not be made."""
    common = [m for m in a.results.mappers if m in b.results.mappers]
    if not common:
        raise InputError(b.path, f"no mapper in common with {a.path} ({', '.join(a.results.mappers)} against "
                         f"{', '.join(b.results.mappers)})", "evaluate both runs with the same suite")
    comparisons, missing = [], {}
    for m in common:
        for point in POINTS:
            tau_a, why_a = _point(a.results.mappers[m], point)
            if tau_a is None:
                missing.setdefault(f"A's {POINT_LABELS[point]} is undefined ({why_a}): no comparison at it", []).append(m)
                continue
            sa, tau_a = _scored(a, m, tau_a, edges.by)
            sb, tau_b = _scored(b, m, tau_a, edges.by)
            comparisons.append(Comparison(m, point, A_ON_B, tau_a, tau_b, sa.figures(), sb.figures(),
                                          compare_bins(sa, sb, edges)))
            own_b, why_b = _point(b.results.mappers[m], point)
            if own_b is None:
                missing.setdefault(f"B's {POINT_LABELS[point]} is undefined ({why_b}): only A's thresholds on B",
                                   []).append(m)
                continue
            sb, own_b = _scored(b, m, own_b, edges.by)
            comparisons.append(Comparison(m, point, OWN, tau_a, own_b, sa.figures(), sb.figures(),
                                          compare_bins(sa, sb, edges)))
    if not comparisons:
        why = next(iter(missing), "")
        raise InputError(a.path, f"no mapper in common has an operating point on A: {why.split(': no comparison')[0]}",
                         "A needs validation cases of every type (its thresholds are applied to B)")
    if not any(r.a.n and r.b.n for c in comparisons for r in c.bins):
        why = f" ({b.note})" if b.note else ""
        what = "ambiguity bin" if edges.by == AMBIGUITY else f"bin of {edges.by}"
        raise InputError(b.path, f"no {what} holds test cases of both {a.name} and {b.name}{why}",
                         "check the runs' test cases and the bin edges (--r-edges, --s-edges, --edges)")
    notes = [n for n in (a.note, b.note) if n] + [f"{', '.join(ms)}: {why}" for why, ms in missing.items()]
    return Transfer(str(a.path), str(b.path), edges, tuple(comparisons), tuple(notes))


def transfer(run_a: Path, run_b: Path, *, edges: Edges | None = None, retype: bool = False,
             progress: bool = True, by: str = AMBIGUITY) -> Transfer:
    """Compare two runs (the Python API of `topobench transfer`), in bins of measured ambiguity or of the
    numeric factor `by` (given `edges` or its defaults). Both runs' splits must be typed by one model
    family (else refused; `retype` re-types B's test cases with A's model instead)."""
    a, b = read_run_cases(Path(run_a)), read_run_cases(Path(run_b))
    edges = edges or binning_edges(by, a.measure)
    if edges.by != AMBIGUITY:
        for run in (a, b):
            if any(c.factors is None for c in run.cases):
                raise InputError(run.path, "its splits store no difficulty factors (schema 2)",
                                 "regenerate the split with this topobench, or bin by ambiguity")
    if a.family != b.family:
        if not retype:
            raise InputError(b.path, f"its splits were typed with {b.family}, those of {a.path} with {a.family}",
                             "pass --retype to re-type B's cases with A's model")
        b = retyped(b, a.family, progress)
    return compare_runs(a, b, edges)


def _cell(rate) -> str:
    ci = rate.ci
    return f"{rate.k}/{rate.n}" + (f" [{ci[0]:.3f}, {ci[1]:.3f}]" if ci else "")


def _tau(x: float | None) -> str:
    return "—" if x is None else f"{x:+.3f}"


def transfer_markdown(t: Transfer) -> str:
    """Per operating point, one row per mapper and bin: A, B at A's threshold and B at its own, with
    verdicts; then the agreement shares and Kendall's τ-b; then the notes."""
    what = ("measured ambiguity (r = S⁻/S⁺ for revisits, S⁻ for A.O.)" if t.edges.by == AMBIGUITY
            else f"{t.edges.by} (revisits and A.O. apart; docs/protocol.md, \"Why is a case hard?\")")
    out = [f"# Transfer: A = {t.run_a}, B = {t.run_b}\n",
           f"Test cases in bins of {what}, k/n with 95% "
           f"Jeffreys intervals. Verdict: agree (intervals overlap), differ, or too few (n < 5 in either run)."]
    for point in POINTS:
        rows = []
        for c in t.select(A_ON_B, point):
            own = {(r.measure, r.label): r for o in t.select(OWN, point) if o.mapper == c.mapper for r in o.bins}
            for r in c.bins:
                o = own.get((r.measure, r.label))
                rows.append([c.mapper, r.measure, r.label, _cell(r.a), _cell(r.b), r.verdict,
                             _cell(o.b) if o else "—", o.verdict if o else "—"])
        if rows:
            out.append(f"\n## {POINT_LABELS[point]}\n")
            out.append(_md(["mapper", "by", "bin", "A", "B at A's τ", "verdict", "B at B's τ", "verdict"], rows))
    out.append("\n## Summary\n")
    out.append(summary_markdown(t))
    if t.notes:
        out.append("\n## Notes\n")
        out += [f"- {n}" for n in t.notes]
    return "\n".join(out) + "\n"


def summary_markdown(t: Transfer) -> str:
    """Per mode and operating point: bins that agree, differ or are too few, the share that agree, and
    Kendall's τ-b of the mappers' orderings by BLA and by each type's accuracy."""
    rows = []
    for mode, per in t.summary().items():
        for point in POINTS:
            if point not in per:
                continue
            ag, kd = per[point]["agreement"], per[point]["kendall"]
            share = "—" if ag["share"] is None else f"{ag['share']:.0%}"
            rows.append([MODE_LABELS[mode], POINT_LABELS[point], f"{ag['agree']} / {ag['differ']} / {ag['too few']}",
                         share] + [_tau(kd[k]["tau"]) + (f" ({kd[k]['mappers']})" if kd[k]["tau"] is not None else "")
                                   for k in ("BLA",) + CASE_TYPES])
    return _md(["mode", "point", "bins agree / differ / too few", "share agreeing", "τ by BLA"]
               + [f"τ by {k}" for k in CASE_TYPES], rows) + "\n\nτ: Kendall's τ-b (with ties) between A's and B's " \
        "ordering of the mappers (how many mappers in brackets); — where a run leaves it undefined."


def transfer_figure(t: Transfer, path: Path, formats: Sequence[str] = ("png",)) -> list[Path]:
    """The figure of `transfer_plot`, saved at `path` in each of `formats`."""
    from topobench_sim.report.plots import save_figure

    return save_figure(transfer_plot(t), path, formats)


def transfer_plot(t: Transfer):
    """Accuracy against measured ambiguity (or the factor binned by), one row per mapper, columns
    revisits (r) and A.O. (S⁻) at each operating point — for a factor, the groups it has bins of: A, B
    at A's threshold and B at its own, 95% intervals as bands; the legend below the panels."""
    from topobench_sim.report.plots import _pyplot, legend_below, unique_entries
    from topobench_sim.scoring.bins import NOVEL, REVISIT, bin_label

    plt = _pyplot()
    mappers = list(dict.fromkeys(c.mapper for c in t.comparisons))
    groups = [g for g in (REVISIT, NOVEL) if t.edges.by == AMBIGUITY or any(r.group == g for c in t.comparisons
                                                                         for r in c.bins)] or [REVISIT]
    cols = [(p, m) for p in POINTS for m in groups]
    fig, axes = plt.subplots(len(mappers), len(cols), figsize=(3.3 * len(cols), 2.4 * len(mappers) + 0.6),
                             squeeze=False, sharey=True, layout="constrained")
    series = (("A", A_ON_B, "a", "C0"), ("B at A's τ", A_ON_B, "b", "C3"), ("B at B's τ", OWN, "b", "C2"))
    for i, mapper in enumerate(mappers):
        for j, (point, measure) in enumerate(cols):
            ax = axes[i][j]
            e = t.edges.of(measure)
            x = np.arange(len(e) - 1)
            for n, (label, mode, side, colour) in enumerate(series):
                c = next((c for c in t.select(mode, point) if c.mapper == mapper), None)
                if c is None:
                    continue
                y, lo, hi = (np.full(len(x), np.nan) for _ in range(3))
                for r in c.bins:
                    rate = getattr(r, side)
                    if r.group == measure and rate.n:
                        k = int(np.searchsorted(e, r.low))
                        y[k], (lo[k], hi[k]) = rate.rate, rate.ci
                dx = x + 0.22 * (n - 1)
                ax.bar(dx, hi - lo, bottom=lo, width=0.2, color=colour, alpha=0.25, lw=0)  # the 95% interval
                ax.plot(dx, y, marker="o", ms=3, lw=1.0, color=colour, label=label)
            ax.set_xticks(x, [bin_label(e[k], e[k + 1], k == len(e) - 2) for k in x], fontsize=6, rotation=30)
            ax.set_ylim(-0.02, 1.02)
            ax.grid(alpha=0.3)
            if i == 0:
                by = ({REVISIT: "revisits by r", NOVEL: "A.O. by S⁻"}[measure] if t.edges.by == AMBIGUITY
                      else t.edges.name(measure))
                ax.set_title(f"{POINT_LABELS[point]}: {by}", fontsize=9)
            if j == 0:
                ax.set_ylabel(f"{mapper}\ntest accuracy", fontsize=8)
    fig.suptitle(f"A = {Path(t.run_a).name}, B = {Path(t.run_b).name}", fontsize=10)
    legend_below(fig, *unique_entries(axes))
    return fig


def write_transfer(t: Transfer, out: Path, force: bool = False, formats: Sequence[str] = ("png",)) -> Path:
    """The transfer folder: transfer.json (schema version, edges, summary, every comparison, notes),
    transfer.md and the figure."""
    from topobench_sim.io.atomic import staged_dir

    with staged_dir(out, force) as tmp:
        _write_files(t, tmp, formats)
    return Path(out)


def _write_files(t: Transfer, folder: Path, formats: Sequence[str]) -> None:
    from topobench_sim.io.atomic import dumps_json

    (folder / "transfer.json").write_text(dumps_json({"schema_version": TRANSFER_SCHEMA, **t.to_json()}),
                                          encoding="utf-8")
    (folder / "transfer.md").write_text(transfer_markdown(t), encoding="utf-8")
    transfer_figure(t, folder / "transfer.png", formats)


def transfer_section(run_a: Path, run_b: Path, folder: Path, formats: Sequence[str] = ("png",)) -> str:
    """The report page's section "Transfer": the summary and figure of A → B, written beside the page
    as transfer.md, transfer.json and transfer.png — or the one line saying why there is none."""
    import html

    from topobench_sim.report.page import inline_png, markdown_html

    head = f"<h2>Transfer: {html.escape(Path(run_a).name)} → {html.escape(Path(run_b).name)}</h2>"
    try:
        t = transfer(run_a, run_b, progress=False)
    except InputError as exc:
        return head + f"<p>No transfer: {html.escape(str(exc))}. (topobench transfer has --retype and bin edges.)</p>"
    _write_files(t, folder, formats)
    notes = "".join(f"<li>{html.escape(n)}</li>" for n in t.notes)
    return (head + "<p>Test cases in bins of measured ambiguity, each mapper at A's thresholds and (where B defines "
            "them) at B's own; every bin in transfer.md.</p>" + markdown_html(summary_markdown(t))
            + (f"<ul>{notes}</ul>" if notes else "") + inline_png(folder / "transfer.png"))
