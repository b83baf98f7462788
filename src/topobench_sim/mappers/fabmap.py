"""FAB-MAP 2.0-style appearance-only mapping with a bag of binary words (ORB) and a Chow-Liu tree.

Training (on traversals that are not evaluated): ORB features → a vocabulary by sequential
clustering → word presence per image → Chow-Liu tree over word co-occurrence. Each map keyframe
is a place; a query's likelihood under a place combines the tree's word dependencies with the
detector model; the new-place likelihood is the mean over training images; the swept score is the
posterior of the best map place. Numbers from shared/reference/baselines.md.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import cv2
import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import breadth_first_order, connected_components, minimum_spanning_tree

from topobench_sim.errors import InputError
from topobench_sim.mappers.base import CaseView, MapperOutput, hold_last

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
class FabMap:
    """The FAB-MAP baseline; `training` images come from the split's training traversals."""

    p_z_e: float = 0.39
    p_z_not_e: float = 0.005
    p_new: float = 0.9
    radius: int = 70
    name: str = "fabmap"
    score_range: tuple[float, float] = (0.0, 1.0)
    _cache: dict = field(default_factory=dict, compare=False, repr=False)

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

    def _model(self, view: CaseView):
        key = tuple(view.training)
        if key not in self._cache:
            if not view.training:
                raise InputError(view.case.id, "FAB-MAP needs training traversals (split.json recipe 'training')",
                                 "generate the split with topobench generate, or leave fabmap out")
            from topobench_sim.io.traversal import read_frames
            from topobench_sim.vpr.images import load_rgb

            imgs = []
            for t in view.training:
                frames = read_frames(t / "frames.csv")
                imgs += [load_rgb(t / f.image) for f in frames[:: max(1, len(frames) // 60)]]
            self._cache[key] = self.train(imgs)
        return self._cache[key]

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

    def posteriors(self, model: ChowLiuModel, train_z: np.ndarray, query: np.ndarray, places: np.ndarray) -> np.ndarray:
        """Posterior over [new place, place 0, …, place P−1], smoothed 0.99·p + 0.01/(P+1)."""
        ll = self.log_likelihoods(model, query, places)
        ll_new = self.log_likelihoods(model, query, train_z)
        ll_new = np.logaddexp.reduce(ll_new) - np.log(len(ll_new))
        logp = np.r_[np.log(self.p_new) + ll_new, np.log((1 - self.p_new) / len(places)) + ll]
        post = np.exp(logp - np.logaddexp.reduce(logp))
        return 0.99 * post + 0.01 / len(post)

    def _words(self, view: CaseView, vocab: np.ndarray) -> np.ndarray:
        cache = self._cache.setdefault(("words", vocab.tobytes()[:64], len(vocab)), {})
        out = []
        for k, path in enumerate(view.image_paths):
            if path not in cache:
                cache[path] = word_presence(orb_features(view.image(k)), vocab)
            out.append(cache[path])
        return np.array(out)

    def run(self, view: CaseView, taus: np.ndarray) -> MapperOutput:  # noqa: D102
        vocab, model, train_z = self._model(view)
        words = self._words(view, vocab)
        places = words[: view.n_prior]
        best, score = [], []
        for k in range(view.n_test):
            post = self.posteriors(model, train_z, words[view.n_prior + k], places)
            j = int(np.argmax(post[1:]))
            best.append(j)
            score.append(post[1 + j])
        per_frame = hold_last(np.array(score)[None, :] >= taus[:, None], np.array(best))
        return MapperOutput(per_frame[:, -1], per_frame)
