"""`topobench mine`: cases from real (or rendered) traversals by the reference rules (DESIGN §3).

Keyframes where similarity to the last kept one drops to 0.8 or below; a test keyframe's ground
truth is the map keyframes within 1.5 m and 90° that also score ≥ T2; route distance along the
map is the difference of travelled distance; A.O. cases come from P.O. cases by deleting the
overlap and a 3 m halo from the map.
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Sequence

import numpy as np

from topobench_sim.ambiguity.classify import classify_case
from topobench_sim.ambiguity.mining import (Candidate, delete_overlap, ground_truth, keyframes_by_similarity,
                                            measure_window, travel_route)
from topobench_sim.ambiguity.roles import assign_roles
from topobench_sim.errors import InputError
from topobench_sim.io.atomic import link_or_copy, staged_dir
from topobench_sim.io.split import write_split_files
from topobench_sim.io.traversal import read_traversal
from topobench_sim.records import CASE_TYPES, Case, SeqRef, Split, SplitParams, Traversal

KEYFRAME_SIM = 0.8


@dataclass(frozen=True)
class MiningRules:
    """The parameters of the reference mining rules (DESIGN §3)."""

    t2: float = 0.35
    L: int = 10
    stride: int = 2
    intermediate: int = 20
    variants: tuple[str, ...] = ("loop", "kidnapped")
    alpha: float = 0.9
    tau_a: float = 0.35
    la: int = 2
    halo: float = 3.0


def mine_cases(travs: Sequence[Traversal], desc: dict[str, np.ndarray], rules: MiningRules) -> list[tuple]:
    """Drafts (test traversal, variant, candidate, id suffix) from a map (travs[0]) and its test traversals."""
    L, halo = rules.L, rules.halo
    kw = dict(alpha=rules.alpha, tau_a=rules.tau_a, la=rules.la, halo=halo)
    mt = travs[0]
    mk = keyframes_by_similarity(desc[mt.name], KEYFRAME_SIM)
    mxy = np.array([[mt.frames[i].x, mt.frames[i].y] for i in mk])
    myaw = np.array([mt.frames[i].yaw for i in mk])
    ms = np.array([mt.frames[i].s for i in mk])
    drafts = []
    for tt in travs[1:]:
        tk = keyframes_by_similarity(desc[tt.name], KEYFRAME_SIM)
        txy = np.array([[tt.frames[i].x, tt.frames[i].y] for i in tk])
        tyaw = np.array([tt.frames[i].yaw for i in tk])
        ts = np.array([tt.frames[i].s for i in tk])
        sim_map = desc[tt.name][tk] @ desc[mt.name][mk].T
        sim_test = desc[tt.name][tk] @ desc[tt.name][tk].T
        for end in range(L - 1, len(tk), rules.stride):
            rows = np.arange(end - L + 1, end + 1)
            for variant in rules.variants:
                inter = np.arange(max(0, rows[0] - rules.intermediate), rows[0]) if variant == "loop" else np.arange(0)
                if variant == "loop" and len(inter) == 0:
                    continue
                sim = np.concatenate([sim_map[rows], sim_test[rows][:, inter]], axis=1)
                route = travel_route(np.r_[ms, ts[inter]], np.concatenate([mxy, txy[inter]]),
                                     np.r_[np.zeros(len(ms)), np.ones(len(inter))])
                gt = ground_truth(txy[rows], tyaw[rows], np.concatenate([mxy, txy[inter]]), np.r_[myaw, tyaw[inter]],
                                  sim=sim, t2=rules.t2)
                cand = measure_window(sim, gt, route, mk, tk[inter], tk[rows], **kw)
                if cand.measure.type is not None:
                    drafts.append((tt.name, variant, cand, ""))
                if cand.measure.type == "P.O.":
                    keep = delete_overlap(np.arange(len(mk) + len(inter)), gt, route, halo)
                    keep_map = keep[keep < len(mk)]
                    keep_inter = keep[keep >= len(mk)] - len(mk)
                    if len(keep_map) == 0:
                        continue
                    m = classify_case(sim[:, keep], [()] * L, None, route_to_gt=np.zeros(0), **kw)
                    if m.type == "A.O.":
                        ao = Candidate(tuple(int(mk[i]) for i in keep_map), tuple(int(tk[inter][i]) for i in keep_inter),
                                       cand.test_rows, tuple(() for _ in range(L)), (), m)
                        drafts.append((tt.name, variant, ao, "-ao"))
    return drafts


def drafts_to_cases(drafts: list[tuple], map_name: str, env: str, prefix: str = "") -> list[Case]:
    """Cases (role 'test' until roles are assigned) from mining drafts."""
    rnd = (lambda x: None if x is None else round(float(x), 9))
    return [Case(id=f"{prefix}{tn}-{c.test_rows[-1]:05d}-{v}{suffix}", env=env, type=c.measure.type, variant=v,
                 role="test", map=SeqRef(map_name, c.map_rows), intermediate=SeqRef(tn, c.intermediate_rows),
                 test=SeqRef(tn, c.test_rows), gt=c.gt, route_to_gt=c.route_to_gt, s_plus=rnd(c.measure.s_plus),
                 s_minus=rnd(c.measure.s_minus), ratio=rnd(c.measure.ratio), distractor=c.measure.distractor)
            for tn, v, c, suffix in drafts]


def with_roles(cases: list[Case], share: float, seed: int) -> tuple[Case, ...]:
    """Assign the stratified validation role to every case."""
    roles = assign_roles([c.id for c in cases], [c.type for c in cases], [c.env for c in cases], share, seed)
    return tuple(replace(c, role=r) for c, r in zip(cases, roles))


def mine(map_dir: Path, test_dirs: Sequence[Path], out: Path, *, model: str = "effnet-lite0-gem",
         whitening: Path | None = None, t2: float = 0.35, L: int = 10, stride: int = 2, intermediate: int = 20,
         variants: Sequence[str] = ("loop", "kidnapped"), d: float = 3.0, alpha: float = 0.9, tau_a: float = 0.35,
         la: int = 2, halo: float = 3.0, setting: str = "indoor", name: str | None = None, seed: int = 0,
         val_share: float = 0.2, force: bool = False, progress: bool = True) -> Split:
    """Mine a split from one map traversal and any number of test traversals; returns what it wrote."""
    from topobench_sim.vpr import WhitenedModel, fit_whitening, get_model, load_whitening
    from topobench_sim.vpr.cache import embed_traversal

    map_dir = Path(map_dir)
    travs = [read_traversal(p) for p in [map_dir, *test_dirs]]
    names = [t.name for t in travs]
    if len(set(names)) != len(names):
        raise InputError(test_dirs[0], "two traversals share a folder name", "rename one of them")
    rules = MiningRules(t2, L, stride, intermediate, tuple(variants), alpha, tau_a, la, halo)
    with staged_dir(out, force) as tmp:
        for src, t in zip([map_dir, *test_dirs], travs):
            shutil.copytree(src, tmp / "traversals" / t.name, copy_function=link_or_copy,
                            ignore=shutil.ignore_patterns("descriptors"))
        base = get_model(model)
        raw = {t.name: embed_traversal(base, tmp / "traversals" / t.name, progress=progress) for t in travs}
        if whitening is not None:
            w = load_whitening(whitening)
        else:  # no held-out training traversals given: fit on the map (the paper's fallback for real data)
            w = fit_whitening(raw[travs[0].name], min(64, len(raw[travs[0].name]) - 1), base.id)
        w.save(tmp / "whitening.npz")
        wm = WhitenedModel(base, w)
        desc = {t.name: embed_traversal(wm, tmp / "traversals" / t.name, progress=progress) for t in travs}
        drafts = mine_cases(travs, desc, rules)
        if not drafts:
            raise InputError(map_dir, "no case could be mined", "check that the test traversals revisit the map")
        cases = with_roles(drafts_to_cases(drafts, travs[0].name, travs[0].meta.env), val_share, seed)
        params = SplitParams(name=name or f"{travs[0].meta.env}-mined", model=wm.id, seed=seed, L=L, d=d, alpha=alpha,
                             tau_a=tau_a, la=la, halo=halo, val_share=val_share)
        recipe = {"mined_from": [str(map_dir), *map(str, test_dirs)], "t2": t2, "keyframe_similarity": KEYFRAME_SIM,
                  "setting": setting, "stride": stride, "intermediate": intermediate,
                  "whitening": str(whitening) if whitening else "fitted on the map traversal",
                  "counts": {t: sum(c.type == t for c in cases) for t in CASE_TYPES}}
        split = Split(params, cases, recipe)
        write_split_files(split, tmp)
    return split
