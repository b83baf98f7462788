"""VLAD over a ViT block's value facets, the training-free place descriptor of AnyLoc (Keetha et al.,
RA-L 2023): each patch's value vector is assigned to the nearest of k cluster centres (cosine), the
residuals are summed per centre, each centre's sum is L2-normalised (intra-normalisation), then the
whole vector is. The centres — the **vocabulary** — come from k-means on patches of traversals that
are not evaluated (a domain's own images: training worlds for synthetic splits, the map for real ones),
so, like a whitening, the vocabulary is part of the model id.

Everything that decides a stored number is computed in float64 and the centres are stored rounded to
16 significant bits (as whitening is), so a refit on the same frames gives the same bytes."""

from __future__ import annotations

import hashlib
import io
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol, Sequence, runtime_checkable

import numpy as np

from topobench_sim.errors import InputError
from topobench_sim.io.atomic import write_bytes_atomic
from topobench_sim.vpr.model import batches, l2_normalise
from topobench_sim.vpr.whitening import stored_transform

KIND = "vlad"
MAX_ITERATIONS = 100


@runtime_checkable
class PatchModel(Protocol):
    """A local-feature extractor: per image, P patch vectors of `dim` dimensions (a ViT block's value
    facets). Not a place descriptor by itself: it needs a vocabulary (`VladModel`)."""

    name: str
    id: str
    dim: int
    licence: str
    vocabulary_k: int  # the k a vocabulary is fitted with unless a recipe or command says otherwise

    def patches(self, images: Sequence[np.ndarray], batch: int = 8) -> np.ndarray:
        """(n, P, dim) float32 patch features of RGB uint8 images."""
        ...


def vocabulary_tag(k: int) -> str:
    """'vlad32': what a vocabulary of k centres adds to a model's name and id (another k, another scale)."""
    return f"{KIND}{k}"


@dataclass(frozen=True)
class Vocabulary:
    """k cluster centres (k, d) of the L2-normalised patch features of model `base_id`, fitted on
    `frames` frames with seed `seed`."""

    centres: np.ndarray
    base_id: str
    frames: int = 0
    seed: int = 0

    @property
    def k(self) -> int:
        """Number of centres."""
        return int(self.centres.shape[0])

    @property
    def digest(self) -> str:
        """Short hash of the centres; part of the VLAD model's id."""
        return hashlib.sha256(self.centres.astype(np.float32).tobytes()).hexdigest()[:8]

    @property
    def tag(self) -> str:
        """'vlad32': the kind and k, as model names and ids carry them."""
        return vocabulary_tag(self.k)

    def save(self, path: Path) -> None:
        """Write the vocabulary as .npz (centres, base model id, the frames and seed it was fitted with)."""
        buf = io.BytesIO()
        np.savez(buf, kind=np.array(KIND), centres=self.centres.astype(np.float32), base_id=np.array(self.base_id),
                 frames=np.array(self.frames, np.int64), seed=np.array(self.seed, np.int64))
        write_bytes_atomic(Path(path), buf.getvalue())


def load_vocabulary(path: Path, base_id: str | None = None) -> Vocabulary:
    """Read a vocabulary written by `Vocabulary.save`; with `base_id`, refuse one fitted for another model.
    A damaged, foreign or mismatched file is one line naming it."""
    path = Path(path)
    if not path.is_file():
        raise InputError(path, "vocabulary file not found", "fit one with `topobench vpr vocabulary`")
    try:
        with np.load(path, allow_pickle=False) as z:
            kind = str(z["kind"]) if "kind" in z.files else ""
            if kind != KIND:
                raise InputError(path, f"not a VLAD vocabulary (kind {kind or 'missing'!r})",
                                 "fit one with `topobench vpr vocabulary`")
            v = Vocabulary(np.asarray(z["centres"]), str(z["base_id"]), int(z["frames"]), int(z["seed"]))
    except InputError:
        raise
    except Exception as exc:  # zip, pickle-refusal and missing-key errors of a damaged file
        raise InputError(path, f"not a readable vocabulary file ({type(exc).__name__}: {str(exc)[:120]})",
                         "fit it again with `topobench vpr vocabulary`") from None
    c = v.centres
    if c.dtype != np.float32 or c.ndim != 2 or c.shape[0] < 1 or not np.all(np.isfinite(c)):
        raise InputError(path, f"centres of shape {c.shape} {c.dtype} are not k finite float32 rows",
                         "fit it again with `topobench vpr vocabulary`")
    if base_id is not None and v.base_id != base_id:
        raise InputError(path, f"vocabulary was fitted for {v.base_id}, not {base_id}",
                         "fit it on this model's patches (`topobench vpr vocabulary --model …`)")
    return v


def _unit_rows(x: np.ndarray) -> np.ndarray:
    x = np.asarray(x, dtype=np.float64)
    return x / np.maximum(np.linalg.norm(x, axis=-1, keepdims=True), 1e-12)


def seed_centres(x: np.ndarray, k: int, seed: int) -> np.ndarray:
    """k-means++ seeding on unit rows `x` (cosine distance 1 − x·c): the first centre uniformly, each
    next one with probability proportional to its distance from the nearest centre chosen so far."""
    rng = np.random.default_rng(seed)
    centres = np.empty((k, x.shape[1]))
    centres[0] = x[int(rng.integers(len(x)))]
    dist = 1.0 - x @ centres[0]
    for j in range(1, k):
        p = np.maximum(dist, 0.0)
        total = p.sum()
        pick = int(rng.choice(len(x), p=p / total)) if total > 0 else int(rng.integers(len(x)))
        centres[j] = x[pick]
        dist = np.minimum(dist, 1.0 - x @ centres[j])
    return centres


