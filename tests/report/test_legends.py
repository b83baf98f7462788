"""Legends stand outside every plotting area, however many entries they hold: checked geometrically
(the legend's box against every axes' box, after drawing) on figures with a dozen long mapper names;
the same inputs still give the same bytes."""

import numpy as np
import pytest

from tests.conftest import EXAMPLE_SPLIT
from topobench_sim.io.split import read_split
from topobench_sim.report.ambiguity import accuracy_figure
from topobench_sim.report.curves import curves_figure, curves_png
from topobench_sim.report.plots import _pyplot
from topobench_sim.report.stats import ratio_figure
from topobench_sim.scoring import Outcomes, summarise

MAPPERS = [f"{m}@{run}" for run in ("demo-run", "another-demo-run") for m in
           ("gm", "sm-med", "sm-all", "pbu", "fabmap", "ratslam")]


def legend_overlaps(fig) -> list[str]:
    """Each legend that intersects an axes' plotting area or leaves the figure, by its entries."""
    fig.canvas.draw()
    legends = list(fig.legends) + [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None]
    assert legends, "the figure has no legend"
    bad = []
    for leg in legends:
        box = leg.get_window_extent()
        if not (box.x0 >= 0 and box.y0 >= 0 and box.x1 <= fig.bbox.x1 and box.y1 <= fig.bbox.y1):
            bad.append(f"{leg.get_texts()[0].get_text()}…: outside the figure")
        for ax in fig.axes:
            a = ax.get_window_extent()
            if min(box.x1, a.x1) - max(box.x0, a.x0) > 0 and min(box.y1, a.y1) - max(box.y0, a.y0) > 0:
                bad.append(f"{leg.get_texts()[0].get_text()}…: over an axes")
    return bad


def _summaries():
    """Twelve mappers' sweeps over 21 thresholds of 12 cases (4 per type, half validation), seeded."""
    rng = np.random.default_rng(5)
    types, roles, taus = np.repeat([0, 1, 2], 4), np.tile([0, 1], 6), np.linspace(0, 1, 21)
    return {name: summarise(Outcomes(tuple(f"c{i}" for i in range(12)), types, roles, taus,
                                     rng.random((12, 21)) < 0.6)) for name in MAPPERS}


def test_the_check_catches_a_legend_inside_an_axes():
    plt = _pyplot()
    fig, ax = plt.subplots()
    for i in range(12):
        ax.plot([0, 1], [i / 12, i / 12], label=f"mapper {i}")
    ax.legend(loc="best")
    assert legend_overlaps(fig) == ["mapper 0…: over an axes"]
    plt.close(fig)


def test_the_curves_legend_covers_no_curve_with_twelve_mappers():
    labels = {name: "similarity of the believed node" for name in MAPPERS}
    fig = curves_figure(_summaries(), {name: (0.0, 1.0) for name in MAPPERS}, labels)
    assert legend_overlaps(fig) == []
    assert len(fig.legends[0].get_texts()) == 12 and fig.legends[0]._ncols > 1  # columns, not one long list
    heights = [ax.get_window_extent().height for ax in fig.axes]
    assert min(heights) > 200  # the panels keep their size: the figure grew by the legend's rows
    _pyplot().close(fig)


def test_the_ambiguity_legend_covers_no_curve():
    split = read_split(EXAMPLE_SPLIT)
    decisions = {name: {c.id: (c.gt[-1][0] if c.is_revisit and m % 2 else -1) for c in split.cases}
                 for m, name in enumerate(MAPPERS)}
    fig = accuracy_figure({"example-split": (split.cases, split.params.d)}, decisions)
    assert legend_overlaps(fig) == []
    _pyplot().close(fig)


def test_the_ratio_histogram_legend_covers_no_bar():
    cases = read_split(EXAMPLE_SPLIT).cases
    fig = ratio_figure({f"split-{i}-of-a-long-benchmark": cases for i in range(8)})
    assert legend_overlaps(fig) == []
    assert fig.axes[0].get_title() == "A+P (" + " / ".join(["8"] * 8) + " cases)"
    _pyplot().close(fig)


@pytest.mark.parametrize("fmt", ["png", "svg"])
def test_the_curves_are_the_same_bytes_each_time(tmp_path, fmt):
    ranges = {name: (0.0, 1.0) for name in MAPPERS}
    a = curves_png(_summaries(), ranges, tmp_path / "a.png", formats=(fmt,))[0]
    b = curves_png(_summaries(), ranges, tmp_path / "b.png", formats=(fmt,))[0]
    assert a.read_bytes() == b.read_bytes()
