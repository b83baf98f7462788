"""Score streams and graph files from mappers in any language (docs/formats.md).

- stream: one row per case and test keyframe, `case_id,frame,node,score` (CSV with that header, or
  JSONL objects with those keys): after test keyframe `frame` (0…L−1) the mapper proposes map index
  `node` (−1: none) with confidence `score` (larger = surer; empty or ignored when node is −1). The
  benchmark applies the accept-and-hold rule over a τ grid itself.
- graph: `case_id,a,b` (CSV), one row per edge of the graph a mapper built for a case; nodes are
  stream indices (map indices 0…N+I−1, then the test keyframes).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from topobench_sim.errors import InputError
from topobench_sim.io.fields import read_csv_rows, read_jsonl
from topobench_sim.records import Case

STREAM_COLUMNS = ("case_id", "frame", "node", "score")
GRAPH_COLUMNS = ("case_id", "a", "b")


def _records(path: Path, columns: tuple[str, ...]):
    """(line number, {column: text}) of a CSV with exactly `columns`, or of a JSONL file."""
    path = Path(path)
    if not path.is_file():
        raise InputError(path, "file not found", "check the path")
    if path.suffix.lower() in (".jsonl", ".ndjson"):
        for line_no, obj in read_jsonl(path):
            if not isinstance(obj, dict) or set(obj) != set(columns):
                raise InputError(path, f"line {line_no}: expected an object with keys {', '.join(columns)}")
            yield line_no, {k: "" if obj[k] is None else str(obj[k]) for k in columns}
        return
    rows = read_csv_rows(path)
    if not rows or tuple(c.strip() for c in rows[0]) != columns:
        raise InputError(path, "header: expected " + ",".join(columns), "the first line names the columns")
    for line_no, row in enumerate(rows[1:], start=2):
        if not row or all(not c.strip() for c in row):
            continue
        if len(row) != len(columns):
            raise InputError(path, f"line {line_no}: {len(row)} values for {len(columns)} columns")
        yield line_no, {k: v.strip() for k, v in zip(columns, row)}


def _int(path: Path, line_no: int, col: str, text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise InputError(path, f"line {line_no}, column '{col}': not an integer: {text!r}") from None


def _case_index(path: Path, line_no: int, r: dict[str, str], by_id: dict[str, int]) -> int:
    i = by_id.get(r["case_id"])
    if i is None:
        raise InputError(path, f"line {line_no}: case {r['case_id']!r} is not in the split")
    return i


def read_stream(path: Path, cases: list[Case]) -> tuple[np.ndarray, np.ndarray]:
    """(node, score) arrays of shape (cases, L) for the cases in order (L: the longest test sequence;
    shorter cases are padded with node −1); every test keyframe of every case must be there once."""
    by_id = {c.id: i for i, c in enumerate(cases)}
    width = max(len(c.test.frames) for c in cases)
    node = np.full((len(cases), width), -2, np.int64)
    score = np.full((len(cases), width), -np.inf)
    for line_no, r in _records(path, STREAM_COLUMNS):
        i = _case_index(path, line_no, r, by_id)
        c = cases[i]
        t, j = _int(path, line_no, "frame", r["frame"]), _int(path, line_no, "node", r["node"])
        if not 0 <= t < len(c.test.frames):
            raise InputError(path, f"line {line_no}: frame {t} is not a test keyframe of {c.id} (0…{len(c.test.frames) - 1})")
        if not -1 <= j < c.n_map:
            raise InputError(path, f"line {line_no}: node {j} is not −1 or a map index of {c.id} below {c.n_map}")
        if node[i, t] != -2:
            raise InputError(path, f"line {line_no}: case {c.id} frame {t} appears twice")
        s = -math.inf
        if j >= 0:
            try:
                s = float(r["score"])
            except ValueError:
                raise InputError(path, f"line {line_no}, column 'score': not a number: {r['score']!r}") from None
            if not math.isfinite(s):
                raise InputError(path, f"line {line_no}, column 'score': {r['score']} is not finite")
        node[i, t], score[i, t] = j, s
    for i, c in enumerate(cases):
        missing = [t for t in range(len(c.test.frames)) if node[i, t] == -2]
        if missing:
            raise InputError(path, f"case {c.id}: no row for test keyframe {missing[0]}", "one row per case and frame")
        node[i, len(c.test.frames):] = -1
    return node, score


def read_graphs(path: Path, cases: list[Case]) -> list[tuple[np.ndarray, np.ndarray] | None]:
    """Per case, (nodes, edges) of the graph the file gives (None for a case with no edges)."""
    by_id = {c.id: i for i, c in enumerate(cases)}
    edges: list[list[tuple[int, int]]] = [[] for _ in cases]
    for line_no, r in _records(path, GRAPH_COLUMNS):
        i = _case_index(path, line_no, r, by_id)
        c = cases[i]
        a, b = _int(path, line_no, "a", r["a"]), _int(path, line_no, "b", r["b"])
        top = c.n_map + len(c.test.frames)
        if not (0 <= a < top and 0 <= b < top):
            raise InputError(path, f"line {line_no}: nodes must be stream indices of {c.id} below {top}")
        edges[i].append((a, b))
    out = []
    for e in edges:
        if not e:
            out.append(None)
            continue
        arr = np.array(e, np.int64)
        out.append((np.unique(arr), arr))
    return out
