"""`topobench evaluate`: run mappers over the cases of one or more splits (one pass over the τ grid
each), score them, and write the run folder: results.json, sweep.csv, predictions/, table.md,
table.tex, curves.png (DESIGN §2)."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from topobench_sim.errors import InputError
from topobench_sim.executor import Executor
from topobench_sim.ambiguity.mining import travel_route
from topobench_sim.io.atomic import refuse_overwrite, staged_dir
from topobench_sim.io.fields import Fields, load_yaml
from topobench_sim.io.outcomes import read_predictions
from topobench_sim.io.results import (MapperResult, Predictions, Results, file_digest, run_record,
                                      stable_provenance, write_results)
from topobench_sim.io.split_view import SplitData
from topobench_sim.mappers import chain_graph_for, default_taus, get_mapper
from topobench_sim.running import CaseRun, run_mapper, split_datas
from topobench_sim.mappers.base import score_label
from topobench_sim.records import Case
from topobench_sim.scoring.outcomes import Outcomes, outcomes_from_predictions
from topobench_sim.scoring.rates import figures
from topobench_sim.scoring.summary import OPERATING_POINTS, ScoreSummary, summarise, type_counts
from topobench_sim.scoring.topology import topological_consistency
from topobench_sim.vpr.names import DEFAULT_MAPPING_MODEL



@dataclass(frozen=True)
class Suite:
    """Which mappers with which parameters, the VPR model the learned ones see (never the split's
    typing model unless asked for: DESIGN §3), and the size of each τ grid."""

    name: str
    mappers: dict[str, dict]
    grid: int = 101
    model: str = DEFAULT_MAPPING_MODEL


def load_suite(path: Path) -> Suite:
    """Read an evaluation suite (eval/*.yaml); unknown keys are errors."""
    path = Path(path)
    data = load_yaml(path, "suite", "eval/")
    f = Fields(data, path)
    f.reject_unknown({"name", "mappers", "grid", "reference", "model"})
    mappers = f.obj("mappers").data
    for name, params in mappers.items():
        if params is not None and not isinstance(params, dict):
            raise f.error("mappers", f"parameters of {name!r} must be a mapping")
    model = f.str("model", DEFAULT_MAPPING_MODEL)
    return Suite(f.str("name"), {k: dict(v or {}) for k, v in mappers.items()}, f.int("grid", 101, minimum=2), model)


# ---- scoring -------------------------------------------------------------------------------------------

def answered_share(pred: np.ndarray) -> list[float]:
    """Per τ, the share of cases a mapper answered (not −1): with its score oriented (DESIGN §3), it
    falls as τ rises — the check that a mapper's thresholds run the right way."""
    return [round(float(v), 6) for v in np.mean(np.asarray(pred) >= 0, axis=0)]


def _subset_figures(out: Outcomes, mask: np.ndarray, tau_index: int | None) -> dict | None:
    if tau_index is None or not mask.any():
        return None
    test = mask & (out.roles == 1)
    k, n = type_counts(out.types, out.success[:, tau_index:tau_index + 1], test)
    return figures(k[0], n).to_json()


def _graph_consistency(cases: list[Case], results: list[CaseRun], datas: Sequence[SplitData], d: np.ndarray,
                       ti: int) -> dict:
    """Mean edge precision and recall of the mappers' graphs over the test cases at threshold index ti."""
    data_of = [sd for sd in datas for _ in sd.split.cases]
    prec, rec = [], []
    for ci, (case, r) in enumerate(zip(cases, results)):
        if case.role != "test":
            continue
        n_map, n_inter = len(case.map.frames), len(case.intermediate.frames)
        poses, s = data_of[ci].geometry(case)
        nodes, edges = r.graphs[ti] if r.graphs is not None and r.graphs[ti] is not None else \
            chain_graph_for(n_map, n_inter, r.per_frame[ti])
        if len(nodes) < 2:
            continue
        pos = {int(v): i for i, v in enumerate(nodes)}
        e = np.array([(pos[a], pos[b]) for a, b in edges if a in pos and b in pos], dtype=np.int64).reshape(-1, 2)
        nodes = np.asarray(nodes)
        c = topological_consistency(travel_route(s[nodes], poses[nodes], nodes >= n_map), e, float(d[ci]))
        if c.precision is not None:
            prec.append(c.precision)
        if c.recall is not None:
            rec.append(c.recall)
    return {"edge_precision": float(np.mean(prec)) if prec else None,
            "edge_recall": float(np.mean(rec)) if rec else None, "cases": len(prec)}


def score_mapper(cases: list[Case], split_of: list[str], taus: np.ndarray, pred: np.ndarray, d: np.ndarray,
                 results: list[CaseRun] | None = None, datas: Sequence[SplitData] = ()) -> tuple[ScoreSummary, dict]:
    """Summary over all cases, figures per split and per environment at the overall operating points,
    and topological consistency of the graphs at those points."""
    out = outcomes_from_predictions(cases, taus, pred, d)
    summary = summarise(out)
    extra: dict = {"by_split": {}, "by_env": {}, "consistency": {}}
    tau_idx = {op: (None if summary.operating_points[op].tau is None
                    else int(np.flatnonzero(np.isclose(taus, summary.operating_points[op].tau))[0]))
               for op in OPERATING_POINTS}
    for key, labels in (("by_split", np.array(split_of)), ("by_env", np.array([c.env for c in cases]))):
        for lab in sorted(set(labels.tolist())):
            extra[key][lab] = {op: _subset_figures(out, labels == lab, tau_idx[op]) for op in OPERATING_POINTS}
    if results is not None:
        for op in OPERATING_POINTS:
            ti = tau_idx[op]
            extra["consistency"][op] = None if ti is None else _graph_consistency(cases, results, datas, d, ti)
    return summary, extra


@dataclass(frozen=True)
class _Cases:
    """The cases of the splits under evaluation, in split then case order, with their success radii."""

    datas: tuple[SplitData, ...]
    cases: list[Case]
    split_of: list[str]
    d: np.ndarray

    @property
    def ids(self) -> tuple[str, ...]:
        return tuple(c.id for c in self.cases)


def _gather(datas: Sequence[SplitData], first: Path) -> _Cases:
    cases = [c for sd in datas for c in sd.split.cases]
    ids = [c.id for c in cases]
    if len(set(ids)) != len(ids):
        raise InputError(first, "two splits share case ids", "evaluate splits with distinct case ids")
    return _Cases(tuple(datas), cases, [sd.split.params.name for sd in datas for _ in sd.split.cases],
                  np.array([sd.split.params.d for sd in datas for _ in sd.split.cases]))


def evaluate_mapper(run: _Cases, name: str, params: dict, grid: int, executor: Executor = Executor(),
                    progress: bool = True) -> tuple[MapperResult, Predictions]:
    """One registered mapper over every case, one pass over its τ grid, scored."""
    mapper = get_mapper(name, **params)
    taus = default_taus(mapper, grid)
    res = run_mapper(run.datas, name, params, taus, executor, progress)
    pred = np.stack([r.pred for r in res])
    summary, extra = score_mapper(run.cases, run.split_of, taus, pred, run.d, res, run.datas)
    result = MapperResult(params, summary, tuple(mapper.score_range), score_label(mapper), tuple(answered_share(pred)),
                          extra)
    return result, Predictions(run.ids, taus, pred)


def score_predictions_file(run: _Cases, path: Path) -> tuple[MapperResult, Predictions]:
    """An external mapper's per-τ predictions file, scored against the one split under evaluation."""
    if len(run.datas) != 1:
        raise InputError(path, "a predictions file is scored against one split", "pass one split")
    taus, pred = read_predictions(path, run.datas[0].split, run.datas[0].path)
    summary, extra = score_mapper(run.cases, run.split_of, taus, pred, run.d, None)
    return MapperResult({"predictions": str(path)}, summary, extra=extra), Predictions(run.ids, taus, pred)


def evaluate(split_paths: Sequence[Path], out: Path, *, suite: Suite | None = None, mappers: Sequence[str] = (),
             model: str | None = None, predictions: Path | None = None, executor: Executor = Executor(), force: bool = False,
             progress: bool = True) -> dict:
    """Evaluate mappers (from a suite or by name) and/or an external predictions file; write the run folder.
    The learned mappers see `model` (default: the suite's, else DEFAULT_MAPPING_MODEL)."""
    started = time.time()
    refuse_overwrite(out, force)  # before the mappers run, not only when the results are written
    plan = dict(suite.mappers) if suite else {}
    for m in mappers:
        plan.setdefault(m, {})
    if not plan and predictions is None:
        raise InputError("evaluate", "no mappers to run", "pass --suite, --mappers or --predictions")
    model = model or (suite.model if suite else DEFAULT_MAPPING_MODEL)
    run = _gather(split_datas(split_paths, model, progress), Path(split_paths[0]))
    grid = suite.grid if suite else 101
    scored = {name: evaluate_mapper(run, name, params, grid, executor, progress) for name, params in plan.items()}
    if predictions is not None:
        scored[Path(predictions).stem] = score_predictions_file(run, Path(predictions))
    doc = {name: r.to_json() for name, (r, _) in scored.items()}
    inputs = {str(Path(p) / "cases.jsonl"): file_digest(Path(p) / "cases.jsonl") for p in split_paths}
    results = Results(params={"splits": [str(p) for p in split_paths], "suite": suite.name if suite else None,
                              "model": model, "model_ids": [sd.model_id for sd in run.datas], "grid": grid},
                      provenance=stable_provenance(None, inputs), mappers=doc)
    write_run(out, results, {n: r.summary for n, (r, _) in scored.items()}, {n: p for n, (_, p) in scored.items()},
              started, force)
    return doc


def write_run(out: Path, results: Results, summaries: dict[str, ScoreSummary], predictions: dict[str, Predictions],
              started: float, force: bool = False) -> Path:
    """The run folder: results.json, sweep.csv, predictions/, table.md, table.tex, curves.png, run.json."""
    from topobench_sim.report.curves import curves_png
    from topobench_sim.report.tables import table_ii_latex, table_ii_markdown

    doc = results.mappers
    with staged_dir(out, force) as tmp:
        (tmp / "table.md").write_text(table_ii_markdown(doc), encoding="utf-8")
        (tmp / "table.tex").write_text(table_ii_latex(doc), encoding="utf-8")
        curves_png(summaries, {k: doc[k].get("score_range") for k in doc}, tmp / "curves.png",
                   {k: doc[k].get("score_label") for k in doc})
        write_results(results, summaries, tmp, run_record(started), predictions)
    return Path(out)
