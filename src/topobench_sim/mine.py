"""`topobench mine`: cases from real (or rendered) traversals by the reference rules (DESIGN §3).

Keyframes where the typing model's similarity to the last kept one drops to 0.8 or below; every
window of L test keyframes judged by the window kernel (ground truth from poses, novelty from
straight-line distances, revisits recognisable at T2); route distance along the map is the
difference of travelled distance; an A.O. case is also made from each revisit window by deleting
from the map every mapping keyframe within the halo of its test keyframes. Roles per block of the
test traversals with a gap of the halo, so validation and test never share a place; validation
blocks are chosen among those that hold cases, so that every type with enough cases is validated.
"""

from __future__ import annotations

import shutil
from collections import Counter
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Sequence

import numpy as np

from topobench_sim.ambiguity.factors import FactorSources, case_factors, traversal_sources
from topobench_sim.ambiguity.mining import (KEYFRAME_SIM, Candidate, Track, WindowPlan, derive_novel,
                                            keyframes_by_similarity, measure_windows, travel_route)
from topobench_sim.ambiguity.rederive import travelled_route
from topobench_sim.ambiguity.roles import RoleWindow, block_roles, role_counts, window_role
from topobench_sim.ambiguity.window import Poses, frame_poses
from topobench_sim.errors import InputError
from topobench_sim.io.atomic import link_or_copy, staged_dir
from topobench_sim.io.generation_report import GenerationReport, write_generation_report
from topobench_sim.io.split import write_split_files
from topobench_sim.io.traversal import read_traversal
from topobench_sim.records import CASE_TYPES, Case, MeasureParams, SeqRef, Split, SplitParams, Traversal
from topobench_sim.vpr.names import DEFAULT_MODEL

ROLE_GAP = "role gap"
BLOCK_WINDOWS = 2  # role blocks of two windows' length: fine enough to hold validation near its share


@dataclass(frozen=True)
class Mined:
    """Cases mined from one map and its test traversals, and how many windows ended where."""

    cases: tuple[Case, ...]
    windows: dict[str, int]   # by outcome: a type, or why the window is not a case


def keyframe_track(trav: Traversal, desc: np.ndarray, threshold: float = KEYFRAME_SIM) -> Track:
    """The keyframes of a traversal by the similarity rule, with their poses and descriptors."""
    rows = keyframes_by_similarity(desc, threshold)
    fr = [trav.frames[i] for i in rows]
    return Track(trav.name, rows, frame_poses(fr),
                 np.array([f.s for f in fr]), desc[rows])


def _case(c: Candidate, env: str, role: str, prefix: str) -> Case:
    m = c.verdict.measure
    return Case(id=prefix + c.case_id, env=env, type=c.type, variant=c.variant, role=role,
                map=SeqRef(c.map, c.map_rows), intermediate=SeqRef(c.test, c.intermediate_rows),
                test=SeqRef(c.test, c.test_rows), gt=c.verdict.gt, route_to_gt=c.verdict.route_to_gt,
                s_plus=m.s_plus, s_minus=m.s_minus, ratio=m.ratio, distractor=m.distractor)  # at stored precision


def mine_windows(mapt: Track, tests: Sequence[Track], params: MeasureParams, plan: WindowPlan) -> list[Candidate]:
    """Every judged window of a map and its test traversals, each revisit followed by the A.O. window
    derived from it (when there is one)."""
    out = []
    for test in tests:
        both = Poses.concat(mapt.poses, test.poses)
        route = travel_route(np.r_[mapt.s, test.s], both.xy, np.r_[np.zeros(len(mapt)), np.ones(len(test))], both.z)
        for c in measure_windows(mapt, test, route, params, plan):
            derived = derive_novel(c, mapt, test, params)
            out += [c] if derived is None else [c, derived]
    return out


@dataclass(frozen=True)
class TestRoles:
    """The role of every test keyframe, by test traversal, and why a type has no validation case."""

    by_track: dict[str, np.ndarray]
    notes: tuple[str, ...] = ()


def test_roles(tests: Sequence[Track], windows: Sequence[Candidate], params: MeasureParams, val_share: float,
               seed: int, env: str) -> TestRoles:
    """Block roles of every test keyframe of one environment's test traversals (all of them together,
    so no two traversals of the same place give it different roles), validation blocks chosen among
    those that hold the typed `windows` (ambiguity/roles.py)."""
    index = {t.name: i for i, t in enumerate(tests)}
    typed = [RoleWindow(index[w.test], w.test_keys, w.type) for w in windows if w.type is not None and w.test in index]
    drawn = block_roles([t.poses.points for t in tests], typed, val_share, seed, BLOCK_WINDOWS * params.L, params.halo,
                        key=env)
    return TestRoles({t.name: r for t, r in zip(tests, drawn.roles)}, drawn.notes)


