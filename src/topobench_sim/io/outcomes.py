"""Outcome and prediction CSV files produced by any mapper in any language.

- outcomes: `case_id,type,success` (one row per case), optionally with `role,tau` (one row
  per case and threshold);
- predictions: `case_id,tau,prediction` (map index or −1), scored against a split.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from topobench_sim.errors import InputError
from topobench_sim.io.fields import read_csv_rows
from topobench_sim.records import CASE_TYPES, ROLES, Split
from topobench_sim.scoring.outcomes import Outcomes

OUTCOME_COLUMNS = ("case_id", "type", "success")
SWEEP_COLUMNS = ("role", "tau")
PREDICTION_COLUMNS = ("case_id", "tau", "prediction")


def _read_rows(path: Path, allowed: tuple[str, ...], required: tuple[str, ...]) -> tuple[list[str], list[tuple[int, dict[str, str]]]]:
    path = Path(path)
    if not path.is_file():
        raise InputError(path, "file not found", "check the path")
    lines = read_csv_rows(path)
    if not lines:
        raise InputError(path, "empty file", f"the first line must be the header {','.join(required)}")
    header = [h.strip() for h in lines[0]]
    for col in header:
        if col not in allowed:
            raise InputError(path, f"header: unknown column {col!r}", f"allowed columns: {','.join(allowed)}")
    if len(set(header)) != len(header):
        raise InputError(path, "header: a column appears twice")
    for col in required:
        if col not in header:
            raise InputError(path, f"header: missing column {col!r}", f"the header must contain {','.join(required)}")
    rows = []
    for line_no, row in enumerate(lines[1:], start=2):
        if not row or all(not c.strip() for c in row):
            continue
        if len(row) != len(header):
            raise InputError(path, f"line {line_no}: {len(row)} values for {len(header)} columns")
        rows.append((line_no, {h: v.strip() for h, v in zip(header, row)}))
    if not rows:
        raise InputError(path, "no data rows", "the file has a header but no outcomes")
    return header, rows


def _tau(path: Path, line_no: int, text: str) -> float:
    try:
        tau = float(text)
    except ValueError:
        raise InputError(path, f"line {line_no}, column 'tau': not a number: {text!r}") from None
    if not math.isfinite(tau):
        raise InputError(path, f"line {line_no}, column 'tau': {text} is not finite")
    return tau


def _complete_grid(path: Path, cells: dict[tuple[str, float], object], case_ids: list[str]) -> np.ndarray:
    taus = np.array(sorted({t for _, t in cells}))
    for cid in case_ids:
        for t in taus:
            if (cid, float(t)) not in cells:
                raise InputError(path, f"case {cid!r} has no row for tau={t:g}",
                                 "every case needs one row per threshold")
    return taus


def read_outcomes(path: Path) -> Outcomes:
    """Read an outcomes CSV; with `role,tau` columns it must hold one row per case and threshold."""
    path = Path(path)
    header, rows = _read_rows(path, OUTCOME_COLUMNS + SWEEP_COLUMNS, OUTCOME_COLUMNS)
    has_role, has_tau = "role" in header, "tau" in header
    if has_role != has_tau:
        raise InputError(path, f"header: column {'role' if has_role else 'tau'!r} without "
                         f"{'tau' if has_role else 'role'!r}", "a threshold sweep needs both role and tau")
    kinds: dict[str, tuple[int, int]] = {}
    cells: dict[tuple[str, float], bool] = {}
    for line_no, r in rows:
        cid = r["case_id"]
        if not cid:
            raise InputError(path, f"line {line_no}, column 'case_id': empty")
        if r["type"] not in CASE_TYPES:
            raise InputError(path, f"line {line_no}, column 'type': unknown type {r['type']!r}",
                             f"use one of {', '.join(CASE_TYPES)}")
        if r["success"] not in ("0", "1"):
            raise InputError(path, f"line {line_no}, column 'success': {r['success']!r} is not 0 or 1")
        role = -1
        if has_role:
            if r["role"] not in ROLES:
                raise InputError(path, f"line {line_no}, column 'role': unknown role {r['role']!r}",
                                 f"use one of {', '.join(ROLES)}")
            role = ROLES.index(r["role"])
        kind = (CASE_TYPES.index(r["type"]), role)
        if kinds.setdefault(cid, kind) != kind:
            raise InputError(path, f"line {line_no}: case {cid!r} changes its type or role between rows")
        tau = _tau(path, line_no, r["tau"]) if has_tau else 0.0
        if (cid, tau) in cells:
            raise InputError(path, f"line {line_no}: second row for case {cid!r}" + (f" at tau={tau:g}" if has_tau else ""),
                             "one row per case" + (" and threshold" if has_tau else ""))
        cells[(cid, tau)] = r["success"] == "1"
    case_ids = list(kinds)
    taus = _complete_grid(path, cells, case_ids) if has_tau else np.zeros(1)
    success = np.array([[cells[(c, float(t))] for t in taus] for c in case_ids], dtype=bool)
    return Outcomes(case_ids=tuple(case_ids), types=np.array([kinds[c][0] for c in case_ids]),
                    roles=np.array([kinds[c][1] for c in case_ids]) if has_role else None,
                    taus=taus if has_tau else None, success=success)


def read_predictions(path: Path, split: Split, split_dir: Path | str = "split") -> tuple[np.ndarray, np.ndarray]:
    """Read a predictions CSV for `split`: returns (taus ascending, pred of shape cases × taus in split order)."""
    path = Path(path)
    _, rows = _read_rows(path, PREDICTION_COLUMNS, PREDICTION_COLUMNS)
    by_id = {c.id: c for c in split.cases}
    cells: dict[tuple[str, float], int] = {}
    for line_no, r in rows:
        cid = r["case_id"]
        case = by_id.get(cid)
        if case is None:
            raise InputError(path, f"line {line_no}, column 'case_id': {cid!r} is not a case of {split_dir}")
        tau = _tau(path, line_no, r["tau"])
        try:
            pred = int(r["prediction"])
        except ValueError:
            raise InputError(path, f"line {line_no}, column 'prediction': {r['prediction']!r} is not an integer") from None
        if not -1 <= pred < case.n_map:
            raise InputError(path, f"line {line_no}, column 'prediction': {pred} is not -1 or a map index below {case.n_map}")
        if (cid, tau) in cells:
            raise InputError(path, f"line {line_no}: second row for case {cid!r} at tau={tau:g}")
        cells[(cid, tau)] = pred
    seen = {c for c, _ in cells}
    for case in split.cases:
        if case.id not in seen:
            raise InputError(path, f"case {case.id!r} of {split_dir} has no predictions", "predict every case of the split")
    taus = _complete_grid(path, cells, [c.id for c in split.cases])
    pred = np.array([[cells[(c.id, float(t))] for t in taus] for c in split.cases], dtype=np.int64)
    return taus, pred
