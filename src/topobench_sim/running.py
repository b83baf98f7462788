"""Running mappers over the cases of splits: the splits as mappers read them (descriptors of the
mapping model), mappers fitted on a split's training images, and every case through one mapper on an
executor — one pass over the τ grid per case. Evaluation, inspection and reports all run mappers here."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from topobench_sim.executor import Executor, run_tasks
from topobench_sim.io.split_view import SplitData
from topobench_sim.mappers import get_mapper

REFERENCE = "reference"  # as a model name: the split's own typing model (circular for learned mappers: DESIGN §3)


@dataclass(frozen=True)
class CaseRun:
    """One mapper's output on one case: the decision per τ, the localization after each test keyframe
    per τ, and the graph per τ when the mapper reports one."""

    case_id: str
    pred: np.ndarray
    per_frame: np.ndarray
    graphs: list | None


def split_datas(split_paths: Sequence[Path], model: str, progress: bool = True) -> list[SplitData]:
    """The splits as mappers read them, with descriptors of `model` (REFERENCE: the split's own typing model)."""
    from topobench_sim.vpr.split_models import prepare_split_model

    return [SplitData(p, *prepare_split_model(p, None if model == REFERENCE else model, progress)) for p in split_paths]


def fitted_mapper(name: str, params: dict, data: SplitData):
    """A mapper by name, fitted on the split's training images when it learns from appearance."""
    mapper = get_mapper(name, **params)
    fit = getattr(mapper, "fit", None)
    return fit(data.training()) if callable(fit) else mapper


def _run_cases(args) -> list[CaseRun]:
    split_path, model_id, root, mapper_name, params, taus, case_ids = args
    data = SplitData(split_path, model_id, root)
    mapper = fitted_mapper(mapper_name, params, data)
    by_id = {c.id: c for c in data.split.cases}
    out = []
    for cid in case_ids:
        res = mapper.run(data.view(by_id[cid]), taus)
        out.append(CaseRun(cid, res.pred.astype(np.int64), res.per_frame.astype(np.int64), res.graphs))
    return out


def run_mapper(splits: Sequence[SplitData], name: str, params: dict, taus: np.ndarray,
               executor: Executor = Executor(), progress: bool = True) -> list[CaseRun]:
    """Every case of every split through one mapper; results in split then case order."""
    tasks = []
    workers = executor.jobs if executor.kind == "local" else max(executor.jobs, 8)
    for sd in splits:
        ids = [c.id for c in sd.split.cases]
        chunk = max(1, len(ids) // (workers * 4)) if workers > 1 else len(ids)
        for k in range(0, len(ids), chunk):
            tasks.append((str(sd.path), sd.model_id, str(sd.root), name, params, taus, ids[k:k + chunk]))
    results = run_tasks(_run_cases, tasks, executor, label=name, unit="case", weights=[len(t[6]) for t in tasks],
                        progress=progress)
    return [r for chunk in results for r in chunk]
