"""Evaluation: run mappers (registered, or objects from the Python API) over the cases of one or more
splits (one pass over the τ grid each) and score them — or score what a mapper in any language
wrote (per-τ predictions, per-keyframe score streams) — into a `Run` that `save`s the run folder:
results.json, sweep.csv, predictions/, table.md, table.tex, curves (DESIGN §2)."""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from topobench_sim.ambiguity.mining import travel_route
from topobench_sim.errors import InputError
from topobench_sim.executor import Executor
from topobench_sim.io.atomic import refuse_overwrite, staged_dir
from topobench_sim.io.fields import Fields, load_yaml
from topobench_sim.io.outcomes import read_predictions
from topobench_sim.io.results import (MapperResult, Predictions, Results, file_digest, run_record, stable_provenance,
                                      write_results)
from topobench_sim.io.split_view import SplitData
from topobench_sim.io.streams import read_graphs, read_stream
from topobench_sim.mappers import chain_graph_for, default_taus
from topobench_sim.mappers.base import score_label
from topobench_sim.records import Case
from topobench_sim.running import CaseRun, MapperSpec, run_mapper, split_datas
from topobench_sim.scoring.outcomes import Outcomes, outcomes_from_predictions
from topobench_sim.scoring.rates import figures
from topobench_sim.scoring.streams import stream_decisions, stream_taus
from topobench_sim.scoring.summary import OPERATING_POINTS, ScoreSummary, summarise, type_counts
from topobench_sim.scoring.topology import topological_consistency
from topobench_sim.vpr.names import DEFAULT_MAPPING_MODEL

log = logging.getLogger(__name__)



@dataclass(frozen=True)
class Suite:
    """Which mappers with which parameters, the VPR model the learned ones see (never the split's
    typing model unless asked for: DESIGN §3), and the size of each τ grid."""

    name: str
    mappers: dict[str, dict]
    grid: int = 101
    model: str = DEFAULT_MAPPING_MODEL


def load_suite(path: Path | str) -> Suite:
    """Read an evaluation suite (a path, or the name of a shipped one: `topobench`); unknown keys are errors."""
    from topobench_sim.recipes import resolve

    path = resolve("suite", path)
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


def orientation_problem(answered: Sequence[float], slack: float = 0.05) -> str | None:
    """Why a mapper's τ seems to run the wrong way — it answers more cases at its largest τ than at its
    smallest (beyond `slack`, the wiggle of a mapper whose state depends on τ) — or None."""
    if len(answered) >= 2 and answered[-1] > answered[0] + slack:
        return (f"answers {answered[-1]:.0%} of the cases at the largest τ but {answered[0]:.0%} at the smallest: "
                "orient the score so that a larger τ never accepts more (negate an error)")
    return None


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


def _stack_per_frame(rows: Sequence[np.ndarray]) -> np.ndarray:
    """(cases, taus, L) with L the longest test sequence; shorter cases padded with −1."""
    width = max(r.shape[1] for r in rows)
    out = np.full((len(rows), rows[0].shape[0], width), -1, np.int64)
    for i, r in enumerate(rows):
        out[i, :, : r.shape[1]] = r
    return out


def evaluate_mapper(run: _Cases, spec: MapperSpec, grid: int, executor: Executor = Executor(),
                    progress: bool = True) -> tuple[MapperResult, Predictions]:
    """One mapper (registered or an object) over every case, one pass over its τ grid, scored."""
    mapper = spec.build()
    taus = default_taus(mapper, grid)
    res = run_mapper(run.datas, spec, taus, executor, progress)
    pred = np.stack([r.pred for r in res])
    summary, extra = score_mapper(run.cases, run.split_of, taus, pred, run.d, res, run.datas)
    answered = tuple(answered_share(pred))
    if (problem := orientation_problem(answered)) is not None:
        log.warning("%s %s", spec.name, problem)
    result = MapperResult(spec.params, summary, tuple(mapper.score_range), score_label(mapper), answered, extra)
    return result, Predictions(run.ids, taus, pred, _stack_per_frame([r.per_frame for r in res]))


