"""Run folders: `results.json` (figures, parameters, provenance), `sweep.csv`, `run.json` (DESIGN §2).

results.json holds only what the inputs determine, so the same inputs and seed give the same
bytes; the host, start time and wall time of a run go to run.json beside it.
"""

from __future__ import annotations

import csv
import hashlib
import io
import os
import platform
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from topobench_sim.version import __version__
from topobench_sim.errors import InputError
from topobench_sim.io.atomic import dumps_json
from topobench_sim.io.fields import Fields, load_json
from topobench_sim.records import CASE_TYPES, RESULTS_SCHEMA
from topobench_sim.scoring.summary import ScoreSummary

SWEEP_HEADER = ("mapper", "tau", "role") + CASE_TYPES + ("bla",)
PREDICTIONS_SCHEMA = 1


@dataclass(frozen=True)
class Results:
    """One run's record: its parameters, stable provenance and every figure, keyed by mapper."""

    params: dict
    provenance: dict
    mappers: dict[str, dict]
    schema_version: int = RESULTS_SCHEMA

    def to_json(self) -> dict:
        """The results.json document."""
        return {"schema_version": self.schema_version, "params": self.params,
                "provenance": self.provenance, "mappers": self.mappers}


def git_commit(path: Path | None = None) -> str | None:
    """The commit of the source tree that produced a result, when it is a git checkout."""
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=path or Path(__file__).parent,
                             capture_output=True, text=True, timeout=5, check=True)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() or None


def file_digest(path: Path) -> str:
    """sha256 of a file, recorded as provenance of what was scored."""
    return "sha256:" + hashlib.sha256(Path(path).read_bytes()).hexdigest()


def stable_provenance(seed: int | None, inputs: dict[str, str]) -> dict:
    """Provenance that does not change between identical runs: version, commit, seed, input digests."""
    return {"package": "topobench-sim", "version": __version__, "git_commit": git_commit(),
            "seed": seed, "inputs": inputs}


def run_record(started: float, mapper_s: dict[str, float] | None = None) -> dict:
    """The per-run facts that do vary: host, start time, wall time (and each mapper's wall seconds)."""
    doc = {"host": platform.node(), "python": platform.python_version(), "cpus": os.cpu_count(),
           "started_unix": round(started, 3), "wall_s": round(time.time() - started, 3)}
    if mapper_s:
        doc["mapper_wall_s"] = dict(mapper_s)
    return doc


def sweep_csv_text(summaries: dict[str, ScoreSummary]) -> str:
    """sweep.csv: one row per mapper, threshold and role with per-type accuracy and BLA (empty = undefined)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(SWEEP_HEADER)
    for mapper, summary in summaries.items():
        for row in summary.sweep:
            for role, fig in (("val", row.val), ("test", row.test)):
                rates = [fig.rates[t].rate for t in CASE_TYPES]
                w.writerow([mapper, repr(row.tau), role] + ["" if r is None else repr(r) for r in rates]
                           + ["" if fig.bla is None else repr(fig.bla)])
    return buf.getvalue()


def write_results(results: Results, summaries: dict[str, ScoreSummary], run_dir: Path, run: dict,
                  predictions: dict[str, "Predictions"] | None = None) -> None:
    """Write results.json, sweep.csv, run.json and predictions/ into an (already staged) run folder."""
    run_dir = Path(run_dir)
    (run_dir / "results.json").write_text(dumps_json(results.to_json()), encoding="utf-8")
    (run_dir / "sweep.csv").write_text(sweep_csv_text(summaries), encoding="utf-8")
    for name, p in (predictions or {}).items():
        save_predictions(run_dir, name, p)
    (run_dir / "run.json").write_text(dumps_json(run), encoding="utf-8")


@dataclass(frozen=True)
class MapperResult:
    """One mapper's entry of results.json: its parameters, score range and label, the share of cases
    it answered per τ, its summary, and figures per split, per environment and of its graphs."""

    params: dict
    summary: ScoreSummary
    score_range: tuple[float, float] | None = None
    score_label: str | None = None
    answered: tuple[float, ...] | None = None
    extra: dict = field(default_factory=dict)

    def to_json(self) -> dict:
        """The mapper's object in results.json (fields that do not apply are left out)."""
        head: dict = {"params": self.params}
        if self.score_range is not None:
            head["score_range"] = list(self.score_range)
        if self.score_label is not None:
            head["score_label"] = self.score_label
        if self.answered is not None:
            head["answered"] = list(self.answered)
        return {**head, **self.summary.to_json(), **self.extra}

    @classmethod
    def from_json(cls, doc: dict) -> "MapperResult":
        """The record `to_json` wrote."""
        summary_keys = {"types", "bla", "bla_reason", "headline", "sweep", "operating_points"}
        head = {"params", "score_range", "score_label", "answered"}
        return cls(params=doc.get("params", {}), summary=ScoreSummary.from_json(doc),
                   score_range=tuple(doc["score_range"]) if doc.get("score_range") else None,
                   score_label=doc.get("score_label"),
                   answered=tuple(doc["answered"]) if doc.get("answered") is not None else None,
                   extra={k: v for k, v in doc.items() if k not in summary_keys | head})


