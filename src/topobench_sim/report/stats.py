"""Dataset statistics: the paper's dataset table (environments, setting, cases per type) and the
distribution of measured ambiguity per type, as Markdown and a plot."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from topobench_sim.records import CASE_TYPES, Case
from topobench_sim.report.plots import _pyplot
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


def ratio_histograms(splits: dict[str, Sequence[Case]], path: Path) -> None:
    """Histograms of r (revisits) and S⁻ (novel) per type, all splits overlaid."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.2))
    for ax, t in zip(axes, CASE_TYPES):
        for name, cases in splits.items():
            vals = [c.s_minus if t == "A.O." else c.ratio for c in cases if c.type == t]
            vals = [v for v in vals if v is not None]
            if vals:
                ax.hist(vals, bins=20, alpha=0.6, label=f"{name} ({len(vals)})")
        ax.set_title(t)
        ax.set_xlabel("S⁻" if t == "A.O." else "r = S⁻ / S⁺")
        ax.axvline(0.35 if t == "A.O." else 0.9, color="k", lw=0.8, ls="--")
        ax.legend(fontsize=7)
    axes[0].set_ylabel("cases")
    fig.tight_layout()
    fig.savefig(path, metadata={"Software": None})
    plt.close(fig)


def generation_markdown(name: str, report: dict, cases: Sequence[Case]) -> str:
    """Achieved vs target counts, the rounds that were needed, and the ratio distribution."""
    rows = [[t, str(report["target"][t]), str(report["achieved"][t]), f"{report['bands'][t][0]:g}–{report['bands'][t][1]:g}"]
            for t in CASE_TYPES]
    rounds = [[str(r["round"]), r["twins"], str(r["worlds"]), ", ".join(r["conditions"]), str(r["candidates"]), str(r["in_band"]),
               ", ".join(f"{t} {k}" for t, k in r["kept"].items())] for r in report["rounds"]]
    measured = ", ".join(f"{k}: {v}" for k, v in report["measured"].items())
    return (f"# Generation of {name}\n\n" + _md(["type", "target", "achieved", "band"], rows)
            + f"\n\nIn band: {report['in_band']:.0%} of kept cases. Variants: "
            + ", ".join(f"{k} {v}" for k, v in report["by_variant"].items())
            + f".\n\nCandidates measured: {measured}.\n\n## Rounds\n\n"
            + _md(["round", "twins", "worlds", "test conditions", "candidates", "in band", "kept"], rounds)
            + "\n\n## Measured ambiguity\n\n" + ratio_table(cases) + "\n\n![ratios](ratios.png)\n")