def score_predictions_file(run: _Cases, path: Path) -> tuple[MapperResult, Predictions]:
    """An external mapper's per-τ predictions file, scored against the one split under evaluation."""
    if len(run.datas) != 1:
        raise InputError(path, "a predictions file is scored against one split", "pass one split")
    taus, pred = read_predictions(path, run.datas[0].split, run.datas[0].path)
    answered = tuple(answered_share(pred))
    if (problem := orientation_problem(answered)) is not None:
        raise InputError(path, problem)
    summary, extra = score_mapper(run.cases, run.split_of, taus, pred, run.d, None)
    return (MapperResult({"predictions": str(path)}, summary, answered=answered, extra=extra),
            Predictions(run.ids, taus, pred))


def score_stream_file(run: _Cases, path: Path, graphs: Path | None = None, grid: int = 101,
                      score_range: tuple[float, float] | None = None) -> tuple[MapperResult, Predictions]:
    """An external mapper's per-keyframe score stream: the accept-and-hold rule applied over a τ grid
    spanning its declared score range (default: its scores' range), scored like a built-in mapper
    (with its graphs when a graph file is given)."""
    node, score = read_stream(path, run.cases)
    taus = stream_taus(score, grid, score_range)
    per_frame = stream_decisions(node, score, taus)
    lengths = [len(c.test.frames) for c in run.cases]
    pred = np.stack([per_frame[i, :, n - 1] for i, n in enumerate(lengths)])
    given = read_graphs(graphs, run.cases) if graphs is not None else [None] * len(run.cases)
    res = [CaseRun(c.id, pred[i], per_frame[i, :, : lengths[i]], None if given[i] is None else [given[i]] * len(taus))
           for i, c in enumerate(run.cases)]
    summary, extra = score_mapper(run.cases, run.split_of, taus, pred, run.d, res, run.datas)
    params = {"stream": str(path)} | ({"graphs": str(graphs)} if graphs is not None else {})
    return (MapperResult(params, summary, (float(taus[0]), float(taus[-1])), "stream score",
                         tuple(answered_share(pred)), extra), Predictions(run.ids, taus, pred, per_frame))


@dataclass(frozen=True)
class Run:
    """An evaluation in memory: every mapper's result and decisions; `save` writes the run folder the
    CLI writes (results.json, sweep.csv, predictions/, table.md, table.tex, curves, run.json)."""

    results: Results
    mappers: dict[str, MapperResult]
    predictions: dict[str, Predictions]
    started: float
    seconds: dict[str, float] = field(default_factory=dict)  # wall seconds per mapper (run.json, not results.json)

    def summary(self, name: str) -> ScoreSummary:
        """One mapper's summary: per-type figures, the sweep and the operating points."""
        return self.mappers[name].summary

    def table(self) -> str:
        """Table II (Markdown): each mapper at L_A.O.@90, L_A.O.@99 and BLA_max."""
        from topobench_sim.report.tables import table_ii_markdown

        return table_ii_markdown(self.results.mappers)

    def curves(self, path: Path, formats: Sequence[str] = ("png",)) -> list[Path]:
        """Accuracy per type and BLA against τ for every mapper, in each of `formats`."""
        from topobench_sim.report.curves import curves_png

        doc = self.results.mappers
        return curves_png({n: r.summary for n, r in self.mappers.items()}, {k: doc[k].get("score_range") for k in doc},
                          path, {k: doc[k].get("score_label") for k in doc}, formats)

    def ambiguity(self, path: Path, formats: Sequence[str] = ("png",)) -> list[Path]:
        """Each mapper's accuracy at BLA_max against the measured ambiguity, per split (report/ambiguity.py)."""
        from topobench_sim.io.split import read_split
        from topobench_sim.report.ambiguity import accuracy_vs_ambiguity

        splits = {}
        for p in self.results.params["splits"]:
            s = read_split(Path(p))
            splits[s.params.name] = (s.cases, s.params.d)
        at = {n: r.summary.operating_points.get("bla_max") for n, r in self.mappers.items()}
        decisions = {n: self.predictions[n].at(op.tau) for n, op in at.items() if op is not None and op.tau is not None}
        return accuracy_vs_ambiguity(splits, decisions, path, formats)

    def save(self, out: Path, force: bool = False, formats: Sequence[str] = ("png",)) -> Path:
        """Write the run folder."""
        from topobench_sim.report.tables import table_ii_latex

        with staged_dir(out, force) as tmp:
            (tmp / "table.md").write_text(self.table(), encoding="utf-8")
            (tmp / "table.tex").write_text(table_ii_latex(self.results.mappers), encoding="utf-8")
            self.curves(tmp / "curves.png", formats)
            self.ambiguity(tmp / "ambiguity.png", formats)
            write_results(self.results, {n: r.summary for n, r in self.mappers.items()}, tmp,
                          run_record(self.started, self.seconds), self.predictions)
        return Path(out)


