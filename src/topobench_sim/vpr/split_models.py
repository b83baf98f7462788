"""The models a split is typed and mapped with: each a shipped or plug-in VPR model whitened on
traversals that are not evaluated (DESIGN §3, score scale), its transform stored in the split as
`whitening/<base-model-id>.npz`, its descriptors under `descriptors/<model-id>/`."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from topobench_sim.errors import InputError
from topobench_sim.vpr.model import VPRModel
from topobench_sim.vpr.whitening import WhitenedModel, fit_whitening, load_whitening

WHITENING_DIR = "whitening"


def whitening_path(split_dir: Path, base_id: str) -> Path:
    """Where a split keeps the whitening of one base model."""
    return Path(split_dir) / WHITENING_DIR / f"{base_id}.npz"


def whitened_model(base: VPRModel, train_dirs: Sequence[Path], dim: int, store: Path, progress: bool = True,
                   cache_root: Path | None = None) -> WhitenedModel:
    """`base` whitened to `dim` dimensions on the frames of `train_dirs`: the transform at `store` when
    it is there (a resumed run), else fitted and written there."""
    from topobench_sim.vpr.cache import embed_traversal

    if Path(store).is_file():
        return WhitenedModel(base, load_whitening(store))
    train = np.concatenate([embed_traversal(base, Path(t), progress=progress, root=cache_root) for t in train_dirs])
    if len(train) < 3:
        raise InputError(train_dirs[0], f"{len(train)} frames to fit a whitening on", "give longer training traversals")
    w = fit_whitening(train, min(dim, train.shape[1], len(train) - 1), base.id)
    w.save(store)
    return WhitenedModel(base, w)


def split_model(split_dir: Path, name: str) -> VPRModel | None:
    """The model `name` as a split stored it (whitened with the split's transform), or None when the
    split holds no whitening for it."""
    from topobench_sim.vpr.registry import get_model

    base = get_model(name)
    path = whitening_path(split_dir, base.id)
    return WhitenedModel(base, load_whitening(path)) if path.is_file() else None


def prepare_split_model(split_dir: Path, name: str | None, progress: bool = True) -> tuple[str, Path]:
    """(model id, descriptor root) of model `name` for a split, so that every traversal's descriptors
    can be read: the split's typing model (None) or a model the split stores are read where they are;
    any other model is whitened on the split's training traversals (or, without any, on its map
    traversals) and embedded into a cache outside the split — evaluation never writes into its input."""
    import hashlib

    from topobench_sim.io.descriptors import descriptor_paths, image_sha256
    from topobench_sim.io.traversal import read_frames
    from topobench_sim.io.split import read_split
    from topobench_sim.vpr.cache import embed_traversal
    from topobench_sim.vpr.files import cache_dir
    from topobench_sim.vpr.registry import get_model

    split_dir = Path(split_dir)
    split = read_split(split_dir)
    names = sorted({r.traversal for c in split.cases for r in (c.map, c.intermediate, c.test) if r.frames})
    if name is None:
        return split.params.model, split_dir
    stored = split_model(split_dir, name)
    if stored is not None and all(descriptor_paths(split_dir, stored.id, n)[1].is_file() for n in names):
        return stored.id, split_dir
    base = get_model(name)
    model = stored
    train = [split_dir / "training" / "traversals" / t for t in split.recipe.get("training", [])]
    train = train or [split_dir / "traversals" / m for m in sorted({c.map.traversal for c in split.cases})]
    # The cache is keyed by the split's place and by the very images a whitening is fitted on, so a
    # split rebuilt in the same folder never reuses a whitening fitted on its old images.
    key = hashlib.sha256(str(split_dir.resolve()).encode())
    for t in (train if model is None else ()):
        for f in read_frames(t / "frames.csv"):
            key.update(image_sha256(t / f.image).encode())
    root = cache_dir() / "splits" / key.hexdigest()[:16]
    if model is None:
        model = whitened_model(base, train, 64, whitening_path(root, base.id), progress, cache_root=root)
    for n in names:
        embed_traversal(model, split_dir / "traversals" / n, progress=progress, root=root)
    return model.id, root


def fit_whitening_file(paths: Sequence[Path], name: str, dim: int, out: Path, force: bool = False,
                       progress: bool = True):
    """`topobench vpr whiten`: PCA whitening of model `name` fitted on every frame under `paths`
    (splits or traversals that are not evaluated), written to `out`; returns (whitening, frames)."""
    from topobench_sim.io.atomic import refuse_overwrite
    from topobench_sim.vpr.cache import embed_path
    from topobench_sim.vpr.registry import get_model

    refuse_overwrite(out, force)
    model = get_model(name)
    desc = np.concatenate([d for p in paths for d in embed_path(model, p, progress=progress).values()])
    if len(desc) <= dim:
        raise InputError(paths[0], f"{len(desc)} training frames for {dim} dimensions", "add traversals or lower --dim")
    w = fit_whitening(desc, dim, model.id)
    w.save(out)
    return w, len(desc)
