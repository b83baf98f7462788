"""A split read for evaluation: its cases, frames and descriptors loaded once, the view each mapper
gets of a case (answers left out, DESIGN §3), and what only the scorer reads (poses, travelled distance)."""

from __future__ import annotations

import functools
import itertools
import weakref
import zlib
from pathlib import Path

import numpy as np

from topobench_sim.ambiguity.window import Poses, frame_poses
from topobench_sim.io.descriptors import read_descriptors
from topobench_sim.io.split import read_split
from topobench_sim.io.traversal import read_frames
from topobench_sim.mappers.base import CaseView, ImageSource, TrainingData
from topobench_sim.records import Case, Frame, SeqRef, Split
from topobench_sim.routes.plan import OdometryBias, noisy_step, traversal_bias


class SplitData:
    """A split with its frames and one model's descriptors (`model_id`, default the split's typing
    model) read once from `root/descriptors/` (default: the split itself)."""

    def __init__(self, path: Path, model_id: str | None = None, root: Path | None = None) -> None:
        self.path = Path(path)
        self.split: Split = read_split(path)
        self.model_id = model_id or self.split.params.model
        self.root = Path(root) if root is not None else self.path
        self._frames: dict[str, tuple[Frame, ...]] = {}
        self._desc: dict[str, tuple[np.ndarray, list[str]]] = {}
        self._steps: dict[tuple[str, int, int], tuple[float, float, float]] = {}
        self._drift: dict[str, OdometryBias] = {}
        self.training_dirs = tuple(self.path / "training" / "traversals" / t for t in self.split.recipe.get("training", []))

    def frames(self, name: str) -> tuple[Frame, ...]:
        """The frames of one of the split's traversals."""
        if name not in self._frames:
            self._frames[name] = read_frames(self.path / "traversals" / name / "frames.csv", check_images=False)
        return self._frames[name]

    def descriptors(self, name: str) -> tuple[np.ndarray, list[str]]:
        """One traversal's descriptors under this split's model, and the image hash of each row."""
        if name not in self._desc:
            self._desc[name] = read_descriptors(self.root, self.model_id, name)
        return self._desc[name]

    def drift(self, traversal: str) -> OdometryBias:
        """The systematic odometry errors of one traversal, drawn once from the split's seed and its name."""
        if traversal not in self._drift:
            seed = (self.split.params.seed, zlib.crc32(traversal.encode()))
            self._drift[traversal] = traversal_bias(self.split.params.odometry, seed)
        return self._drift[traversal]

    def _step(self, traversal: str, prev: int, cur: int) -> tuple[float, float, float]:
        key = (traversal, prev, cur)
        if key not in self._steps:
            fr = self.frames(traversal)
            p, c = fr[prev], fr[cur]
            seed = (self.split.params.seed, zlib.crc32(traversal.encode()), prev, cur)
            self._steps[key] = noisy_step((p.x, p.y), p.yaw, (c.x, c.y), c.yaw, self.split.params.odometry, seed,
                                          self.drift(traversal))
        return self._steps[key]

    def odometry(self, case: Case) -> np.ndarray:
        """(N + I + L, 3) noisy steps along the case's stream: zero where the stream starts a traversal,
        continuous from the intermediate stretch into the test (one traversal, consecutive rows)."""
        out, prev = [], None
        for ref in (case.map, case.intermediate, case.test):
            for i in ref.frames:
                out.append((0.0, 0.0, 0.0) if prev is None or prev[0] != ref.traversal
                           else self._step(ref.traversal, prev[1], i))
                prev = (ref.traversal, i)
            if ref is case.map:
                prev = None  # the map and the test are different traversals
        return np.array(out, dtype=np.float64).reshape(-1, 3)

    def _refs(self, case: Case) -> list[SeqRef]:
        return [r for r in (case.map, case.intermediate, case.test) if r.frames]

    def image_paths(self, case: Case) -> list[Path]:
        """The image file of every stream keyframe (for pictures of a case; a mapper gets only images)."""
        return [self.path / "traversals" / r.traversal / self.frames(r.traversal)[i].image
                for r in self._refs(case) for i in r.frames]

    def view(self, case: Case) -> CaseView:
        """What a mapper sees of a case: no ground truth, type, route distances, distractor or poses."""
        desc, keys = [], []
        for r in self._refs(case):
            d, hashes = self.descriptors(r.traversal)
            rows = list(r.frames)
            desc.append(d[rows])
            keys += [hashes[i] for i in rows]
        paths = self.image_paths(case)
        desc = np.concatenate(desc)
        n, i_, l_ = len(case.map.frames), len(case.intermediate.frames), len(case.test.frames)
        return CaseView(params=self.split.params, n_map=n, n_inter=i_, n_test=l_, desc=desc,
                        sim=desc[n:] @ desc[: n + i_].T, odometry=self.odometry(case), image_keys=tuple(keys),
                        images=_files(paths))

    def geometry(self, case: Case) -> tuple[np.ndarray, np.ndarray]:
        """What only the scorer reads: (x, y, yaw) and travelled distance s per stream keyframe."""
        poses, s = [], []
        for r in self._refs(case):
            frames = self.frames(r.traversal)
            for i in r.frames:
                f = frames[i]
                poses.append((f.x, f.y, f.yaw))
                s.append(f.s)
        return np.array(poses), np.array(s)

    def training(self) -> TrainingData | None:
        """The split's training traversals (never evaluated) as images, or None when it has none."""
        from topobench_sim.io.descriptors import image_sha256

        paths = [t / f.image for t in self.training_dirs for f in read_frames(t / "frames.csv", check_images=False)]
        if not paths:
            return None
        return TrainingData(tuple(image_sha256(p) for p in paths), _files(paths))