def run_evaluation(split_paths: Sequence[Path], mappers: Sequence[MapperSpec], *, model: str | None = None,
                   grid: int = 101, suite: str | None = None, predictions: Path | None = None,
                   stream: Path | None = None, graphs: Path | None = None,
                   score_range: tuple[float, float] | None = None, executor: Executor = Executor(),
                   progress: bool = True) -> Run:
    """Run and score mappers over splits, and/or score an external predictions file or score stream.
    The learned mappers see `model` (default DEFAULT_MAPPING_MODEL; REFERENCE: the split's typing model)."""
    started = time.time()
    if not mappers and predictions is None and stream is None:
        raise InputError("evaluate", "no mappers to run", "pass --suite, --mappers, --predictions or --stream")
    model = model or DEFAULT_MAPPING_MODEL
    run = _gather(split_datas(split_paths, model, progress), Path(split_paths[0]))
    scored, seconds = {}, {}
    for spec in mappers:
        t0 = time.perf_counter()
        scored[spec.name] = evaluate_mapper(run, spec, grid, executor, progress)
        seconds[spec.name] = round(time.perf_counter() - t0, 3)
    if predictions is not None:
        scored[Path(predictions).stem] = score_predictions_file(run, Path(predictions))
    if stream is not None:
        scored[Path(stream).stem] = score_stream_file(run, Path(stream), graphs, grid, score_range)
    inputs = {str(Path(p) / "cases.jsonl"): file_digest(Path(p) / "cases.jsonl") for p in split_paths}
    results = Results(params={"splits": [str(p) for p in split_paths], "suite": suite, "model": model,
                              "model_ids": [sd.model_id for sd in run.datas], "grid": grid},
                      provenance=stable_provenance(None, inputs), mappers={n: r.to_json() for n, (r, _) in scored.items()})
    return Run(results, {n: r for n, (r, _) in scored.items()}, {n: p for n, (_, p) in scored.items()}, started,
               seconds)


def suite_specs(suite: Suite | None, mappers: Sequence[str] = ()) -> list[MapperSpec]:
    """What to run: the suite's mappers (only those named in `mappers`, when some are), and any named
    mapper the suite does not hold, with its default parameters."""
    plan = dict(suite.mappers) if suite else {}
    if mappers:
        plan = {m: plan.get(m, {}) for m in mappers}
    return [MapperSpec(name, dict(params)) for name, params in plan.items()]


def evaluate(split_paths: Sequence[Path], out: Path, *, suite: Suite | None = None, mappers: Sequence[str] = (),
             model: str | None = None, predictions: Path | None = None, stream: Path | None = None,
             graphs: Path | None = None, score_range: tuple[float, float] | None = None,
             executor: Executor = Executor(), force: bool = False, progress: bool = True,
             formats: Sequence[str] = ("png",)) -> dict:
    """`topobench evaluate`: a suite's mappers (or those named) and/or an external file over the splits;
    writes the run folder and returns results.json's mappers."""
    refuse_overwrite(out, force)  # before the mappers run, not only when the results are written
    run = run_evaluation(split_paths, suite_specs(suite, mappers), model=model or (suite.model if suite else None),
                         grid=suite.grid if suite else 101, suite=suite.name if suite else None, predictions=predictions,
                         stream=stream, graphs=graphs, score_range=score_range, executor=executor, progress=progress)
    run.save(out, force, formats)
    return run.results.mappers
