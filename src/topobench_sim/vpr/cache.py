"""Descriptors computed once per (model id, image) and kept beside the traversals that own them.

A traversal `ROOT/traversals/<name>/` (a split, or any folder of traversals) keeps its rows in
`ROOT/descriptors/<model-id>/<name>.npy`; a lone traversal folder `DIR/<name>/` in
`DIR/descriptors/<model-id>/<name>.npy`. Rows whose image hash is unchanged are reused.
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from topobench_sim.errors import InputError
from topobench_sim.io.descriptors import descriptor_paths, image_sha256, read_descriptors, write_descriptors
from topobench_sim.io.traversal import read_frames
from topobench_sim.vpr.images import load_rgb
from topobench_sim.vpr.model import VPRModel
from topobench_sim.vpr.precomputed import PrecomputedModel
from topobench_sim.vpr.whitening import WhitenedModel

log = logging.getLogger(__name__)


def descriptor_root(traversal_dir: Path) -> Path:
    """The folder whose `descriptors/` holds this traversal's rows."""
    traversal_dir = Path(traversal_dir).resolve()
    parent = traversal_dir.parent
    return parent.parent if parent.name == "traversals" else parent


def _cached_rows(root: Path, model_id: str, name: str) -> dict[str, np.ndarray]:
    arr_path, idx_path = descriptor_paths(root, model_id, name)
    if not idx_path.is_file():
        return {}
    try:
        desc, hashes = read_descriptors(root, model_id, name)
    except InputError as exc:
        log.warning("ignoring unusable cache: %s", exc)
        return {}
    return dict(zip(hashes, desc))


def embed_traversal(model: VPRModel, traversal_dir: Path, batch: int = 8, progress: bool = True,
                    root: Path | None = None) -> np.ndarray:
    """Descriptors of every frame of a traversal (rows in frames.csv order), embedding only new images.
    They are cached under `root/descriptors/` (default: the folder that owns the traversal)."""
    traversal_dir = Path(traversal_dir)
    frames = read_frames(traversal_dir / "frames.csv")
    root, name = (descriptor_root(traversal_dir) if root is None else Path(root)), traversal_dir.name
    paths = [traversal_dir / f.image for f in frames]
    hashes = [image_sha256(p) for p in paths]
    cached = _cached_rows(root, model.id, name)
    missing = [i for i, h in enumerate(hashes) if h not in cached]
    if not missing and len(cached) == len(set(hashes)) and descriptor_paths(root, model.id, name)[0].is_file():
        return np.stack([cached[h] for h in hashes]).astype(np.float32)
    if missing:
        if isinstance(model, PrecomputedModel):  # descriptors computed elsewhere: every row from its file
            new = model.rows(name, hashes)[missing]
        elif isinstance(model, WhitenedModel):
            base = embed_traversal(model.base, traversal_dir, batch, progress, root)
            new = model.whitening.apply(base[missing])
        else:
            new = _embed_files(model, [paths[i] for i in missing], batch, progress, name)
        for i, row in zip(missing, new):
            cached[hashes[i]] = row
    desc = np.stack([cached[h] for h in hashes]).astype(np.float32)
    write_descriptors(root, model.id, name, desc, hashes)
    log.info("%s: embedded %d of %d frames with %s", name, len(missing), len(frames), model.id)
    return desc


def _embed_files(model: VPRModel, paths: list[Path], batch: int, progress: bool, label: str) -> np.ndarray:
    """Embed image files batch by batch, the next batch decoded in a thread while the model runs on this
    one (OpenCV and onnxruntime release the GIL; decoding had stalled the model for a third of its time).
    The same batches in the same order: the same rows."""
    from concurrent.futures import ThreadPoolExecutor

    from tqdm import tqdm

    chunks = [paths[start:start + batch] for start in range(0, len(paths), batch)]
    out = []
    bar = tqdm(total=len(paths), desc=f"embed {label}", unit="img", disable=None if progress else True, leave=False)
    with ThreadPoolExecutor(max_workers=1, thread_name_prefix="decode") as decoder:
        ahead = decoder.submit(_load_all, chunks[0]) if chunks else None
        for i, chunk in enumerate(chunks):
            images = ahead.result()
            ahead = decoder.submit(_load_all, chunks[i + 1]) if i + 1 < len(chunks) else None
            out.append(model.embed(images, batch=batch))
            bar.update(len(chunk))
    bar.close()
    return np.concatenate(out) if out else np.zeros((0, model.dim), np.float32)


def _load_all(paths: list[Path]) -> list[np.ndarray]:
    return [load_rgb(p) for p in paths]


def traversal_dirs(path: Path) -> list[Path]:
    """The traversals of a split (or any folder with `traversals/`), or the one traversal given."""
    path = Path(path)
    if (path / "frames.csv").is_file():
        return [path]
    if (path / "traversals").is_dir():
        dirs = sorted(p for p in (path / "traversals").iterdir() if (p / "frames.csv").is_file())
        if dirs:
            return dirs
    raise InputError(path, "neither a traversal (frames.csv) nor a split with traversals/",
                     "pass a split folder or a traversal folder")


def embed_path(model: VPRModel, path: Path, batch: int = 8, progress: bool = True) -> dict[str, np.ndarray]:
    """Embed every traversal under `path` (a split or a traversal); returns name → descriptors."""
    return {d.name: embed_traversal(model, d, batch, progress) for d in traversal_dirs(path)}

