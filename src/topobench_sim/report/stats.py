"""Dataset statistics: the paper's dataset table (environments, setting, cases per type), the
distribution of measured ambiguity per type and of the difficulty factors, as Markdown and plots."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from topobench_sim.records import CASE_TYPES, Case
from topobench_sim.report.plots import _pyplot, legend_below, save_figure, unique_entries
from topobench_sim.report.tables import _md


def dataset_table(splits: Sequence[tuple[str, str, Sequence[Case]]]) -> str:
    """One row per split and environment, then totals: setting, cases per type, variants, validation share."""
    rows = []
    totals = {t: 0 for t in CASE_TYPES}
    envs = set()
    for name, setting, cases in splits:
        for env in sorted({c.env for c in cases}):
            sub = [c for c in cases if c.env == env]
            envs.add((name, env))
            counts = [sum(c.type == t for c in sub) for t in CASE_TYPES]
            for t, k in zip(CASE_TYPES, counts):
                totals[t] += k
            rows.append([name, env, setting] + [str(k) for k in counts] + [str(len(sub)),
                        f"{sum(c.variant == 'loop' for c in sub)}/{sum(c.variant == 'kidnapped' for c in sub)}",
                        str(sum(c.role == "val" for c in sub))])
    rows.append(["**all**", f"{len(envs)} environments", ""] + [f"**{totals[t]}**" for t in CASE_TYPES]
                + [f"**{sum(totals.values())}**", "", ""])
    return _md(["split", "environment", "setting"] + list(CASE_TYPES) + ["cases", "loop/kidnapped", "val"], rows)


def roles_table(splits: Sequence[tuple[str, Sequence[Case]]]) -> str:
    """Validation and test cases per type of each split: operating points are chosen on the first."""
    from topobench_sim.ambiguity.roles import role_counts

    rows = [[name, role] + [str(by_type[t]) for t in CASE_TYPES]
            for name, cases in splits for role, by_type in role_counts(cases).items()]
    return _md(["split", "role"] + list(CASE_TYPES), rows)


def _quantiles(values: list[float]) -> str:
    if not values:
        return "—"
    q = np.quantile(values, [0.0, 0.25, 0.5, 0.75, 1.0])
    return " / ".join(f"{v:.2f}" for v in q)


def ratio_table(cases: Sequence[Case]) -> str:
    """Per type: how many cases and the min/quartiles/max of the measure that defines the type."""
    rows = []
    for t in CASE_TYPES:
        sub = [c for c in cases if c.type == t]
        vals = [c.s_minus for c in sub if c.s_minus is not None] if t == "A.O." else \
            [c.ratio for c in sub if c.ratio is not None]
        rows.append([t, "S⁻" if t == "A.O." else "r = S⁻/S⁺", str(len(sub)), _quantiles(vals)])
    return _md(["type", "measure", "cases", "min / q1 / median / q3 / max"], rows)


def ratio_histograms(splits: dict[str, Sequence[Case]], path: Path, formats=("png",)) -> list[Path]:
    """The figure of `ratio_figure`, saved at `path` in each of `formats`."""
    return save_figure(ratio_figure(splits), path, formats)


def ratio_figure(splits: dict[str, Sequence[Case]]):
    """Histograms of r (revisits) and S⁻ (novel) per type, all splits overlaid (one colour per split,
    named in one legend below the panels; each panel's title counts the cases of every split)."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.2), layout="constrained")
    for ax, t in zip(axes, CASE_TYPES):
        counts = []
        for i, (name, cases) in enumerate(splits.items()):
            vals = [c.s_minus if t == "A.O." else c.ratio for c in cases if c.type == t]
            vals = [v for v in vals if v is not None]
            counts.append(str(len(vals)))
            if vals:
                ax.hist(vals, bins=20, alpha=0.6, color=f"C{i % 10}", label=name)
        ax.set_title(f"{t} ({' / '.join(counts)} cases)", fontsize=9)
        ax.set_xlabel("S⁻" if t == "A.O." else "r = S⁻ / S⁺")
        ax.axvline(0.35 if t == "A.O." else 0.9, color="k", lw=0.8, ls="--")
    axes[0].set_ylabel("cases")
    legend_below(fig, *unique_entries(axes))
    return fig


def _band(lo: float, hi: float | None) -> str:
    return f"[{lo:g}, {hi:g}]" if hi is not None else f"≥ {lo:g}"


def windows_table(report: dict) -> str:
    """How many candidate windows ended where: kept as a type, or not a case and why (DESIGN §3)."""
    kinds = report.get("kinds", {})
    rows = [[k, str(v)] for k, v in report.get("windows", {}).items()]
    head = (", ".join(f"{k} {v}" for k, v in kinds.items()) + "\n\n") if kinds else ""
    return head + _md(["outcome", "windows"], rows)


def fragile_summary(report: dict) -> str | None:
    """One sentence on the fragile windows and kept cases of a generation report (None when it counts
    none): those whose measured value lies within the drift tolerance of a threshold."""
    fr = report.get("fragile")
    if fr is None:
        return None
    judged, kept = sum(report["windows"].values()), sum(report.get("achieved", {}).values())
    cases, windows = fr["cases"], fr["windows"]
    which = ", ".join(f"{k} {v}" for k, v in windows.items() if k != "any")
    return (f"fragile: {len(cases)} of {kept} cases" + (f" ({', '.join(sorted(cases))})" if cases else "")
            + f" and {windows.get('any', 0)} of {judged} judged windows" + (f" ({which})" if which else "")
            + f" lie within {fr['tolerance']['score']:g} of a threshold (T2, α, τ_a or a band edge)")


def _round_worlds(r: dict) -> str:
    """A round's worlds as the rounds table shows them: a round of test sessions says whose worlds they
    are, and how many scenes it drove through where it took fewer than all."""
    if "worlds_of" not in r:
        return str(r["worlds"])
    scenes = f"; in {r['scenes']} scene" + ("s" if r["scenes"] > 1 else "") if "scenes" in r else ""
    return f"{r['worlds']} (round 0's, again{scenes})"


def generation_markdown(name: str, report: dict, cases: Sequence[Case]) -> str:
    """Achieved vs target counts per role, the rounds that were needed, every judged window by outcome,
    and the ratio distribution."""
    by_role = report.get("by_role", {})
    rows = [[t, str(report["target"][t]), str(report["achieved"][t]),
             " / ".join(str(by_role[r][t]) for r in ("val", "test")) if by_role else "",
             _band(*report["bands"][t])] for t in CASE_TYPES]
    rounds = [[str(r["round"]), r["twins"], _round_worlds(r), str(r.get("frames", "")),
               f"{r['revisited']:.2f}" if "revisited" in r else "", ", ".join(r["conditions"]),
               str(r["candidates"]), str(r["in_band"]),
               ", ".join(f"{t} {k}" for t, k in r["predicted"].items()) if r.get("predicted") else "—",
               ", ".join(f"{t} {k}" for t, k in r["kept"].items())] for r in report["rounds"]]
    frames = sum(r.get("frames", 0) for r in report["rounds"])
    per_frame = (f"\n\n{sum(report['achieved'].values())} cases from {frames} rendered test and map frames: "
                 f"{sum(report['achieved'].values()) / frames:.3f} cases per frame." if frames else "")
    return (f"# Generation of {name}\n\n" + _md(["type", "target", "achieved", "val / test", "band"], rows)
            + f"\n\nRoles per {report.get('role_unit', 'environment')}. Variants: "
            + ", ".join(f"{k} {v}" for k, v in report["by_variant"].items())
            + ".\n\n## Windows judged (every round)\n\n" + windows_table(report)
            + (f"\n\nF{fragile_summary(report)[1:]}: another host's last bits could decide them the other way "
               "(docs/protocol.md, \"Reproducing a split\")." if report.get("fragile") else "")
            + "\n\n## Rounds\n\n"
            + _md(["round", "twins", "worlds", "frames", "map revisited", "test conditions", "windows", "eligible",
                   "predicted", "kept"], rounds)
            + per_frame
            + (" Map revisited: the share of its mapped regions a world's test tour drives through (1 once every "
               "A.O. quota is filled: the unmapped wing is skipped)." if any("revisited" in r for r in report["rounds"]) else "")
            + (" A round with a prediction had only the worlds the earlier rounds' yields said its open quotas "
               "need (docs/generation.md, \"Aiming\")." if any(r.get("predicted") for r in report["rounds"]) else "")
            + (" Round 0's, again: a test session through worlds round 0 built, under a test condition each world "
               "has not had while the recipe has one left; their maps were not rendered again, and its frames are "
               "its test tours'." if any("worlds_of" in r for r in report["rounds"]) else "")
            + "\n\n## Measured ambiguity\n\n" + ratio_table(cases) + "\n\n![ratios](ratios.png)\n"
            + (match_markdown(report["match"]) if "match" in report else ""))


def match_markdown(match: dict) -> str:
    """The bands of a split calibrated to a reference (`generate --match`): requested against achieved
    cases per band, and every band that could not be filled."""
    rows = [[b["type"], f"[{b['low']:.3f}, {b['high']:.3f}{']' if b['closed'] else ')'}", str(b["requested"]),
             str(b["achieved"])] for b in match["strata"]]
    unfilled = "".join(f"- {line}\n" for line in match["unfilled"]) or "Every band is filled.\n"
    return (f"\n## Calibrated to {match['split']}\n\n{match['bands']} quantile bands per type of the reference's "
            f"r (revisits) or S⁻ (A.O.), counts in its proportions (reference cases: "
            + ", ".join(f"{t} {n}" for t, n in match["cases"].items()) + "); a type it lacks keeps the recipe's "
            "count and band.\n\n" + _md(["type", "band", "requested", "achieved"], rows) + "\n\n" + unfilled
            + "\n![requested against achieved](match.png)\n" + _recognition_markdown(match))


def _recognition_markdown(match: dict) -> str:
    """The revisits' S⁺ (min, quartiles, max) in the reference and in the matched split, side by side."""
    ref, ours = match.get("s_plus", {}), match.get("s_plus_achieved", {})
    if not ref:
        return ""

    def five(q: list[float] | None) -> str:
        return " / ".join(f"{v:.2f}" for v in q) if q else "—"

    rows = [[t, five(ref.get(t)), five(ours.get(t))] for t in CASE_TYPES if t in ref or t in ours]
    return ("\nHow recognisable the revisits' true places are (S⁺: min / q1 / median / q3 / max). The bands match "
            "r, not S⁺: where this split's are far higher than the reference's, thresholds chosen on it refuse the "
            "reference's revisits.\n\n" + _md(["type", "reference", "this split"], rows) + "\n")


def match_histograms(strata: Sequence[dict], path: Path, formats=("png",)) -> list[Path]:
    """Requested against achieved cases per band of each calibrated type, as bars (legend below)."""
    plt = _pyplot()
    types = [t for t in CASE_TYPES if any(b["type"] == t for b in strata)]
    fig, axes = plt.subplots(1, len(types), figsize=(3.8 * len(types), 3.0), squeeze=False, layout="constrained")
    for ax, t in zip(axes[0], types):
        bands = [b for b in strata if b["type"] == t]
        x = np.arange(len(bands))
        ax.bar(x - 0.2, [b["requested"] for b in bands], 0.4, label="requested", color="0.6")
        ax.bar(x + 0.2, [b["achieved"] for b in bands], 0.4, label="achieved", color="C0")
        ax.set_xticks(x, [f"{b['low']:.2f}–{b['high']:.2f}" for b in bands], fontsize=7, rotation=30)
        ax.set_title(f"{t} by {'S⁻' if t == 'A.O.' else 'r'}", fontsize=9)
        ax.set_ylabel("cases")
    legend_below(fig, *unique_entries(axes))
    return save_figure(fig, path, formats)


def agreement_markdown(confusion: np.ndarray, typing_model: str, other_model: str) -> str:
    """The type confusion of a split under a second model, and the share of cases whose type holds."""
    from topobench_sim.ambiguity.rederive import AGREEMENT_COLUMNS

    rows = [[t] + [str(int(v)) for v in confusion[i]] + [f"{confusion[i, i] / max(1, confusion[i].sum()):.0%}"]
            for i, t in enumerate(CASE_TYPES)]
    held = int(np.trace(confusion[:, :3]))
    total = int(confusion.sum())
    return (f"Typed with `{typing_model}` (rows), re-typed with `{other_model}` (columns):\n\n"
            + _md(["type"] + list(AGREEMENT_COLUMNS) + ["holds"], rows)
            + f"\n\nThe type holds for {held} of {total} cases ({held / max(1, total):.0%}).")


def split_stats(split_dirs: Sequence[Path], agreement: str | None = None, progress: bool = True) -> tuple[str, dict]:
    """The statistics page of one or more splits: cases per environment and type, the measured
    ambiguity, every judged window by outcome (from each split's generation report), and with
    `agreement` the type confusion under that second model. Returns (Markdown, {split name: (cases,
    measurement constants)})."""
    from topobench_sim.io.generation_report import read_generation_report
    from topobench_sim.io.split import read_split

    splits = [(Path(p), read_split(p)) for p in split_dirs]
    table = dataset_table([(s.params.name, s.recipe.get("setting", "indoor"), s.cases) for _, s in splits])
    reports = [(s, read_generation_report(path)) for path, s in splits]
    notes = "".join(f"\n{s.params.name}: {n}\n" for s, rep in reports if rep for n in rep.details.get("validation", []))
    from topobench_sim.report.factors import factor_table

    text = (f"## Cases\n\n{table}\n\n## Roles\n\n{roles_table([(s.params.name, s.cases) for _, s in splits])}\n{notes}"
            f"\n## Measured ambiguity\n\n{ratio_table([c for _, s in splits for c in s.cases])}\n"
            f"\n## Difficulty factors\n\n{factor_table([(s.params.name, s.cases) for _, s in splits])}\n")
    for s, rep in reports:
        if rep is not None:
            text += f"\n## Windows of {s.params.name}\n\n{windows_table(rep.to_json())}\n"
    if agreement is not None:
        from topobench_sim.ambiguity.rederive import type_confusion
        from topobench_sim.io.descriptors import read_descriptors
        from topobench_sim.io.split_view import case_traversals, traversal_poses
        from topobench_sim.vpr.split_models import prepare_split_model

        for path, s in splits:
            model_id, root = prepare_split_model(path, agreement, progress)
            names = case_traversals(s)
            desc = {n: read_descriptors(root, model_id, n)[0] for n in names}
            conf = type_confusion(s.cases, traversal_poses(path, names), desc, s.params.measure)
            text += f"\n## Type agreement of {s.params.name}\n\n{agreement_markdown(conf, s.params.model, model_id)}\n"
    return text, {s.params.name: (s.cases, s.params.measure) for _, s in splits}


def write_stats(split_dirs: Sequence[Path], out: Path | None, agreement: str | None = None, force: bool = False,
                progress: bool = True, formats=("png",)) -> str:
    """The statistics page (see `split_stats`), and with `out` a folder with stats.md, ratios.png,
    factors.png (the difficulty factors per type, report/factors.py) and, per split, cases-<name>.png:
    one case of each type (report/cases.py)."""
    text, splits = split_stats(split_dirs, agreement, progress)
    if out is not None:
        from topobench_sim.io.atomic import staged_dir
        from topobench_sim.report.cases import case_types_figure
        from topobench_sim.report.factors import factor_histograms

        with staged_dir(out, force) as tmp:
            figures = []
            for path, name in zip(split_dirs, splits):
                case_types_figure(Path(path), tmp / f"cases-{name}.png", formats)
                figures.append(f"![one case of each type]({f'cases-{name}.png'})")
            (tmp / "stats.md").write_text(text + "\n![ratios](ratios.png)\n\n![difficulty factors](factors.png)\n\n"
                                          + "\n".join(figures) + "\n", encoding="utf-8")
            ratio_histograms({name: cases for name, (cases, _) in splits.items()}, tmp / "ratios.png", formats)
            factor_histograms(splits, tmp / "factors.png", formats)
    return text