def case_traversals(split: Split) -> list[str]:
    """The traversals a split's cases use."""
    return sorted({r.traversal for c in split.cases for r in (c.map, c.intermediate, c.test) if r.frames})


def traversal_poses(split_dir: Path, names: list[str]) -> dict[str, Poses]:
    """Poses (x, y, z, yaw) of every frame of the named traversals of a split: what only the
    scorer and `verify` read, never a mapper."""
    return {n: frame_poses(read_frames(Path(split_dir) / "traversals" / n / "frames.csv", check_images=False))
            for n in names}


def factor_sources(split_dir: Path, names: list[str], model_id: str):
    """What the named traversals' difficulty factors are measured from (`ambiguity.factors.FactorSources`):
    their frames and meta.json, and the descriptors of `model_id` (the split's typing model)."""
    from topobench_sim.ambiguity.factors import traversal_sources
    from topobench_sim.io.traversal import read_traversal

    travs = [read_traversal(Path(split_dir) / "traversals" / n, check_images=False) for n in names]
    return traversal_sources(travs, {n: read_descriptors(split_dir, model_id, n)[0] for n in names})


# The image files behind each live ImageSource, by an opaque number: the source (and so the view a
# mapper gets) holds the number and a bound loader, never a path it could follow into the split. A
# Python plug-in runs in this process and could still open any file it names; that it does not is the
# benchmark's contract, as with any published ground truth (docs/baselines.md, "Your own mapper").
_IMAGE_FILES: dict[int, tuple[Path, ...]] = {}
_NEXT = itertools.count()


def _load_image(token: int, k: int) -> np.ndarray:
    from topobench_sim.vpr.images import load_rgb

    return load_rgb(_IMAGE_FILES[token][k])


def _files(paths: list[Path]) -> ImageSource:
    token = next(_NEXT)
    _IMAGE_FILES[token] = tuple(paths)
    source = ImageSource(functools.partial(_load_image, token), len(paths))
    weakref.finalize(source, _IMAGE_FILES.pop, token, None)
    return source
