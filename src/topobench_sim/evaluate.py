"""`topobench evaluate`: run mappers over the cases of one or more splits (one pass over the τ grid
each), score them, and write the run folder: results.json, sweep.csv, predictions/, table.md,
table.tex, curves.png (DESIGN §2)."""

from __future__ import annotations

import io
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np
from topobench_sim.errors import InputError
from topobench_sim.executor import Executor, run_tasks
from topobench_sim.io.atomic import dumps_json, refuse_overwrite, staged_dir
from topobench_sim.ambiguity.mining import travel_route
from topobench_sim.io.descriptors import read_descriptors
from topobench_sim.io.fields import Fields, load_yaml
from topobench_sim.io.outcomes import read_predictions
from topobench_sim.io.results import Results, run_record, stable_provenance, sweep_csv_text
from topobench_sim.io.split import read_split
from topobench_sim.io.traversal import read_frames
from topobench_sim.mappers import CaseView, chain_graph_for, default_taus, get_mapper
from topobench_sim.records import Case, Split
from topobench_sim.routes.plan import relative_step
from topobench_sim.scoring.outcomes import Outcomes, outcomes_from_predictions
from topobench_sim.scoring.summary import ScoreSummary, summarise, type_counts
from topobench_sim.scoring.rates import figures
from topobench_sim.scoring.topology import topological_consistency

OPERATING_POINTS = ("ao@0.90", "ao@0.99", "bla_max")


@dataclass(frozen=True)
class Suite:
    """Which mappers with which parameters, and the size of each τ grid."""

    name: str
    mappers: dict[str, dict]
    grid: int = 101


def load_suite(path: Path) -> Suite:
    """Read an evaluation suite (eval/*.yaml); unknown keys are errors."""
    path = Path(path)
    data = load_yaml(path, "suite", "eval/")
    f = Fields(data, path)
    f.reject_unknown({"name", "mappers", "grid", "reference"})
    mappers = f.obj("mappers").data
    for name, params in mappers.items():
        if params is not None and not isinstance(params, dict):
            raise f.error("mappers", f"parameters of {name!r} must be a mapping")
    return Suite(f.str("name"), {k: dict(v or {}) for k, v in mappers.items()}, f.int("grid", 101, minimum=2))


# ---- case views ----------------------------------------------------------------------------------------

class SplitData:
    """A split with its frames and descriptors loaded once."""

    def __init__(self, path: Path, model: str | None = None) -> None:
        self.path = Path(path)
        self.split: Split = read_split(path)
        self.model = model
        self._vpr = None  # the VPR model for --model, built on first use
        self._frames: dict[str, tuple] = {}
        self._desc: dict[str, np.ndarray] = {}
        self._odo: dict[str, np.ndarray | None] = {}
        self.training = tuple(self.path / "training" / "traversals" / t for t in self.split.recipe.get("training", []))

    def frames(self, name: str):
        if name not in self._frames:
            self._frames[name] = read_frames(self.path / "traversals" / name / "frames.csv", check_images=False)
        return self._frames[name]

    def desc(self, name: str) -> np.ndarray:
        if name not in self._desc:
            if self.model is None:
                self._desc[name] = read_descriptors(self.path, self.split.params.model, name)[0]
            else:
                from topobench_sim.vpr import get_model
                from topobench_sim.vpr.cache import embed_traversal

                self._vpr = self._vpr or get_model(self.model)
                self._desc[name] = embed_traversal(self._vpr, self.path / "traversals" / name, progress=False)
        return self._desc[name]

    def odometry(self, name: str) -> np.ndarray | None:
        if name not in self._odo:
            p = self.path / "traversals" / name / "odometry.csv"
            self._odo[name] = np.loadtxt(p, delimiter=",", skiprows=1, ndmin=2)[:, 1:] if p.is_file() else None
        return self._odo[name]

    def view(self, case: Case) -> CaseView:
        refs = [case.map, case.intermediate, case.test]
        desc = np.concatenate([self.desc(r.traversal)[list(r.frames)] for r in refs if r.frames])
        poses, s, odo, paths = [], [], [], []
        for r in refs:
            frames = self.frames(r.traversal)
            noisy = self.odometry(r.traversal)
            prev = None
            for i in r.frames:
                f = frames[i]
                poses.append((f.x, f.y, f.yaw))
                s.append(f.s)
                paths.append(self.path / "traversals" / r.traversal / f.image)
                if prev is None:
                    odo.append((0.0, 0.0, 0.0))
                elif noisy is not None and i == prev + 1:
                    odo.append(tuple(noisy[i]))
                else:  # rows not consecutive (mined keyframes): the noise-free step between them
                    p = frames[prev]
                    odo.append(relative_step((p.x, p.y), p.yaw, (f.x, f.y), f.yaw))
                prev = i
        n, i_, l_ = len(case.map.frames), len(case.intermediate.frames), len(case.test.frames)
        sim = desc[n:] @ desc[: n + i_].T
        return CaseView(case=case, params=self.split.params, n_map=n, n_inter=i_, n_test=l_, desc=desc, sim=sim,
                        poses=np.array(poses), s=np.array(s), odometry=np.array(odo), image_paths=tuple(paths),
                        training=self.training)


