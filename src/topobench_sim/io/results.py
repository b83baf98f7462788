"""Run folders: `results.json` (figures, parameters, provenance), `sweep.csv`, `run.json` (DESIGN §2).

results.json holds only what the inputs determine, so the same inputs and seed give the same
bytes; the host, start time and wall time of a run go to run.json beside it.
"""

from __future__ import annotations

import csv
import io
import platform
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path

from topobench_sim import __version__
from topobench_sim.errors import InputError
from topobench_sim.io.atomic import dumps_json
from topobench_sim.io.fields import Fields, load_json
from topobench_sim.records import CASE_TYPES, RESULTS_SCHEMA
from topobench_sim.scoring.summary import ScoreSummary

SWEEP_HEADER = ("mapper", "tau", "role") + CASE_TYPES + ("bla",)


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


def stable_provenance(seed: int | None, inputs: dict[str, str]) -> dict:
    """Provenance that does not change between identical runs: version, commit, seed, input digests."""
    return {"package": "topobench-sim", "version": __version__, "git_commit": git_commit(),
            "seed": seed, "inputs": inputs}


def run_record(started: float) -> dict:
    """The per-run facts that do vary: host, start time and wall time."""
    return {"host": platform.node(), "python": platform.python_version(),
            "started_unix": round(started, 3), "wall_s": round(time.time() - started, 3)}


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


def write_results(results: Results, summaries: dict[str, ScoreSummary], run_dir: Path, run: dict) -> None:
    """Write results.json, sweep.csv and run.json into an (already staged) run folder."""
    run_dir = Path(run_dir)
    (run_dir / "results.json").write_text(dumps_json(results.to_json()), encoding="utf-8")
    (run_dir / "sweep.csv").write_text(sweep_csv_text(summaries), encoding="utf-8")
    (run_dir / "run.json").write_text(dumps_json(run), encoding="utf-8")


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
