"""The validation role: a stratified share of a split's cases, fixed by the split's seed."""

from __future__ import annotations

import math
from collections import defaultdict
from typing import Sequence

import numpy as np


def assign_roles(ids: Sequence[str], types: Sequence[str], envs: Sequence[str], share: float = 0.2,
                 seed: int = 0) -> list[str]:
    """'val' or 'test' per case: within each (type, environment) group, round(share·n) cases
    (at least one when the group has two or more) chosen by a seeded shuffle of the sorted ids."""
    groups: dict[tuple[str, str], list[int]] = defaultdict(list)
    for i, (t, e) in enumerate(zip(types, envs)):
        groups[(t, e)].append(i)
    roles = ["test"] * len(ids)
    rng = np.random.default_rng(seed)
    for key in sorted(groups):
        members = sorted(groups[key], key=lambda i: ids[i])
        n_val = math.floor(share * len(members) + 0.5)
        if len(members) >= 2:
            n_val = max(1, n_val)
        for pos in rng.permutation(len(members))[:n_val]:
            roles[members[pos]] = "val"
    return roles
