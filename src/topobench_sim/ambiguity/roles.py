"""Validation and test roles that never share a place (DESIGN §3).

Roles are drawn per environment (a synthetic world) where a split has enough of them, or else per
contiguous block of the test traversals' keyframes; a test keyframe within the halo of a validation
keyframe belongs to neither (a gap), so no validation window comes within the halo of a test window.
"""

from __future__ import annotations

import math
import zlib
from typing import Sequence

import numpy as np

from topobench_sim.records import ROLES

VAL, TEST, GAP = ROLES.index("val"), ROLES.index("test"), -1


def _rng(seed: int, key: str) -> np.random.Generator:
    return np.random.default_rng([int(seed) & 0xFFFFFFFF, zlib.crc32(key.encode())])


def environment_roles(groups: dict[str, Sequence[str]], share: float, seed: int) -> dict[str, str]:
    """'val' or 'test' per environment: within each group (a scene), round(share·n) environments, at
    least one when the group has two or more, chosen by a seeded shuffle of the sorted names."""
    roles: dict[str, str] = {}
    for key in sorted(groups):
        names = sorted(groups[key])
        n_val = math.floor(share * len(names) + 0.5)
        if len(names) >= 2 and share > 0:
            n_val = max(1, n_val)
        chosen = {names[i] for i in _rng(seed, key).permutation(len(names))[:n_val]}
        roles.update({n: ("val" if n in chosen else "test") for n in names})
    return roles


def block_roles(tracks: Sequence[np.ndarray], share: float, seed: int, block: int, halo: float,
                key: str = "") -> list[np.ndarray]:
    """Per keyframe of each test track of one environment (xy arrays), VAL, TEST or GAP.

    Each track is cut into contiguous blocks of `block` keyframes; round(share · blocks) of all the
    environment's blocks (at least one when there are two or more) are validation blocks, chosen by
    a seeded shuffle. Validation blocks keep their places: every test keyframe within `halo` metres
    (straight line) of a validation keyframe, in any track of the environment, becomes a gap — so a
    route that loops back, or a second traversal of the same place, cannot carry it into the test set.
    """
    blocks = [(t, b) for t, xy in enumerate(tracks) for b in range(math.ceil(len(xy) / block))]
    n_val = math.floor(share * len(blocks) + 0.5)
    if len(blocks) >= 2 and share > 0:
        n_val = max(1, n_val)
    val_blocks = {blocks[i] for i in _rng(seed, key).permutation(len(blocks))[:n_val]}
    roles = [np.array([VAL if (t, i // block) in val_blocks else TEST for i in range(len(xy))], dtype=np.int64)
             for t, xy in enumerate(tracks)]
    allxy = np.concatenate([np.asarray(xy, float).reshape(-1, 2) for xy in tracks]) if tracks else np.zeros((0, 2))
    allrole = np.concatenate(roles) if roles else np.zeros(0, np.int64)
    if len(allxy) == 0:
        return roles
    val = allrole == VAL
    if val.any():
        d = np.linalg.norm(allxy[:, None, :] - allxy[None, val, :], axis=2)
        allrole = np.where(~val & (d <= halo).any(axis=1), GAP, allrole)
    out, start = [], 0
    for r in roles:
        out.append(allrole[start:start + len(r)])
        start += len(r)
    return out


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