@dataclass(frozen=True)
class Predictions:
    """One mapper's decisions in a run: `pred[i, j]` is the map index (or −1) case `case_ids[i]` got at
    threshold `taus[j]` (ascending); `per_frame[i, j, t]`, when known, its localization after test
    keyframe t (−1 before any, and past the case's own last keyframe when cases differ in length)."""

    case_ids: tuple[str, ...]
    taus: np.ndarray
    pred: np.ndarray
    per_frame: np.ndarray | None = None

    def at(self, tau: float) -> dict[str, int]:
        """Each case's decision at the grid threshold nearest `tau`."""
        ti = int(np.argmin(np.abs(self.taus - tau)))
        return dict(zip(self.case_ids, (int(v) for v in self.pred[:, ti])))


def save_predictions(run_dir: Path, name: str, p: Predictions) -> Path:
    """Write `predictions/<name>.npz` (case_ids, taus, pred and the schema version) into a run folder."""
    path = Path(run_dir) / "predictions" / f"{name}.npz"
    path.parent.mkdir(parents=True, exist_ok=True)
    arrays = {"schema_version": np.array(PREDICTIONS_SCHEMA), "case_ids": np.array(p.case_ids), "taus": p.taus,
              "pred": p.pred}
    if p.per_frame is not None:  # int16 when every index fits: a full benchmark's sweep stays ~1 MB a mapper
        small = p.per_frame.size == 0 or p.per_frame.max() < np.iinfo(np.int16).max
        arrays["per_frame"] = p.per_frame.astype(np.int16 if small else np.int32)
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    path.write_bytes(buf.getvalue())
    return path


def load_predictions(run_dir: Path, name: str) -> Predictions:
    """Read a run's `predictions/<name>.npz`, checking its schema version and shapes."""
    path = Path(run_dir) / "predictions" / f"{name}.npz"
    if not path.is_file():
        raise InputError(path, "file not found", "the run has no predictions for this mapper")
    try:
        with np.load(path, allow_pickle=False) as z:
            version = int(z["schema_version"]) if "schema_version" in z else None
            ids, taus, pred = z["case_ids"], z["taus"], z["pred"]
            per_frame = z["per_frame"].astype(np.int64) if "per_frame" in z else None
    except (KeyError, ValueError, OSError) as exc:
        raise InputError(path, f"not a predictions archive: {exc}", "evaluate the run again") from None
    if version != PREDICTIONS_SCHEMA:
        raise InputError(path, f"schema version {version} is not supported",
                         f"this topobench reads version {PREDICTIONS_SCHEMA}; evaluate the run again")
    if pred.ndim != 2 or pred.shape != (len(ids), len(taus)) or pred.dtype.kind != "i":
        raise InputError(path, f"pred {pred.shape} {pred.dtype} does not fit {len(ids)} cases × {len(taus)} thresholds")
    if per_frame is not None and (per_frame.ndim != 3 or per_frame.shape[:2] != pred.shape):
        raise InputError(path, f"per_frame {per_frame.shape} does not fit pred {pred.shape}")
    return Predictions(tuple(str(i) for i in ids), taus, pred, per_frame)


def read_results(path: Path) -> Results:
    """Read a results.json (or the run folder holding it), checking its schema version."""
    path = Path(path)
    if path.is_dir():
        path = path / "results.json"
    f = Fields(load_json(path), path)
    f.reject_unknown({"schema_version", "params", "provenance", "mappers"})
    f.schema("schema_version", RESULTS_SCHEMA)
    mappers = f.raw("mappers")
    if not isinstance(mappers, dict) or not mappers:
        raise InputError(path, "field 'mappers': expected a non-empty object")
    for name, fig in mappers.items():
        Fields(fig, path, f"mapper {name!r}")
    return Results(params=f.obj("params").data, provenance=f.obj("provenance").data, mappers=mappers)
