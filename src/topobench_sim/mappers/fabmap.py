"""FAB-MAP 2.0-style appearance-only mapping with a bag of binary words (ORB) and a Chow-Liu tree.

Training (on traversals that are not evaluated): ORB features → a vocabulary by sequential
clustering → word presence per image → Chow-Liu tree over word co-occurrence. A split without
training traversals gets the default codebook shipped as package data (learned once from training
worlds of the shipped scenes by scripts/make-fabmap-codebook.py). Each map keyframe is a place; a
query's likelihood under a place combines the tree's word dependencies with the detector model; the
new-place likelihood is the mean over training images; the prior over places is the previous
posterior moved by a motion model (the location prior), the new place's prior fixed; the swept score
is the posterior of the best map place. Numbers from shared/reference/baselines.md.
"""

from __future__ import annotations

import hashlib
import io
import json
import zipfile
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path
from typing import Sequence

import cv2
import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import breadth_first_order, connected_components, minimum_spanning_tree

from topobench_sim.errors import InputError
from topobench_sim.mappers.base import CaseView, MapperOutput, TrainingData, hold_last

_POPCOUNT = np.array([bin(i).count("1") for i in range(256)], np.uint8)


def orb_features(img: np.ndarray, n: int = 500) -> np.ndarray:
    """(k, 32) uint8 ORB descriptors of an RGB image (500 features, scale 1.2, 8 levels)."""
    grey = cv2.cvtColor(img, cv2.COLOR_RGB2GRAY)
    orb = cv2.ORB_create(nfeatures=n, scaleFactor=1.2, nlevels=8, edgeThreshold=15, patchSize=15)
    _, desc = orb.detectAndCompute(grey, None)
    return np.zeros((0, 32), np.uint8) if desc is None else desc