def mine_cases(windows: Sequence[Candidate], roles: TestRoles, *, env: str, prefix: str = "") -> Mined:
    """The cases among judged windows of one environment (`mine_windows`), with roles from `test_roles`."""
    counts: Counter = Counter()
    cases = []
    for w in windows:
        if w.type is None:
            counts[w.verdict.reason + (" (derived)" if w.derived else "")] += 1
            continue
        role = window_role(roles.by_track[w.test], w.test_keys)
        if role is None:
            counts[ROLE_GAP] += 1
            continue
        counts[w.type + (" (derived)" if w.derived else "")] += 1
        cases.append(_case(w, env, role, prefix))
    return Mined(tuple(cases), dict(sorted(counts.items())))


def with_factors(cases: Sequence[Case], src: FactorSources, params: MeasureParams) -> tuple[Case, ...]:
    """Mined cases with their difficulty factors (ambiguity/factors.py), route distances along the
    traversals as mining measures them (|Δs|, the paper's rule)."""
    return tuple(replace(c, factors=case_factors(c, src, params, travelled_route(c, src.travelled))) for c in cases)


def mine(map_dir: Path, test_dirs: Sequence[Path], out: Path, *, model: str = DEFAULT_MODEL,
         whitening: Path | None = None, vocabulary: Path | None = None, params: MeasureParams = MeasureParams(),
         plan: WindowPlan = WindowPlan(),
         d: float = 3.0, setting: str = "indoor", name: str | None = None, seed: int = 0, val_share: float = 0.2,
         force: bool = False, progress: bool = True) -> Split:
    """Mine a split from one map traversal and any number of test traversals; returns what it wrote. The
    typing model is fitted (its whitening or VLAD vocabulary) on the map traversal unless a file fitted
    on training traversals is given."""
    from topobench_sim.vpr import get_model
    from topobench_sim.vpr.cache import embed_traversal
    from topobench_sim.vpr.split_models import fit_path, fitted_model, load_fitted
    from topobench_sim.vpr.vlad import PatchModel

    map_dir = Path(map_dir)
    travs = [read_traversal(p) for p in [map_dir, *test_dirs]]
    names = [t.name for t in travs]
    if len(set(names)) != len(names):
        raise InputError(test_dirs[0], "two traversals share a folder name", "rename one of them")
    with staged_dir(out, force) as tmp:
        for src, t in zip([map_dir, *test_dirs], travs):
            shutil.copytree(src, tmp / "traversals" / t.name, copy_function=link_or_copy,
                            ignore=shutil.ignore_patterns("descriptors"))
        base = get_model(model)
        given = _given_fit(base, whitening, vocabulary)
        if given is not None:
            wm = load_fitted(base, given)
            stored = fit_path(tmp, base)
            stored.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(given, stored)
        else:  # no held-out training traversals given: fit on the map (the paper's fallback for real data)
            wm = fitted_model(base, [tmp / "traversals" / names[0]], tmp, progress=progress)
        desc = {t.name: embed_traversal(wm, tmp / "traversals" / t.name, progress=progress) for t in travs}
        tracks = [keyframe_track(t, desc[t.name]) for t in travs]
        env = travs[0].meta.env
        windows = mine_windows(tracks[0], tracks[1:], params, plan)
        roles = test_roles(tracks[1:], windows, params, val_share, seed, env)
        mined = mine_cases(windows, roles, env=env)
        if not mined.cases:
            raise InputError(map_dir, "no case could be mined", "check that the test traversals revisit the map")
        mined = replace(mined, cases=with_factors(mined.cases, traversal_sources(travs, desc), params))
        sp = SplitParams(name=name or f"{travs[0].meta.env}-mined", model=wm.id, seed=seed, measure=params, d=d,
                         val_share=val_share)
        recipe = {"mined_from": [str(map_dir), *map(str, test_dirs)], "keyframe_similarity": KEYFRAME_SIM,
                  "setting": setting, "stride": plan.stride, "intermediate": plan.intermediate,
                  "variants": list(plan.variants), "role_unit": "block",
                  ("vocabulary" if isinstance(base, PatchModel) else "whitening"):
                      str(given) if given is not None else "fitted on the map traversal",
                  "counts": {t: sum(c.type == t for c in mined.cases) for t in CASE_TYPES}}
        split = Split(sp, mined.cases, recipe)
        write_split_files(split, tmp)
        details = {"counts": recipe["counts"], "by_role": role_counts(mined.cases), "validation": list(roles.notes)}
        write_generation_report(tmp, GenerationReport(mined.windows, "block", details=details))
    return split


def _given_fit(base, whitening: Path | None, vocabulary: Path | None) -> Path | None:
    """The fitted file a user gave for the typing model: a vocabulary for a VLAD model, a whitening for
    any other; the wrong kind is one line."""
    from topobench_sim.vpr.vlad import PatchModel

    if isinstance(base, PatchModel):
        if whitening is not None:
            raise InputError(whitening, f"{base.name} is a VLAD model: it takes a vocabulary, not a whitening",
                             "pass --vocabulary (topobench vpr vocabulary)")
        return vocabulary
    if vocabulary is not None:
        raise InputError(vocabulary, f"{base.name} takes a whitening, not a vocabulary", "pass --whitening")
    return whitening

