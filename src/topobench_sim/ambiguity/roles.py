"""Validation and test roles that never share a place (DESIGN §3).

Roles are drawn per environment (a synthetic world) where a split has enough of them, or else per
contiguous block of the test traversals' keyframes; a test keyframe within the halo of a validation
keyframe belongs to neither (a gap), so no validation window comes within the halo of a test window.
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from topobench_sim.records import CASE_TYPES, ROLES, Case

VAL, TEST, GAP = ROLES.index("val"), ROLES.index("test"), -1


def _rng(seed: int, key: str) -> np.random.Generator:
    return np.random.default_rng([int(seed) & 0xFFFFFFFF, zlib.crc32(key.encode())])


def environment_roles(groups: dict[str, Sequence[str]], share: float, seed: int,
                      n_val: int | None = None) -> dict[str, str]:
    """'val' or 'test' per environment: within each group (a scene), round(share·n) environments, at
    least one when the group has two or more (or `n_val` of them: an aimed generation round), chosen
    by a seeded shuffle of the sorted names."""
    roles: dict[str, str] = {}
    fixed = n_val
    for key in sorted(groups):
        names = sorted(groups[key])
        n_val = math.floor(share * len(names) + 0.5) if fixed is None else min(fixed, len(names))
        if fixed is None and len(names) >= 2 and share > 0:
            n_val = max(1, n_val)
        chosen = {names[i] for i in _rng(seed, key).permutation(len(names))[:n_val]}
        roles.update({n: ("val" if n in chosen else "test") for n in names})
    return roles


@dataclass(frozen=True)
class BlockRoles:
    """Per keyframe of each test track, VAL, TEST or GAP; and one line per case type that should have
    validation cases but got none, saying why."""

    roles: list[np.ndarray]
    notes: tuple[str, ...] = ()


@dataclass(frozen=True)
class RoleWindow:
    """A window that would be a case: its test track (index), the keyframes of that track it spans, its type."""

    track: int
    keys: tuple[int, ...]
    type: str


MIN_VALIDATED = 5  # a type with at least this many cases gets validation cases, or a line saying why not


class _Blocks:
    """The blocks of the test tracks and, per block, the keyframes it holds and those within the halo of it."""

    def __init__(self, tracks: Sequence[np.ndarray], block: int, halo: float) -> None:
        dims = max((np.asarray(t).shape[-1] for t in tracks if np.asarray(t).ndim == 2), default=2)
        xy = [np.asarray(t, float).reshape(-1, dims) for t in tracks]
        self.sizes = [len(t) for t in xy]
        self.offsets = np.r_[0, np.cumsum(self.sizes)].astype(np.int64)
        allxy = np.concatenate(xy) if xy else np.zeros((0, dims))
        self.ids = [(t, b) for t, n in enumerate(self.sizes) for b in range(math.ceil(n / block))]
        self.members, self.shadow = [], []
        for t, b in self.ids:
            rows = np.arange(self.offsets[t] + b * block, self.offsets[t] + min((b + 1) * block, self.sizes[t]))
            inside = np.zeros(len(allxy), bool)
            inside[rows] = True
            d = np.linalg.norm(allxy[:, None, :] - allxy[None, rows, :], axis=2) if len(rows) else np.zeros((len(allxy), 0))
            self.members.append(inside)
            self.shadow.append((d <= halo).any(axis=1))

    def roles(self, chosen: Sequence[int]) -> np.ndarray:
        """Every keyframe's role (all tracks end to end) with the blocks `chosen` for validation: a test
        keyframe within the halo of a validation keyframe, in any track, is a gap."""
        n = int(self.offsets[-1])
        val, near = np.zeros(n, bool), np.zeros(n, bool)
        for i in chosen:
            val |= self.members[i]
            near |= self.shadow[i]
        return np.where(val, VAL, np.where(near, GAP, TEST)).astype(np.int64)

    def split(self, flat: np.ndarray) -> list[np.ndarray]:
        """Per-track pieces of an array over all keyframes."""
        return [flat[self.offsets[t]:self.offsets[t + 1]] for t in range(len(self.sizes))]


def _window_counts(roles: np.ndarray, keys: np.ndarray, types: np.ndarray, kinds: Sequence[str]) -> np.ndarray:
    """(types, 2) counts of windows whose keyframes all carry the validation role / the test role."""
    r = roles[keys] if len(keys) else np.zeros((0, 1), np.int64)
    role = np.where((r == VAL).all(axis=1), VAL, np.where((r == TEST).all(axis=1), TEST, GAP))
    return np.array([[int(np.sum((types == i) & (role == v))) for v in (VAL, TEST)] for i in range(len(kinds))])


def block_roles(tracks: Sequence[np.ndarray], windows: Sequence[RoleWindow], share: float, seed: int, block: int,
                halo: float, key: str = "", min_cases: int = MIN_VALIDATED) -> BlockRoles:
    """Validation blocks chosen among the stretches that hold cases, so that validation has cases.

    Each test track (keyframe points of one environment: x, y, or x, y, z) is cut into contiguous
    blocks of `block` keyframes. Blocks join validation one at a time, in a seeded order, each the one that brings
    validation closest to round(share · n) windows of every type (at least one for a type with
    `min_cases` or more), without taking the last test case of a type; blocks that hold no case
    window are never chosen. Validation blocks keep their places: every test keyframe within `halo`
    metres (straight line, 3D where the points carry z) of a validation keyframe, in any track of
    the environment, becomes a gap — so a route that loops back, or a second traversal of the same place, cannot carry it into the
    test set. A type that should be validated and is not gets a note saying why.
    """
    blocks = _Blocks(tracks, block, halo)
    kinds = sorted({w.type for w in windows})
    width = len(windows[0].keys) if windows else 1
    keys = np.array([[blocks.offsets[w.track] + k for k in w.keys] for w in windows], np.int64).reshape(-1, width)
    types = np.array([kinds.index(w.type) for w in windows], np.int64)
    total = np.array([int(np.sum(types == i)) for i in range(len(kinds))])
    want = np.floor(share * total + 0.5).astype(int) if share > 0 else np.zeros(len(kinds), int)
    want = np.where((total >= min_cases) & (share > 0), np.maximum(want, 1), want)
    busy = {i for i, m in enumerate(blocks.members) if len(keys) and m[keys].any()}
    order = [int(i) for i in _rng(seed, key).permutation(len(blocks.ids)) if int(i) in busy]
    chosen: list[int] = []
    counts = _window_counts(blocks.roles(chosen), keys, types, kinds)

    def short(c: np.ndarray) -> int:  # validation windows still missing, over all types
        return int(np.maximum(want - c[:, 0], 0).sum())

    while short(counts) > 0:
        best = None
        for rank, i in enumerate(o for o in order if o not in chosen):
            c = _window_counts(blocks.roles(chosen + [i]), keys, types, kinds)
            if ((c[:, 1] == 0) & (counts[:, 1] > 0)).any():  # it would leave a type without test cases
                continue
            score = (short(c), -int(c.sum()), rank)
            if score[0] < short(counts) and (best is None or score < best[0]):
                best = (score, i, c)
        if best is None:
            break
        chosen.append(best[1])
        counts = best[2]
    notes = tuple(_why_unvalidated(kinds[t], int(total[t]), blocks, chosen, keys, types == t)
                  for t in range(len(kinds)) if total[t] >= min_cases and share > 0 and counts[t, 0] == 0)
    return BlockRoles(blocks.split(blocks.roles(chosen)), notes)


def _why_unvalidated(kind: str, n: int, blocks: _Blocks, chosen: list[int], keys: np.ndarray, mine: np.ndarray) -> str:
    """One line: why no validation block could take a case of this type."""
    ours = keys[mine]
    holding = [i for i, m in enumerate(blocks.members) if i not in chosen and m[ours].all(axis=1).any()]
    if not holding:
        return (f"{kind}: no validation case among its {n} (none of its windows lies inside one unused block; "
                "longer test traversals give more blocks)")
    return (f"{kind}: no validation case among its {n} (every block that holds one would leave no {kind} test case; "
            "its cases lie in one stretch of the test traversals)")


def window_role(keyframe_roles: np.ndarray, keys: Sequence[int]) -> str | None:
    """The role of a window whose test keyframes all carry one role, else None (it touches a gap or a border)."""
    r = np.unique(np.asarray(keyframe_roles)[list(keys)])
    if len(r) != 1 or r[0] == GAP:
        return None
    return ROLES[int(r[0])]


def uses_environment_roles(worlds_per_scene: int, share: float) -> bool:
    """Roles per environment when every scene has enough worlds for round(share · worlds) ≥ 1 of them
    to be validation worlds at about the requested share; otherwise per block."""
    return share > 0 and worlds_per_scene >= math.ceil(1 / share)


def role_counts(cases: Sequence[Case]) -> dict[str, dict[str, int]]:
    """Cases per role and type ({role: {type: n}}), as generation reports and `stats` show them."""
    return {r: {t: sum(c.type == t and c.role == r for c in cases) for t in CASE_TYPES} for r in ROLES}
