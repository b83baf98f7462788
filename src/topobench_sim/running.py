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
from topobench_sim.errors import InputError
from topobench_sim.mappers import Mapper, get_mapper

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


@dataclass(frozen=True)
class MapperSpec:
    """Which mapper to run: a registered one by name with its parameters, or a mapper object (the
    Python API's own mappers; `params` then only records what the object says of itself)."""

    name: str
    params: dict
    obj: Mapper | None = None

    def build(self) -> Mapper:
        """The mapper, not yet fitted."""
        return self.obj if self.obj is not None else get_mapper(self.name, **self.params)

    @classmethod
    def of(cls, mapper: "str | Mapper | MapperSpec", params: dict | None = None) -> "MapperSpec":
        """A spec from a registered name (with parameters), a mapper object, or a spec."""
        if isinstance(mapper, MapperSpec):
            return mapper
        if isinstance(mapper, str):
            return cls(mapper, dict(params or {}))
        if not isinstance(mapper, Mapper):
            raise InputError(repr(mapper), "not a mapper", "give a name, or an object with name, score_range and run()")
        return cls(str(mapper.name), {"object": repr(mapper)}, mapper)


def fitted_mapper(spec: MapperSpec, data: SplitData) -> Mapper:
    """The mapper, fitted on the split's training images when it learns from appearance."""
    mapper = spec.build()
    fit = getattr(mapper, "fit", None)
    return fit(data.training()) if callable(fit) else mapper


def _run_cases(args) -> list[CaseRun]:
    split_path, model_id, root, spec, taus, case_ids = args
    data = SplitData(split_path, model_id, root)
    mapper = fitted_mapper(spec, data)
    by_id = {c.id: c for c in data.split.cases}
    out = []
    for cid in case_ids:
        res = mapper.run(data.view(by_id[cid]), taus)
        out.append(CaseRun(cid, res.pred.astype(np.int64), res.per_frame.astype(np.int64), res.graphs))
    return out


def run_mapper(splits: Sequence[SplitData], spec: MapperSpec, taus: np.ndarray,
               executor: Executor = Executor(), progress: bool = True) -> list[CaseRun]:
    """Every case of every split through one mapper; results in split then case order."""
    tasks = []
    workers = executor.jobs if executor.kind == "local" else max(executor.jobs, 8)
    for sd in splits:
        ids = [c.id for c in sd.split.cases]
        chunk = max(1, len(ids) // (workers * 4)) if workers > 1 else len(ids)
        for k in range(0, len(ids), chunk):
            tasks.append((str(sd.path), sd.model_id, str(sd.root), spec, taus, ids[k:k + chunk]))
    results = run_tasks(_run_cases, tasks, executor, label=spec.name, unit="case", weights=[len(t[5]) for t in tasks],
                        progress=progress)
    return [r for chunk in results for r in chunk]
