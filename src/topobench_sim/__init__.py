"""TOPO-Bench-Sim: a benchmark for SLAM-free topological mapping under perceptual aliasing.

The Python API (docs/api.md) — what the command line does, for a notebook or a script:

    import topobench_sim as tb

    split = tb.load_split("out/demo/split")
    run = tb.evaluate("out/demo/split", ["gm", MyMapper()], model="effnet-lite1-gem")
    print(run.table())
    run.save("out/my-run")            # the run folder `topobench report` and `topobench inspect` read

A mapper is any object with `name`, `score_range` and `run(view, taus) -> MapperOutput`
(`tb.CaseView`, `tb.MapperOutput`, `tb.hold_last` help write one; docs/baselines.md).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Sequence

from topobench_sim.version import __version__

if TYPE_CHECKING:  # the API's types, imported when used so that `import topobench_sim` stays light
    from topobench_sim.evaluation import Run
    from topobench_sim.mappers.base import Mapper
    from topobench_sim.records import Split
    from topobench_sim.scoring.summary import ScoreSummary
    from topobench_sim.scoring.transfer import Transfer

__all__ = ["CaseView", "MapperOutput", "__version__", "evaluate", "hold_last", "load_split", "score", "transfer"]


def load_split(path: str | Path) -> "Split":
    """A split folder's parameters and cases (checked against its traversals)."""
    from topobench_sim.io.split import read_split

    return read_split(Path(path))


def evaluate(splits: str | Path | Sequence[str | Path], mappers: "Sequence[str | Mapper] | dict[str, dict] | None" = None,
             *, suite: str | Path | None = None, model: str | None = None, grid: int | None = None,
             stream: str | Path | None = None, graphs: str | Path | None = None,
             score_range: tuple[float, float] | None = None, jobs: int = 1, progress: bool = False) -> "Run":
    """Run and score mappers over one or more splits; returns a `Run` (`.table()`, `.curves(path)`,
    `.summary(name)`, `.save(run_dir)`).

    `mappers`: registered names, mapper objects, or {name: parameters}; with `suite` (a shipped name
    such as "topobench", or a path), the suite's mappers (only those named, when `mappers` is given).
    `model`: the VPR model the learned mappers see (default: the suite's, else the shipped mapping
    model; "reference": the split's typing model). `stream`: also score an external mapper's
    per-keyframe score file (with its `graphs`, over its `score_range`). `jobs` > 1 runs the mappers in
    processes (mapper objects must then be importable, not defined in a notebook).
    """
    from topobench_sim.evaluation import load_suite, run_evaluation, suite_specs
    from topobench_sim.executor import Executor
    from topobench_sim.running import MapperSpec

    paths = [Path(splits)] if isinstance(splits, (str, Path)) else [Path(p) for p in splits]
    s = load_suite(suite) if suite is not None else None
    if isinstance(mappers, dict):
        specs = [MapperSpec(n, dict(p or {})) for n, p in mappers.items()]
    elif s is not None:
        names = [m for m in (mappers or ()) if isinstance(m, str)]
        specs = suite_specs(s, names) + [MapperSpec.of(m) for m in (mappers or ()) if not isinstance(m, str)]
    else:
        specs = [MapperSpec.of(m) for m in (mappers or ())]
    return run_evaluation(paths, specs, model=model or (s.model if s else None), grid=grid or (s.grid if s else 101),
                          suite=s.name if s else None, stream=Path(stream) if stream else None,
                          graphs=Path(graphs) if graphs else None, score_range=score_range,
                          executor=Executor("local", jobs), progress=progress)


def score(path: str | Path, split: str | Path | None = None) -> "ScoreSummary":
    """Score an outcomes CSV, or with `split` a per-τ predictions CSV (case_id,tau,prediction)."""
    from topobench_sim.score_files import score_file

    return score_file(Path(path), Path(split) if split is not None else None)


def transfer(run_a: str | Path, run_b: str | Path, *, r_edges: Sequence[float] | None = None,
             s_edges: Sequence[float] | None = None, retype: bool = False, progress: bool = False) -> "Transfer":
    """Compare two run folders at equal measured ambiguity (`topobench transfer`): per mapper and
    operating point, bins of r (revisits) and S⁻ (A.O.) with both runs' k/n, intervals and verdicts;
    `.summary()` gives the agreement shares and Kendall's τ-b, `.to_json()` all of it. Bin edges
    default to DESIGN's α and τ_a; `retype` re-types B's cases with A's typing model."""
    from topobench_sim.report.transfer import transfer as compare
    from topobench_sim.scoring.bins import given_edges

    return compare(Path(run_a), Path(run_b), edges=given_edges(r_edges, s_edges), retype=retype, progress=progress)


def __getattr__(name: str):
    """The mapper-writing helpers, imported on first use."""
    if name in ("CaseView", "MapperOutput", "hold_last"):
        from topobench_sim.mappers import base

        return getattr(base, name)
    raise AttributeError(f"module 'topobench_sim' has no attribute {name!r}")
