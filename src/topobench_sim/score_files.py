"""The `score` stage: outcomes or predictions from any mapper → figures, and optionally a run folder."""

from __future__ import annotations

import time
from pathlib import Path

from topobench_sim.io.atomic import staged_dir
from topobench_sim.io.outcomes import read_outcomes, read_predictions
from topobench_sim.io.results import Results, file_digest, run_record, stable_provenance, write_results
from topobench_sim.io.split import read_split
from topobench_sim.report.tables import summary_markdown
from topobench_sim.scoring.outcomes import outcomes_from_predictions
from topobench_sim.scoring.summary import ScoreSummary, summarise


def score_file(path: Path, split_dir: Path | None = None) -> ScoreSummary:
    """Score an outcomes CSV, or with `split_dir` a predictions CSV against that split's ground truth."""
    if split_dir is None:
        return summarise(read_outcomes(path))
    split = read_split(split_dir)
    taus, pred = read_predictions(path, split, split_dir)
    return summarise(outcomes_from_predictions(split.cases, taus, pred, split.params.d))


def write_score_run(summary: ScoreSummary, source: Path, out: Path, split_dir: Path | None = None,
                    force: bool = False, started: float | None = None) -> Path:
    """Write a run folder (results.json, sweep.csv, table.md, run.json) for one scored file; returns it."""
    started = time.time() if started is None else started
    inputs = {str(source): file_digest(source)}
    if split_dir is not None:
        inputs[str(Path(split_dir) / "cases.jsonl")] = file_digest(Path(split_dir) / "cases.jsonl")
    mapper = Path(source).stem
    results = Results(params={"source": str(source), "split": str(split_dir) if split_dir else None},
                      provenance=stable_provenance(None, inputs), mappers={mapper: summary.to_json()})
    with staged_dir(out, force) as tmp:
        write_results(results, {mapper: summary}, tmp, run_record(started))
        (tmp / "table.md").write_text(summary_markdown(summary), encoding="utf-8")
    return Path(out)
