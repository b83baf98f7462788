"""What the three case types look like: one case of each (the median of its type's measure among the
test cases), as the last test keyframe, its true place and the best distractor, with S⁺, S⁻ and r."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from topobench_sim.records import CASE_TYPES, Case
from topobench_sim.report.plots import _pyplot, save_figure

MEANING = {"A+P": "a look-alike scores about as high as the true place",
           "P.O.": "the true place stands out", "A.O.": "a new place that looks like a mapped one"}


def typical_cases(cases: list[Case]) -> dict[str, Case]:
    """Per type, the test case whose defining measure (r, or S⁻ for A.O.) is the median of its type's."""
    out = {}
    for t in CASE_TYPES:
        pool = [c for c in cases if c.type == t and c.role == "test"] or [c for c in cases if c.type == t]
        pool = [c for c in pool if (c.s_minus if t == "A.O." else c.ratio) is not None]
        if pool:
            pool.sort(key=lambda c: ((c.s_minus if t == "A.O." else c.ratio), c.id))
            out[t] = pool[len(pool) // 2]
    return out


def case_types_figure(split_dir: Path, path: Path, formats=("png",)) -> list[Path]:
    """One row per type: test keyframe | true place | best distractor, titled with the measure."""
    from topobench_sim.io.split_view import SplitData
    from topobench_sim.vpr.images import load_rgb

    data = SplitData(split_dir)
    chosen = typical_cases(list(data.split.cases))
    plt = _pyplot()
    fig, axes = plt.subplots(max(1, len(chosen)), 3, figsize=(9.5, 2.75 * max(1, len(chosen))), squeeze=False)
    for row, (t, c) in enumerate(chosen.items()):
        paths = data.image_paths(c)
        truth = paths[c.gt[-1][0]] if c.is_revisit else None
        tiles = [(paths[-1], "last test keyframe"), (truth, "true place" if truth else "true place: none (novel)"),
                 (paths[c.distractor] if c.distractor is not None else None, "best distractor")]
        for ax, (p, label) in zip(axes[row], tiles):
            ax.imshow(load_rgb(p) if p is not None else np.full((240, 320, 3), 235, np.uint8))
            ax.set_xticks([])
            ax.set_yticks([])
            ax.set_xlabel(label, fontsize=8)
        measure = (f"S⁻ = {c.s_minus:.2f}" if t == "A.O." else
                   f"S⁺ = {c.s_plus:.2f}, S⁻ = {c.s_minus:.2f}, r = {c.ratio:.2f}")
        axes[row][0].set_title(f"{t}: {MEANING[t]}", fontsize=9, loc="left")
        axes[row][2].set_title(f"{measure}  ({c.id})", fontsize=7, loc="right")
    fig.tight_layout()
    return save_figure(fig, path, formats)