# ---- running -------------------------------------------------------------------------------------------

def _run_cases(args) -> list:
    split_path, model, mapper_name, params, taus, case_ids = args
    data = SplitData(split_path, model)
    mapper = get_mapper(mapper_name, **params)
    by_id = {c.id: c for c in data.split.cases}
    out = []
    for cid in case_ids:
        view = data.view(by_id[cid])
        res = mapper.run(view, taus)
        out.append((cid, res.pred.astype(np.int64), res.per_frame.astype(np.int64), res.graphs, view.n_map, view.n_inter,
                    view.s, view.poses))
    return out


def run_mapper(splits: Sequence[SplitData], name: str, params: dict, taus: np.ndarray,
               executor: Executor = Executor(), progress: bool = True) -> list:
    """Every case of every split through one mapper; results in split then case order."""
    tasks = []
    workers = executor.jobs if executor.kind == "local" else max(executor.jobs, 8)
    for sd in splits:
        ids = [c.id for c in sd.split.cases]
        chunk = max(1, len(ids) // (workers * 4)) if workers > 1 else len(ids)
        # Cases sharing a map stay together so stateful mappers can reuse the map phase.
        for k in range(0, len(ids), chunk):
            tasks.append((str(sd.path), sd.model, name, params, taus, ids[k:k + chunk]))
    results = run_tasks(_run_cases, tasks, executor, label=name, unit="case", weights=[len(t[5]) for t in tasks],
                        progress=progress)
    return [r for chunk in results for r in chunk]


# ---- scoring -------------------------------------------------------------------------------------------

def _subset_figures(out: Outcomes, mask: np.ndarray, tau_index: int | None) -> dict | None:
    if tau_index is None or not mask.any():
        return None
    test = mask & (out.roles == 1)
    k, n = type_counts(out.types, out.success[:, tau_index:tau_index + 1], test)
    return figures(k[0], n).to_json()


def score_mapper(cases: list[Case], split_of: list[str], taus: np.ndarray, pred: np.ndarray, d: np.ndarray,
                 results: list | None = None) -> tuple[ScoreSummary, dict]:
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
            if ti is None:
                extra["consistency"][op] = None
                continue
            prec, rec = [], []
            for ci, (case, r) in enumerate(zip(cases, results)):
                if case.role != "test":
                    continue
                _, _, per_frame, graphs, n_map, n_inter, s, poses = r
                nodes, edges = graphs[ti] if graphs is not None and graphs[ti] is not None else \
                    chain_graph_for(n_map, n_inter, per_frame[ti])
                if len(nodes) < 2:
                    continue
                pos = {int(v): i for i, v in enumerate(nodes)}
                e = np.array([(pos[a], pos[b]) for a, b in edges if a in pos and b in pos], dtype=np.int64).reshape(-1, 2)
                nodes = np.asarray(nodes)
                route = travel_route(s[nodes], poses[nodes], nodes >= n_map)
                c = topological_consistency(route, e, float(d[ci]))
                if c.precision is not None:
                    prec.append(c.precision)
                if c.recall is not None:
                    rec.append(c.recall)
            extra["consistency"][op] = {"edge_precision": float(np.mean(prec)) if prec else None,
                                        "edge_recall": float(np.mean(rec)) if rec else None, "cases": len(prec)}
    return summary, extra


def evaluate(split_paths: Sequence[Path], out: Path, *, suite: Suite | None = None, mappers: Sequence[str] = (),
             model: str | None = None, predictions: Path | None = None, executor: Executor = Executor(), force: bool = False,
             progress: bool = True) -> dict:
    """Evaluate mappers (from a suite or by name) and/or an external predictions file; write the run folder."""
    from topobench_sim.report.curves import curves_png
    from topobench_sim.report.tables import table_ii_latex, table_ii_markdown

    started = time.time()
    refuse_overwrite(out, force)  # before the mappers run, not only when the results are written
    datas = [SplitData(p, model) for p in split_paths]
    cases = [c for sd in datas for c in sd.split.cases]
    split_of = [sd.split.params.name for sd in datas for _ in sd.split.cases]
    d = np.array([sd.split.params.d for sd in datas for _ in sd.split.cases])
    ids = [c.id for c in cases]
    if len(set(ids)) != len(ids):
        raise InputError(split_paths[0], "two splits share case ids", "evaluate splits with distinct case ids")
    plan = dict(suite.mappers) if suite else {}
    for m in mappers:
        plan.setdefault(m, {})
    if not plan and predictions is None:
        raise InputError("evaluate", "no mappers to run", "pass --suite, --mappers or --predictions")
    summaries: dict[str, ScoreSummary] = {}
    doc: dict[str, dict] = {}
    arrays: dict[str, dict] = {}
    grid = suite.grid if suite else 101
    for name, params in plan.items():
        mapper = get_mapper(name, **params)
        taus = default_taus(mapper, grid)
        res = run_mapper(datas, name, params, taus, executor, progress)
        pred = np.stack([r[1] for r in res])
        summary, extra = score_mapper(cases, split_of, taus, pred, d, res)
        summaries[name] = summary
        doc[name] = {"params": params, "score_range": list(mapper.score_range), **summary.to_json(), **extra}
        arrays[name] = {"case_ids": np.array(ids), "taus": taus, "pred": pred}
    if predictions is not None:
        if len(datas) != 1:
            raise InputError(predictions, "a predictions file is scored against one split", "pass one split")
        taus, pred = read_predictions(predictions, datas[0].split, datas[0].path)
        name = Path(predictions).stem
        summary, extra = score_mapper(cases, split_of, taus, pred, d, None)
        summaries[name] = summary
        doc[name] = {"params": {"predictions": str(predictions)}, **summary.to_json(), **extra}
        arrays[name] = {"case_ids": np.array(ids), "taus": taus, "pred": pred}
    from topobench_sim.score import file_digest

    inputs = {str(Path(p) / "cases.jsonl"): file_digest(Path(p) / "cases.jsonl") for p in split_paths}
    results = Results(params={"splits": [str(p) for p in split_paths], "suite": suite.name if suite else None,
                              "model": model, "grid": grid},
                      provenance=stable_provenance(None, inputs), mappers=doc)
    with staged_dir(out, force) as tmp:
        (tmp / "results.json").write_text(dumps_json(results.to_json()), encoding="utf-8")
        (tmp / "sweep.csv").write_text(sweep_csv_text(summaries), encoding="utf-8")
        (tmp / "predictions").mkdir()
        for name, arr in arrays.items():
            buf = io.BytesIO()
            np.savez(buf, **arr)
            (tmp / "predictions" / f"{name}.npz").write_bytes(buf.getvalue())
        (tmp / "table.md").write_text(table_ii_markdown(doc), encoding="utf-8")
        (tmp / "table.tex").write_text(table_ii_latex(doc), encoding="utf-8")
        curves_png({k: v for k, v in summaries.items()}, {k: doc[k].get("score_range") for k in doc}, tmp / "curves.png")
        (tmp / "run.json").write_text(dumps_json(run_record(started)), encoding="utf-8")
    return doc
