"""Cached descriptors: `descriptors/<model-id>/<traversal>.npy` (float32, one L2-normalised row per
frame) with `<traversal>.index.json` holding each row's image hash, so a changed image invalidates its row."""

from __future__ import annotations

import hashlib
import io
from pathlib import Path

import numpy as np

from topobench_sim.errors import InputError
from topobench_sim.io.atomic import write_bytes_atomic, write_json_atomic
from topobench_sim.io.fields import Fields, load_json

DESCRIPTORS_SCHEMA = 1


def image_sha256(path: Path) -> str:
    """The hash that keys a descriptor row to the exact image bytes it was computed from."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def descriptor_paths(root: Path, model_id: str, traversal: str) -> tuple[Path, Path]:
    """(array path, index path) of one traversal's descriptors under a split or cache root."""
    folder = Path(root) / "descriptors" / model_id
    return folder / f"{traversal}.npy", folder / f"{traversal}.index.json"


def write_descriptors(root: Path, model_id: str, traversal: str, desc: np.ndarray, hashes: list[str]) -> None:
    """Store one traversal's descriptors and their image-hash index."""
    desc = np.asarray(desc, dtype=np.float32)
    if desc.ndim != 2 or desc.shape[0] != len(hashes):
        raise ValueError("one descriptor row per image hash")
    arr_path, idx_path = descriptor_paths(root, model_id, traversal)
    buf = io.BytesIO()
    np.save(buf, desc, allow_pickle=False)
    write_bytes_atomic(arr_path, buf.getvalue())
    write_json_atomic(idx_path, {"schema_version": DESCRIPTORS_SCHEMA, "model": model_id,
                                 "traversal": traversal, "dim": int(desc.shape[1]), "image_sha256": hashes})


def read_descriptors(root: Path, model_id: str, traversal: str) -> tuple[np.ndarray, list[str]]:
    """Load one traversal's descriptors and their image hashes, checking shape and normalisation."""
    arr_path, idx_path = descriptor_paths(root, model_id, traversal)
    f = Fields(load_json(idx_path), idx_path)
    f.reject_unknown({"schema_version", "model", "traversal", "dim", "image_sha256"})
    f.schema("schema_version", DESCRIPTORS_SCHEMA)
    hashes = f.list("image_sha256")
    if not arr_path.is_file():
        raise InputError(arr_path, "file not found", "re-run `topobench embed`")
    try:
        desc = np.load(arr_path, allow_pickle=False)
    except (ValueError, OSError) as exc:
        raise InputError(arr_path, f"not a readable .npy array: {exc}", "re-run `topobench embed`") from None
    if desc.dtype != np.float32 or desc.ndim != 2 or desc.shape != (len(hashes), f.int("dim")):
        raise InputError(arr_path, f"shape {desc.shape} {desc.dtype} does not match its index "
                         f"({len(hashes)} rows of dimension {f.int('dim')}, float32)", "re-run `topobench embed`")
    norms = np.linalg.norm(desc, axis=1)
    if not np.all(np.abs(norms - 1) < 1e-3):
        raise InputError(arr_path, "rows are not L2-normalised", "re-run `topobench embed`")
    return desc, hashes