def assign(x: np.ndarray, centres: np.ndarray) -> np.ndarray:
    """Index of the centre of highest cosine for each unit row of `x` (the lowest index on a tie)."""
    return np.argmax(x @ _unit_rows(centres).T, axis=-1)


def lloyd(x: np.ndarray, centres: np.ndarray, max_iterations: int = MAX_ITERATIONS) -> np.ndarray:
    """Lloyd steps from `centres` on unit rows `x`: each row to the centre of highest cosine, each centre
    the mean of its rows, until no assignment changes. A centre left empty takes the row that is
    worst served by its own centre. A centre's sum adds its rows one after another in row order (the
    definition's order, whatever the machine), by a product with the sparse row-membership matrix."""
    import scipy.sparse

    k, n = len(centres), len(x)
    labels = np.full(n, -1)
    rows = np.arange(n)
    for _ in range(max_iterations):
        new = assign(x, centres)
        if np.array_equal(new, labels):
            break
        labels = new
        counts = np.bincount(labels, minlength=k)
        members = scipy.sparse.csr_matrix((np.ones(n), (labels, rows)), shape=(k, n))
        sums = np.asarray(members @ x, dtype=np.float64)
        used = counts > 0
        if not used.all():
            served = np.sum(x * _unit_rows(centres)[labels], axis=1)
            for j, worst in zip(np.flatnonzero(~used), np.argsort(served, kind="stable")):
                sums[j], counts[j] = x[worst], 1
        centres = sums / counts[:, None]
    return centres


def fit_vocabulary(patches: np.ndarray, k: int, base_id: str = "", seed: int = 0, frames: int = 0,
                   max_iterations: int = MAX_ITERATIONS) -> Vocabulary:
    """k-means on (n, d) patch features with cosine assignment (AnyLoc's): the features L2-normalised,
    k-means++ seeding from `seed`, then Lloyd steps until no assignment changes; centres are the means
    of their (unit) patches, not renormalised. float64 throughout; stored at 16 bits."""
    x = _unit_rows(patches)
    if x.ndim != 2 or len(x) < k or k < 1:
        raise ValueError(f"a vocabulary of {k} centres needs at least {k} patches of shape (n, d), got {x.shape}")
    centres = lloyd(x, seed_centres(x, k, seed), max_iterations)
    return Vocabulary(stored_transform(centres), base_id, frames, seed)


def vlad(patches: np.ndarray, vocabulary: Vocabulary | np.ndarray) -> np.ndarray:
    """(n, k·d) float32 VLAD descriptors of (n, P, d) patch features: hard assignment by cosine to the
    centres, residuals (patch − centre, patches L2-normalised) summed per centre, each centre's sum
    L2-normalised (a centre no patch chose stays zero), the whole vector L2-normalised. float64."""
    c = np.asarray(vocabulary.centres if isinstance(vocabulary, Vocabulary) else vocabulary, dtype=np.float64)
    x = _unit_rows(patches)
    if x.ndim != 3 or x.shape[2] != c.shape[1]:
        raise ValueError(f"patches of shape {x.shape} do not fit centres of shape {c.shape}")
    n, _, d = x.shape
    k = len(c)
    labels = assign(x, c)  # (n, P)
    onehot = (labels[:, None, :] == np.arange(k)[None, :, None]).astype(np.float64)  # (n, k, P)
    counts = onehot.sum(axis=2)  # (n, k)
    sums = np.matmul(onehot, x) - counts[..., None] * c[None]
    sums = _unit_rows(sums) * (counts > 0)[..., None]
    return l2_normalise(sums.reshape(n, k * d))


class VladModel:
    """A patch model followed by VLAD over its vocabulary; the id names both, so cached rows never mix."""

    def __init__(self, base: PatchModel, vocabulary: Vocabulary) -> None:
        if vocabulary.base_id and vocabulary.base_id != base.id:
            raise InputError(vocabulary.base_id, f"vocabulary was fitted for {vocabulary.base_id}, not {base.id}",
                             "fit it on this model's patches")
        if vocabulary.centres.shape[1] != base.dim:
            raise InputError(base.id, f"vocabulary centres have {vocabulary.centres.shape[1]} dimensions, "
                             f"the model's patches {base.dim}", "fit it on this model's patches")
        self.base, self.vocabulary = base, vocabulary
        self.name = f"{base.name}+{vocabulary.tag}"
        self.id = f"{base.id}+{vocabulary.tag}-{vocabulary.digest}"
        self.dim = vocabulary.k * base.dim
        self.licence = base.licence

    def embed(self, images: Sequence[np.ndarray], batch: int = 8, progress: bool = False) -> np.ndarray:
        """VLAD descriptors (n, k·d), float32, rows L2-normalised."""
        if len(images) == 0:
            return np.zeros((0, self.dim), np.float32)
        parts = [vlad(self.base.patches(images[a:b], batch), self.vocabulary)
                 for a, b in batches(len(images), batch, progress, self.name)]
        return np.concatenate(parts)