def hamming(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(len(a), len(b)) bit distances between packed binary descriptors."""
    return _POPCOUNT[np.bitwise_xor(a[:, None, :], b[None, :, :])].sum(axis=2, dtype=np.int32)


def sequential_vocabulary(desc: np.ndarray, radius: int, max_words: int = 1500) -> np.ndarray:
    """Leader clustering: a descriptor farther than `radius` bits from every centre starts a new one;
    then each centre becomes the bitwise majority of its members."""
    centres: list[np.ndarray] = []
    for chunk in np.array_split(desc, max(1, len(desc) // 256)):
        if centres:
            near = hamming(chunk, np.array(centres)).min(axis=1) <= radius
            chunk = chunk[~near]
        for d in chunk:
            if len(centres) >= max_words:
                break
            if not centres or hamming(d[None], np.array(centres)).min() > radius:
                centres.append(d)
    c = np.array(centres)
    assign = np.argmin(hamming(desc, c), axis=1)
    bits = np.unpackbits(desc, axis=1)
    out = []
    for k in range(len(c)):
        members = bits[assign == k]
        out.append(np.packbits(members.mean(axis=0) >= 0.5) if len(members) else c[k])
    return np.array(out, np.uint8)


def word_presence(desc: np.ndarray, vocab: np.ndarray) -> np.ndarray:
    """Bool vector over the vocabulary: which words an image's features quantise to."""
    z = np.zeros(len(vocab), bool)
    if len(desc):
        z[np.argmin(hamming(desc, vocab), axis=1)] = True
    return z


@dataclass
class ChowLiuModel:
    """Word marginals, the tree (parent per word, −1 for roots) and the smoothed conditionals p(z=1 | z_parent)."""

    p1: np.ndarray
    parent: np.ndarray
    cond: np.ndarray  # (V, 2): p(z_i = 1 | z_parent = 0 / 1)

    @classmethod
    def fit(cls, z: np.ndarray, min_mi: float = 0.0005) -> "ChowLiuModel":
        """Fit on (n_images, V) word presence: smoothing 0.98·count/n + 0.01, binary MI, maximum spanning tree."""
        z = z.astype(np.float64)
        n, v = z.shape
        p1 = 0.98 * z.mean(axis=0) + 0.01
        c11 = z.T @ z
        joint = {}
        joint[(1, 1)] = 0.98 * c11 / n + 0.01 / 4
        joint[(1, 0)] = 0.98 * (z.sum(0)[:, None] - c11) / n + 0.01 / 4
        joint[(0, 1)] = joint[(1, 0)].T
        joint[(0, 0)] = 0.98 * (n - z.sum(0)[:, None] - z.sum(0)[None, :] + c11) / n + 0.01 / 4
        total = sum(joint.values())
        mi = np.zeros((v, v))
        pm = {1: p1, 0: 1 - p1}
        for (a, b), pj in joint.items():
            pj = pj / total
            mi += pj * np.log(pj / (pm[a][:, None] * pm[b][None, :]))
        np.fill_diagonal(mi, 0.0)
        iu, ju = np.triu_indices(v, 1)
        keep = mi[iu, ju] >= min_mi
        w = mi[iu, ju][keep]
        graph = coo_matrix((w.max() + 1e-6 - w + 1e-9, (iu[keep], ju[keep])), shape=(v, v)).tocsr()
        tree = minimum_spanning_tree(graph)
        tree = tree + tree.T
        parent = np.full(v, -1)
        _, labels = connected_components(tree, directed=False)
        for comp in np.unique(labels):
            root = int(np.flatnonzero(labels == comp)[0])
            order, pred = breadth_first_order(tree, root, directed=False, return_predecessors=True)
            for node in order[1:]:
                parent[node] = pred[node]
        cond = np.zeros((v, 2))
        for b in (0, 1):
            pa = np.where(parent >= 0, parent, 0)
            pj = joint[(1, b)][np.arange(v), pa] / total[np.arange(v), pa]
            pp = (p1 if b else 1 - p1)[pa]
            cond[:, b] = np.where(parent >= 0, pj / pp, p1)
        return cls(p1, parent, np.clip(cond, 1e-6, 1 - 1e-6))


@dataclass(frozen=True)
class Codebook:
    """What FAB-MAP learns from training images: the vocabulary, the Chow-Liu model and the training
    images' word presence (for the new-place likelihood). `digest` names it in the word cache."""

    vocab: np.ndarray
    model: ChowLiuModel
    train_z: np.ndarray
    digest: str


DEFAULT_CODEBOOK = "fabmap-orb-default.npz"  # package data (mappers/data/), with its .json manifest
TRAIN_IMAGES = 200                           # about this many training images are used
_CACHE_LIMIT = {"words": 50_000, "codebooks": 4}
_WORDS: dict[tuple[str, str], np.ndarray] = {}  # (codebook digest, image sha256) → packed word presence
_CODEBOOKS: dict[tuple[int, str], Codebook] = {}  # (word radius, training digest or "default") → codebook


def _remember(cache: dict, key, value, limit: int):
    """Store `value` under `key`, dropping the oldest entries beyond `limit`; returns `value`."""
    cache[key] = value
    while len(cache) > limit:
        cache.pop(next(iter(cache)))
    return value


def training_pick(n: int, want: int = TRAIN_IMAGES) -> list[int]:
    """Which of n training images train a codebook: every (n // want)-th, so about `want` of them
    spread over all traversals."""
    return list(range(0, n, max(1, n // want)))


# ---- the codebook as a file: deterministic bytes, verified on load ---------------------------------------

def _npy(arr: np.ndarray) -> bytes:
    """One array in .npy format (no pickles)."""
    buf = io.BytesIO()
    np.lib.format.write_array(buf, np.ascontiguousarray(arr), allow_pickle=False)
    return buf.getvalue()


def codebook_bytes(cb: Codebook, meta: dict) -> bytes:
    """The codebook as an .npz (a zip of .npy arrays, as np.load reads it) with fixed timestamps and
    order, so equal codebooks give equal bytes; `meta` (JSON) says how it was made."""
    arrays = {"vocab": cb.vocab.astype(np.uint8), "p1": cb.model.p1.astype(np.float64),
              "parent": cb.model.parent.astype(np.int64), "cond": cb.model.cond.astype(np.float64),
              "train_z": np.packbits(cb.train_z.astype(bool), axis=1),
              "meta": np.frombuffer(json.dumps(meta, sort_keys=True).encode(), np.uint8)}
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as zf:
        for name, arr in arrays.items():
            info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            zf.writestr(info, _npy(arr), compresslevel=9)
    return buf.getvalue()


def codebook_from_bytes(data: bytes, digest: str) -> tuple[Codebook, dict]:
    """The codebook and its `meta` from codebook_bytes' output."""
    with np.load(io.BytesIO(data), allow_pickle=False) as z:
        meta = json.loads(z["meta"].tobytes().decode())
        vocab = z["vocab"]
        model = ChowLiuModel(z["p1"], z["parent"], z["cond"])
        train_z = np.unpackbits(z["train_z"], axis=1, count=len(vocab)).astype(bool)
    return Codebook(vocab, model, train_z, digest), meta


def default_codebook_path() -> Path:
    """Where the shipped default codebook lies (package data)."""
    return Path(str(resources.files("topobench_sim.mappers") / "data" / DEFAULT_CODEBOOK))


def load_default_codebook(radius: int) -> Codebook:
    """The shipped codebook, its sha256 checked against its manifest (.json beside it)."""
    path = default_codebook_path()
    manifest = path.with_suffix(".json")
    fix = "regenerate it: python scripts/make-fabmap-codebook.py"
    if not path.is_file() or not manifest.is_file():
        raise InputError(path, "the default FAB-MAP codebook is missing", fix)
    data = path.read_bytes()
    sha = hashlib.sha256(data).hexdigest()
    if json.loads(manifest.read_text()).get("sha256") != sha:
        raise InputError(path, "the default FAB-MAP codebook does not match its manifest's sha256", fix)
    cb, meta = codebook_from_bytes(data, f"default-{sha[:16]}")
    if meta.get("radius") != radius:
        raise InputError(path, f"the default codebook has word radius {meta.get('radius')}, not {radius}",
                         "use radius 70, or train on the split's own training traversals")
    return cb


# ---- the mapper ----------------------------------------------------------------------------------------

@dataclass(frozen=True)
class FabMap:
    """The FAB-MAP baseline; `fit` learns its codebook from the split's training images (the shipped
    default codebook when the split has none).

    Location prior (`motion`, weights of moving −2…+3 places from the previous keyframe's place,
    within the map or within the intermediate stretch): the prior over places for a test keyframe is
    the previous posterior moved by it, the previous new-place mass spread evenly, all scaled to
    1 − p_new; the new place keeps prior p_new. The first keyframe of the stream after the map starts
    flat; in the loop variant the belief runs through the intermediate keyframes (each compared with
    the places before it; its new-place mass is its own node). `motion=()` is a flat prior at every
    keyframe.
    """

    p_z_e: float = 0.39
    p_z_not_e: float = 0.005
    p_new: float = 0.9
    radius: int = 70
    motion: tuple[float, ...] = (0.05, 0.1, 0.3, 0.4, 0.1, 0.05)
    name: str = "fabmap"
    score_range: tuple[float, float] = (0.0, 1.0)
    score_label: str = "posterior of the best place"
    codebook: Codebook | None = field(default=None, compare=False, repr=False)

    MOTION_FROM = -2  # the place offset of motion[0]

    def train(self, images: Sequence[np.ndarray]) -> tuple[np.ndarray, ChowLiuModel, np.ndarray]:
        """Vocabulary, Chow-Liu model and the training images' word presence."""
        feats = [orb_features(im) for im in images]
        pool = np.concatenate([f for f in feats if len(f)]) if any(len(f) for f in feats) else np.zeros((0, 32), np.uint8)
        if len(pool) < 50:
            raise InputError("fabmap", "too few ORB features in the training images", "add training traversals")
        rng = np.random.default_rng(0)
        sample = pool[rng.permutation(len(pool))[:12000]]
        vocab = sequential_vocabulary(sample, self.radius)
        z = np.array([word_presence(f, vocab) for f in feats])
        return vocab, ChowLiuModel.fit(z), z

    def learn(self, training: TrainingData) -> Codebook:
        """A codebook from about TRAIN_IMAGES of the training images (the path both `fit` and
        scripts/make-fabmap-codebook.py take)."""
        vocab, model, z = self.train([training.images(k) for k in training_pick(len(training.images))])
        return Codebook(vocab, model, z, f"{self.radius}-{training.digest()[:16]}")

    def fit(self, training: TrainingData | None) -> "FabMap":
        """This mapper with a codebook: learned from the split's training images (cached by their
        digest), or the shipped default when there are none."""
        if training is None or len(training.images) == 0:
            key = (self.radius, "default")
            cb = _CODEBOOKS.get(key) or _remember(_CODEBOOKS, key, load_default_codebook(self.radius),
                                                  _CACHE_LIMIT["codebooks"])
        else:
            key = (self.radius, training.digest())
            cb = _CODEBOOKS.get(key) or _remember(_CODEBOOKS, key, self.learn(training), _CACHE_LIMIT["codebooks"])
        return replace(self, codebook=cb)

    def log_likelihoods(self, model: ChowLiuModel, query: np.ndarray, places: np.ndarray) -> np.ndarray:
        """log p(Z | L) of one query (V,) under each place (P, V) of observed word presence.

        Per word: p(z_i | z_parent, L) = Σ_e p(z_i | z_parent, e) p(e | L), where the tree's
        p(z_i | z_parent) and the detector model p(z_i | e) are combined by Bayes' rule, and
        p(e | L) follows from whether the place's own image showed the word.
        """
        zq = np.asarray(query, bool)
        v = len(zq)
        has_parent = model.parent >= 0
        zpa = np.where(has_parent, zq[np.maximum(model.parent, 0)], False).astype(int)
        t1 = np.where(has_parent, model.cond[np.arange(v), zpa], model.p1)  # p(z_i = 1 | z_parent)

        def p_z_given_e(det: float) -> np.ndarray:
            like1 = det * t1 / model.p1
            like0 = (1 - det) * (1 - t1) / (1 - model.p1)
            p1 = like1 / (like1 + like0)
            return np.where(zq, p1, 1 - p1)

        a, b = p_z_given_e(self.p_z_e), p_z_given_e(self.p_z_not_e)

        def p_e_given(seen: bool) -> np.ndarray:
            l1 = self.p_z_e if seen else 1 - self.p_z_e
            l0 = self.p_z_not_e if seen else 1 - self.p_z_not_e
            return l1 * model.p1 / (l1 * model.p1 + l0 * (1 - model.p1))

        e1, e0 = p_e_given(True), p_e_given(False)
        v1 = np.log(a * e1 + b * (1 - e1))
        v0 = np.log(a * e0 + b * (1 - e0))
        return np.asarray(places, np.float64) @ (v1 - v0) + v0.sum()

    def new_place_log_likelihood(self, model: ChowLiuModel, train_z: np.ndarray, query: np.ndarray) -> float:
        """log p(Z | new place): the likelihood averaged over the training images (FAB-MAP 2)."""
        ll = self.log_likelihoods(model, query, train_z)
        return float(np.logaddexp.reduce(ll) - np.log(len(ll)))

    def posteriors(self, model: ChowLiuModel, train_z: np.ndarray, query: np.ndarray, places: np.ndarray,
                   prior: np.ndarray | None = None) -> np.ndarray:
        """Posterior over [new place, place 0, …, place P−1], smoothed 0.99·p + 0.01/(P+1). `prior`:
        over the places, summing to one (flat when None); the new place's prior is p_new."""
        ll = self.log_likelihoods(model, query, places)
        ll_new = self.new_place_log_likelihood(model, train_z, query)
        n = len(places)
        log_prior = np.full(n, -np.log(n)) if prior is None else np.log(np.maximum(prior, 1e-300))
        logp = np.r_[np.log(self.p_new) + ll_new, np.log(1 - self.p_new) + log_prior + ll]
        post = np.exp(logp - np.logaddexp.reduce(logp))
        return 0.99 * post + 0.01 / len(post)

    def location_prior(self, post: np.ndarray, n_map: int) -> np.ndarray:
        """The prior over the places of `post` ([new, places…], the previous keyframe's posterior) for
        the next keyframe: each place's mass moved by `motion` within its own stretch (map, or
        intermediate); the new-place mass, and what moved past the end of a stretch (an unmapped place),
        spread evenly; sums to one. Flat when `motion` is empty."""
        places = post[1:]
        n = len(places)
        if not self.motion:
            return np.full(n, 1.0 / n)
        moved = np.zeros(n)
        for lo, hi in ((0, min(n_map, n)), (n_map, n)):
            seg = places[lo:hi]
            for k, w in enumerate(self.motion):
                off = self.MOTION_FROM + k
                src = seg[max(0, -off): max(0, len(seg) - max(0, off))]
                moved[lo + max(0, off): lo + max(0, off) + len(src)] += w * src
        lost = places.sum() - moved.sum()  # moved past the end of its stretch: somewhere not mapped
        prior = moved + (post[0] + lost) / n
        return prior / prior.sum()

    def _words(self, view: CaseView, cb: Codebook) -> np.ndarray:
        """Word presence of every stream keyframe, cached by (codebook, image content)."""
        out = []
        for k, key in enumerate(view.image_keys):
            packed = _WORDS.get((cb.digest, key))
            if packed is None:
                packed = _remember(_WORDS, (cb.digest, key),
                                   np.packbits(word_presence(orb_features(view.image(k)), cb.vocab)),
                                   _CACHE_LIMIT["words"])
            out.append(np.unpackbits(packed, count=len(cb.vocab)).astype(bool))
        return np.array(out).reshape(len(out), len(cb.vocab))

    def _trace(self, view: CaseView) -> tuple[np.ndarray, np.ndarray]:
        """Per test keyframe: the best place and its posterior."""
        if self.codebook is None:
            raise InputError("fabmap", "FAB-MAP has no codebook", "call fit() first (with None for the default)")
        cb = self.codebook
        words = self._words(view, cb)
        n_map, n_inter = view.n_map, view.n_inter
        post: np.ndarray | None = None
        best, score = [], []
        for row in range(n_inter + view.n_test):
            n_places = n_map + min(row, n_inter)  # an intermediate keyframe is compared with the places before it
            prior = None if post is None else self.location_prior(post, n_map)
            post = self.posteriors(cb.model, cb.train_z, words[n_map + row], words[:n_places], prior)
            if row < n_inter:  # the keyframe joins the map: its new-place mass is its own node
                post = np.r_[0.0, post[1:], post[0]]
                continue
            j = int(np.argmax(post[1:]))
            best.append(j)
            score.append(post[1 + j])
        return np.array(best, np.int64), np.array(score)

    def run(self, view: CaseView, taus: np.ndarray) -> MapperOutput:  # noqa: D102
        best, score = self._trace(view)
        per_frame = hold_last(score[None, :] >= taus[:, None], best)
        return MapperOutput(per_frame[:, -1], per_frame)
