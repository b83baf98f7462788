"""The models a split is typed and mapped with: each a shipped or plug-in VPR model fitted on
traversals that are not evaluated (DESIGN §3, score scale) — PCA-whitened, or, for a patch model,
given a VLAD vocabulary — its fitted file stored in the split as `whitening/<base-model-id>.npz` or
`vocabulary/<base-model-id>.npz`, its descriptors under `descriptors/<model-id>/`."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from topobench_sim.errors import InputError
from topobench_sim.vpr.model import VPRModel
from topobench_sim.vpr.vlad import PatchModel, VladModel, Vocabulary, fit_vocabulary, load_vocabulary
from topobench_sim.vpr.whitening import WhitenedModel, fit_whitening, load_whitening

WHITENING_DIR = "whitening"
VOCABULARY_DIR = "vocabulary"
VOCABULARY_FRAMES = 600  # frames a vocabulary is fitted on at most, evenly spread (docs/vpr.md: measured)
VOCABULARY_SEED = 0
FRAMES_PER_WHITENED_DIM = 4  # a whitening keeps at most frames/4 dimensions (docs/vpr.md: 64 on 111 frames is degenerate)


def whitening_path(split_dir: Path, base_id: str) -> Path:
    """Where a split keeps the whitening of one base model."""
    return Path(split_dir) / WHITENING_DIR / f"{base_id}.npz"


def fit_path(split_dir: Path, base) -> Path:
    """Where a split keeps what `base` is fitted with: its vocabulary (a patch model) or its whitening."""
    folder = VOCABULARY_DIR if isinstance(base, PatchModel) else WHITENING_DIR
    return Path(split_dir) / folder / f"{base.id}.npz"


def load_fitted(base, path: Path) -> VPRModel:
    """`base` with the fitted file at `path`: a VLAD vocabulary for a patch model, else a whitening."""
    if isinstance(base, PatchModel):
        return VladModel(base, load_vocabulary(path, base.id))
    return WhitenedModel(base, load_whitening(path))


def _frames_of(train_dirs: Sequence[Path]) -> list[Path]:
    from topobench_sim.io.traversal import read_frames

    return [Path(t) / f.image for t in train_dirs for f in read_frames(Path(t) / "frames.csv")]


def spread(n: int, m: int) -> np.ndarray:
    """m indices evenly spread over range(n) (all of them when n ≤ m)."""
    if n <= m:
        return np.arange(n)
    return np.unique(np.round(np.linspace(0, n - 1, m)).astype(np.int64))


def vocabulary_from_frames(base: PatchModel, images: Sequence[Path], k: int, max_frames: int = VOCABULARY_FRAMES,
                           seed: int = VOCABULARY_SEED, progress: bool = True) -> Vocabulary:
    """A vocabulary of k centres fitted on the patches of at most `max_frames` of `images`, evenly spread."""
    from tqdm import tqdm

    from topobench_sim.vpr.images import load_rgb

    chosen = [images[i] for i in spread(len(images), max_frames)]
    if len(chosen) * getattr(base, "tokens", 1) < k:
        raise InputError(images[0] if images else "vocabulary", f"{len(chosen)} frames to fit {k} centres on",
                         "give longer training traversals or a smaller --k")
    parts = []
    for a in tqdm(range(0, len(chosen), 8), desc="vocabulary", unit="batch", disable=None if progress else True,
                  leave=False):
        parts.append(base.patches([load_rgb(p) for p in chosen[a:a + 8]], 8).reshape(-1, base.dim))
    return fit_vocabulary(np.concatenate(parts), k, base.id, seed=seed, frames=len(chosen))


def fitted_model(base, train_dirs: Sequence[Path], store_root: Path, *, dim: int = 64, k: int | None = None,
                 progress: bool = True, cache_root: Path | None = None) -> VPRModel:
    """`base` as a split scores with it, fitted on the frames of `train_dirs` (never evaluated): its VLAD
    vocabulary of k centres (a patch model; k defaults to the model's own) or its PCA whitening to
    `dim` dimensions — the stored file under `store_root` when it is there (a resumed run), else fitted
    and written there."""
    store = fit_path(store_root, base)
    if store.is_file():
        return load_fitted(base, store)
    if isinstance(base, PatchModel):
        vocab = vocabulary_from_frames(base, _frames_of(train_dirs), k or base.vocabulary_k, progress=progress)
        vocab.save(store)
        return VladModel(base, vocab)
    return whitened_model(base, train_dirs, dim, store, progress, cache_root)


def whitening_dim(dim: int, frames: int) -> int:
    """The dimensions a whitening fitted on `frames` frames keeps: `dim`, or frames/4 when that is fewer,
    so that every kept component's variance rests on at least four frames. Measured on the real corridor
    (111 map frames, EfficientNet-Lite0): recall@1 0.40 whitened to 64 dimensions, 0.48 to 24, 0.51 to 32."""
    return max(2, min(dim, frames // FRAMES_PER_WHITENED_DIM))


def whitened_model(base: VPRModel, train_dirs: Sequence[Path], dim: int, store: Path, progress: bool = True,
                   cache_root: Path | None = None) -> WhitenedModel:
    """`base` whitened to `dim` dimensions (fewer for few frames: `whitening_dim`) on the frames of
    `train_dirs`: the transform at `store` when it is there (a resumed run), else fitted and written there."""
    from topobench_sim.vpr.cache import embed_traversal

    if Path(store).is_file():
        return WhitenedModel(base, load_whitening(store))
    train = np.concatenate([embed_traversal(base, Path(t), progress=progress, root=cache_root) for t in train_dirs])
    if len(train) < 3:
        raise InputError(train_dirs[0], f"{len(train)} frames to fit a whitening on", "give longer training traversals")
    w = fit_whitening(train, min(whitening_dim(dim, len(train)), train.shape[1]), base.id)
    w.save(store)
    return WhitenedModel(base, w)


def split_model(split_dir: Path, name: str) -> VPRModel | None:
    """The model `name` as a split stored it (with the split's whitening or vocabulary), or None when the
    split holds none for it."""
    from topobench_sim.vpr.registry import get_model

    base = get_model(name)
    path = fit_path(split_dir, base)
    return load_fitted(base, path) if path.is_file() else None


def prepare_split_model(split_dir: Path, name: str | None, progress: bool = True) -> tuple[str, Path]:
    """(model id, descriptor root) of model `name` for a split, so that every traversal's descriptors
    can be read: the split's typing model (None) or a model the split stores are read where they are;
    any other model is fitted (whitening or vocabulary) on the split's training traversals (or, without
    any, on its map traversals) and embedded into a cache outside the split — evaluation never writes
    into its input."""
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
    # The cache is keyed by the split's place and by the very images a transform is fitted on, so a
    # split rebuilt in the same folder never reuses one fitted on its old images.
    key = hashlib.sha256(str(split_dir.resolve()).encode())
    for t in (train if model is None else ()):
        for f in read_frames(t / "frames.csv"):
            key.update(image_sha256(t / f.image).encode())
    root = cache_dir() / "splits" / key.hexdigest()[:16]
    if model is None:
        model = fitted_model(base, train, root, progress=progress, cache_root=root)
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
    if isinstance(model, PatchModel):
        raise InputError(name, "is a patch model: it is fitted with a VLAD vocabulary, not a whitening",
                         "use `topobench vpr vocabulary`")
    desc = np.concatenate([d for p in paths for d in embed_path(model, p, progress=progress).values()])
    if len(desc) <= dim:
        raise InputError(paths[0], f"{len(desc)} training frames for {dim} dimensions", "add traversals or lower --dim")
    w = fit_whitening(desc, dim, model.id)
    w.save(out)
    return w, len(desc)


def fit_vocabulary_file(paths: Sequence[Path], name: str, k: int | None, out: Path, force: bool = False,
                        max_frames: int = VOCABULARY_FRAMES, seed: int = VOCABULARY_SEED,
                        progress: bool = True) -> Vocabulary:
    """`topobench vpr vocabulary`: a VLAD vocabulary of patch model `name` fitted on the frames under
    `paths` (splits or traversals that are not evaluated), written to `out`."""
    from topobench_sim.io.atomic import refuse_overwrite
    from topobench_sim.vpr.cache import traversal_dirs
    from topobench_sim.vpr.registry import get_model

    refuse_overwrite(out, force)
    base = get_model(name)
    if not isinstance(base, PatchModel):
        raise InputError(name, "is not a patch model: it takes no vocabulary",
                         "use a VLAD model (topobench vpr list), or `topobench vpr whiten` for this one")
    if k is not None and k < 1:
        raise InputError("--k", f"must be at least 1, got {k}")
    if max_frames < 1:
        raise InputError("--max-frames", f"must be at least 1, got {max_frames}")
    images = _frames_of([d for p in paths for d in traversal_dirs(p)])
    vocab = vocabulary_from_frames(base, images, k or base.vocabulary_k, max_frames, seed, progress)
    vocab.save(out)
    return vocab


def embed_named(path: Path, name: str, fitted: Path | None = None, batch: int = 8,
                progress: bool = True) -> tuple[str, int, int, Path]:
    """`topobench embed`: every traversal under `path` with model `name` — with the whitening or, for a
    VLAD model, the vocabulary in the .npz `fitted` when given, else the one a split at `path` stores for
    it; returns (model id, rows, traversals, descriptor folder)."""
    from topobench_sim.vpr.cache import descriptor_root, embed_traversal, traversal_dirs
    from topobench_sim.vpr.registry import get_model

    model = get_model(name)
    stored = fit_path(path, model)  # a split embeds with what it stores for the model, unless told otherwise
    if fitted is None and stored.is_file():
        fitted = stored
    if fitted is not None:
        model = load_fitted(model, fitted)
    elif isinstance(model, PatchModel):
        raise InputError(name, "is a VLAD model: it needs a vocabulary",
                         "fit one with `topobench vpr vocabulary` and pass --vocabulary")
    dirs = traversal_dirs(path)
    out = {d.name: embed_traversal(model, d, batch, progress) for d in dirs}
    return model.id, sum(len(v) for v in out.values()), len(out), descriptor_root(dirs[0]) / "descriptors" / model.id
