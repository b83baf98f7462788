"""Re-check every case of a split against DESIGN §3 from the traversals' poses and the typing model's
descriptors, never from the case's own `gt` or type: the window kernel's verdict, pose ground truth,
the novelty of A.O. windows, route distances that respect geometry, and roles that never share a place.
`topobench verify` prints one line per violation."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from topobench_sim.ambiguity.rederive import case_poses, rederive
from topobench_sim.ambiguity.window import NOVEL, REVISIT, Poses, nearest_mapping_distance
from topobench_sim.records import Case, SplitParams

TOL = 1e-6
ROUTE_SLACK = 0.2  # m: geodesic distances are measured on a 0.1 m grid, each end snapped to a cell


def _close(a: float | None, b: float | None) -> bool:
    if a is None or b is None:
        return a is None and b is None
    return abs(a - b) <= TOL * max(1.0, abs(a))


def check_case(case: Case, poses: Mapping[str, Poses], desc: Mapping[str, np.ndarray], params: SplitParams) -> list[str]:
    """Violations of DESIGN §3 by one case (empty when it is what its type says)."""
    out = []
    p = params.measure
    v = rederive(case, poses, desc, p)
    want_kind = REVISIT if case.is_revisit else NOVEL
    test, prior = case_poses(case, poses)
    if v.kind != want_kind:
        why = f" ({v.reason})" if v.reason else ""
        if not case.is_revisit:  # say how far from novel it is
            near = nearest_mapping_distance(test, prior.take(np.arange(case.n_mapping)))
            why += f": test keyframe {int(np.argmin(near))} is {near.min():.2f} m from a mapping keyframe (novel needs > {p.halo:g} m)"
        out.append(f"{case.id}: stored {case.type}, but the window is {v.kind}{why}")
        return out
    if tuple(case.gt) != tuple(v.gt):
        bad = next(i for i, (a, b) in enumerate(zip(case.gt, v.gt)) if tuple(a) != tuple(b))
        out.append(f"{case.id}: ground truth of test keyframe {bad} is {list(case.gt[bad])}, the poses give {list(v.gt[bad])}")
    if v.type != case.type:
        out.append(f"{case.id}: stored {case.type}, re-derived {v.type}" + (f" ({v.reason})" if v.reason else ""))
    elif v.measure is not None:
        m = v.measure
        for name, a, b in (("s_plus", case.s_plus, m.s_plus), ("s_minus", case.s_minus, m.s_minus),
                           ("ratio", case.ratio, m.ratio)):
            if not _close(a, b):
                out.append(f"{case.id}: stored {name} {a}, re-derived {b}")
        if case.distractor != m.distractor:
            out.append(f"{case.id}: stored distractor {case.distractor}, re-derived {m.distractor}")
    if case.is_revisit:
        members = list(v.gt[-1])
        if members:  # a route never beats the straight line
            straight = np.min(np.linalg.norm(prior.xy[:, None, :] - prior.xy[None, members, :], axis=2), axis=1)
            short = np.flatnonzero(np.asarray(case.route_to_gt) < straight - ROUTE_SLACK)
            if len(short):
                j = int(short[0])
                out.append(f"{case.id}: route_to_gt[{j}] = {case.route_to_gt[j]:.3f} m is shorter than the straight "
                           f"line ({straight[j]:.3f} m)")
    return out


def check_roles(cases: Sequence[Case], poses: Mapping[str, Poses], halo: float) -> list[str]:
    """Validation and test cases never share a place: in each environment, no validation case's test
    keyframe within `halo` (straight line) of a test case's; both variants of a window share a role."""
    out = []
    by_env: dict[str, dict[str, list[tuple[Case, np.ndarray]]]] = defaultdict(lambda: defaultdict(list))
    window_roles: dict[tuple[str, tuple[int, ...]], set[str]] = defaultdict(set)
    for c in cases:
        by_env[c.env][c.role].append((c, poses[c.test.traversal].take(np.asarray(c.test.frames)).xy))
        window_roles[(c.test.traversal, c.test.frames)].add(c.role)
    for env, roles in sorted(by_env.items()):
        if not roles.get("val") or not roles.get("test"):
            continue
        test_xy = np.concatenate([xy for _, xy in roles["test"]])
        owner = [c.id for c, xy in roles["test"] for _ in range(len(xy))]
        for c, xy in roles["val"]:
            d = np.linalg.norm(xy[:, None, :] - test_xy[None, :, :], axis=2)
            if d.min() <= halo:
                i, j = np.unravel_index(int(np.argmin(d)), d.shape)
                out.append(f"{c.id}: validation case within {d.min():.2f} m of test case {owner[j]} "
                           f"(test keyframe {int(i)}; roles need > {halo:g} m)")
    for (trav, rows), roles in sorted(window_roles.items()):
        if len(roles) > 1:
            out.append(f"{trav} rows {rows[0]}–{rows[-1]}: the variants of one window carry different roles")
    return out


def check_split(split_dir: Path) -> list[str]:
    """Every DESIGN §3 violation of a split on disk, one line each."""
    from topobench_sim.io.descriptors import read_descriptors
    from topobench_sim.io.split import read_split
    from topobench_sim.io.split_view import case_traversals, traversal_poses

    split_dir = Path(split_dir)
    split = read_split(split_dir)
    names = case_traversals(split)
    poses = traversal_poses(split_dir, names)
    desc = {n: read_descriptors(split_dir, split.params.model, n)[0] for n in names}
    out = [line for c in split.cases for line in check_case(c, poses, desc, split.params)]
    return out + check_roles(split.cases, poses, split.params.measure.halo)


def verify_split(split_dir: Path, against: Path | None = None) -> tuple[list[str], bool]:
    """`topobench verify`: the split's files against its manifest (or the pinned `against`) when there
    is one, then every case against DESIGN §3. Returns the lines to print and whether all holds."""
    from topobench_sim.io.manifest import verify

    split_dir = Path(split_dir)
    pinned = Path(against) if against else split_dir / "manifest.json"
    lines: list[str] = []
    diffs = verify(split_dir, against) if against or pinned.exists() else []
    lines += diffs
    if pinned.exists():
        lines.append(f"{split_dir}: {'matches' if not diffs else f'{len(diffs)} differences from'} {pinned}")
    violations = check_split(split_dir)
    lines += [f"violation: {v}" for v in violations]
    from topobench_sim.io.split import read_split

    n = len(read_split(split_dir).cases)
    lines.append(f"{split_dir}: {n} cases re-checked against DESIGN §3 from poses and descriptors: "
                 f"{len(violations) or 'no'} violation{'s' if len(violations) != 1 else ''}")
    return lines, not diffs and not violations
