"""`topobench generate`: render what a recipe needs, measure every candidate window with the
reference model, keep the ones in the requested bands and adjust the worlds until the counts are
filled. Resumable: rendered traversals and descriptors are reused; the split files appear last."""

from __future__ import annotations

import json
import logging
import shutil
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from topobench_sim.ambiguity.mining import Candidate, ground_truth, measure_window
from topobench_sim.ambiguity.roles import assign_roles
from topobench_sim.errors import InputError
from topobench_sim.executor import Executor
from topobench_sim.generate.recipe import GeneratorRecipe, load_generator
from topobench_sim.generate.units import RenderUnit, run_units, tour, variant_recipe
from topobench_sim.io.atomic import remove_stale_temporaries, write_json_atomic, write_text_atomic
from topobench_sim.io.manifest import manifest
from topobench_sim.io.split import write_split_files
from topobench_sim.io.traversal import read_frames
from topobench_sim.records import CASE_TYPES, Case, SeqRef, Split, SplitParams
from topobench_sim.world import GeodesicOracle, build_world, load_recipe

log = logging.getLogger(__name__)
TRAIN_SEED_OFFSET = 10007
WORLD_SEED_STRIDE = 100003  # world k of a scene; far from the round (101 r) and training offsets


@dataclass
class Pool:
    """Candidates measured so far and the ones chosen, with the bookkeeping the report needs."""

    chosen: list[tuple[str, str, str, Candidate, str]] = field(default_factory=list)  # env, map, test, cand, variant
    measured: Counter = field(default_factory=Counter)
    novel_below: int = 0
    rounds: list[dict] = field(default_factory=list)

    def count(self, ctype: str) -> int:
        return sum(1 for c in self.chosen if c[3].measure.type == ctype)


def _in_band(c: Candidate, bands: dict[str, tuple[float, float]]) -> bool:
    t = c.measure.type
    if t is None:
        return False
    value = c.measure.s_minus if t == "A.O." else c.measure.ratio
    if value is None:
        return False
    lo, hi = bands[t]
    return lo <= value <= hi


def _pose(frames) -> tuple[np.ndarray, np.ndarray]:
    return np.array([[f.x, f.y] for f in frames]), np.array([f.yaw for f in frames])


def window_candidates(recipe: GeneratorRecipe, oracle: GeodesicOracle, map_frames, map_desc: np.ndarray, test_frames,
                      test_desc: np.ndarray) -> list[tuple[Candidate, str]]:
    """Measure every test window (every `stride` keyframes) in each variant against the whole map."""
    mxy, myaw = _pose(map_frames)
    txy, tyaw = _pose(test_frames)
    n, t = len(mxy), len(txy)
    allxy = np.concatenate([mxy, txy])
    route = oracle.distances(allxy)
    sim_map = test_desc @ map_desc.T
    sim_test = test_desc @ test_desc.T
    out = []
    for end in range(recipe.L - 1, t, recipe.stride):
        rows = np.arange(end - recipe.L + 1, end + 1)
        for variant in recipe.variants:
            inter = np.arange(max(0, rows[0] - recipe.intermediate), rows[0]) if variant == "loop" else np.arange(0)
            if variant == "loop" and len(inter) == 0:
                continue
            prior = np.r_[np.arange(n), n + inter]
            sim = np.concatenate([sim_map[rows], sim_test[rows][:, inter]], axis=1)
            gt = ground_truth(txy[rows], tyaw[rows], allxy[prior], np.r_[myaw, tyaw[inter]])
            cand = measure_window(sim, gt, route[np.ix_(prior, prior)], np.arange(n), inter, rows,
                                  alpha=recipe.alpha, tau_a=recipe.tau_a, la=recipe.la, halo=recipe.halo)
            out.append((cand, variant))
    return out


def _select(pool: Pool, found: list[tuple[str, str, str, Candidate, str]], recipe: GeneratorRecipe, rng) -> None:
    """Fill the open counts from in-band candidates, spread over scenes, windows at least L/2 apart."""
    taken = {(c[2], c[4], c[3].test_rows[-1]) for c in pool.chosen}
    order = rng.permutation(len(found))
    by_env: dict[str, list[int]] = {}
    for i in order:
        by_env.setdefault(found[i][0], []).append(i)
    queues = [by_env[e] for e in sorted(by_env)]
    while any(queues):
        for q in queues:
            if not q:
                continue
            env, mname, tname, cand, variant = found[q.pop(0)]
            t = cand.measure.type
            if t is None or pool.count(t) >= recipe.cases[t] or not _in_band(cand, recipe.bands):
                continue
            end = cand.test_rows[-1]
            if any(k[0] == tname and k[1] == variant and abs(k[2] - end) < max(1, recipe.L // 2) for k in taken):
                continue
            taken.add((tname, variant, end))
            pool.chosen.append((env, mname, tname, cand, variant))


def _prepare_out(out: Path, recipe: GeneratorRecipe, force: bool) -> None:
    state = out / "generation" / "progress.json"
    if out.exists():
        if force:
            shutil.rmtree(out)
        elif (out / "split.json").exists():
            raise InputError(out, "already exists", "pass --force to regenerate it")
        elif state.exists():
            prev = json.loads(state.read_text())
            if prev.get("recipe_digest") != recipe.digest():
                raise InputError(out, "holds an interrupted generation of another recipe", "pass --force to start over")
            log.info("resuming the generation in %s", out)
            for folder in {p.parent for p in out.rglob(".*.tmp-*")} | {p.parent for p in out.rglob(".*.old-*")}:
                remove_stale_temporaries(folder)
        else:
            raise InputError(out, "exists and is not an interrupted generation", "choose another --out or pass --force")
    write_json_atomic(state, {"recipe": recipe.name, "recipe_digest": recipe.digest()})


def generate(recipe_path: Path, out: Path, executor: Executor = Executor(), force: bool = False,
             progress: bool = True) -> dict:
    """Generate the split a recipe describes into `out`; returns the achieved-vs-target report."""
    from topobench_sim.vpr import WhitenedModel, fit_whitening, get_model, load_whitening
    from topobench_sim.vpr.cache import embed_traversal

    recipe = load_generator(recipe_path)
    out = Path(out)
    _prepare_out(out, recipe, force)
    scenes = [(str(p), load_recipe(p)) for p in recipe.scenes]
    names = [s.name for _, s in scenes]
    if len(set(names)) != len(names):
        raise InputError(recipe_path, "field 'scenes': two scenes share a name", "give each scene recipe its own name")

    # 1. Whitening, fitted on training worlds (other seeds of the same scenes), never on evaluated traversals.
    train_units = []
    for path, scene in scenes:
        world = build_world(variant_recipe(scene, scene.seed + TRAIN_SEED_OFFSET, "as-is"))
        regions = [r.id for r in world.plan.regions]
        train_units.append(RenderUnit(path, scene.seed + TRAIN_SEED_OFFSET, "as-is",
                                      tour(world, GeodesicOracle(world.free), regions, regions[0]),
                                      recipe.map_condition, recipe.seed, recipe.seed, recipe.spacing * 1.5,
                                      str(out / "training" / "traversals" / f"{scene.name}-train")))
    run_units(train_units, executor, progress, "render training")
    base = get_model(recipe.model)
    w_path = out / "whitening.npz"
    if w_path.is_file():
        whitening = load_whitening(w_path)
    else:
        train = np.concatenate([embed_traversal(base, Path(u.out), progress=progress) for u in train_units])
        whitening = fit_whitening(train, min(recipe.whitening_dim, len(train) - 1), base.id)
        whitening.save(w_path)
    model = WhitenedModel(base, whitening)

    # 2. Rounds of world variants until every type's count is filled.
    pool = Pool()
    rng = np.random.default_rng([recipe.seed, 5])
    for r in range(recipe.max_rounds):
        short = {t: recipe.cases[t] - pool.count(t) for t in CASE_TYPES}
        if not any(v > 0 for v in short.values()):
            break
        # Adjust the twins towards what is missing most: exact twins make A+P and A.O. cases, less
        # faithful ones make P.O. cases.
        need = {t: short[t] / max(1, recipe.cases[t]) for t in CASE_TYPES}
        mode = "as-is" if r == 0 else ("lower" if need["P.O."] > max(need["A+P"], need["A.O."]) else "raise")
        plans, units, lightings = [], [], []
        for (path, scene), k in ((s, k) for s in scenes for k in range(recipe.worlds)):
            wseed = scene.seed + 101 * r + WORLD_SEED_STRIDE * k
            world = build_world(variant_recipe(scene, wseed, mode))
            oracle = GeodesicOracle(world.free)
            held = {t.target for i, t in enumerate(world.recipe.twins) if (i + r) % 2 == 1}
            regions = [x.id for x in world.plan.regions]
            mapped = [x for x in regions if x not in held]
            srng = np.random.default_rng([recipe.seed, r, regions.__len__(), len(names), names.index(scene.name)]
                                         + ([k] if k else []))
            visit = sorted(set(mapped[i] for i in srng.permutation(len(mapped))[: max(2, int(0.6 * len(mapped)))]) | held,
                           key=regions.index)
            env = scene.name + (f"-w{k}" if k else "") + (f"-v{r}" if r else "")
            cond = recipe.test_conditions[(r + k) % len(recipe.test_conditions)]
            mname, tname = f"{env}-map", f"{env}-{cond.lighting}"
            units.append(RenderUnit(path, wseed, mode, tour(world, oracle, mapped, mapped[0]), recipe.map_condition,
                                    recipe.seed, recipe.seed + r, recipe.spacing, str(out / "traversals" / mname)))
            start = visit[int(srng.integers(len(visit)))]
            units.append(RenderUnit(path, wseed, mode, tour(world, oracle, visit, start), cond, recipe.seed + 17 * r + 1,
                                    recipe.seed + 31 * r + 3, recipe.spacing, str(out / "traversals" / tname)))
            plans.append((env, mname, tname, world.free))  # the oracle is rebuilt from it: a round holds many worlds
            lightings.append(cond.lighting)
        run_units(units, executor, progress, f"render round {r}")
        found, measured_before = [], sum(pool.measured.values())
        for env, mname, tname, free in plans:
            oracle = GeodesicOracle(free)
            mdir, tdir = out / "traversals" / mname, out / "traversals" / tname
            cands = window_candidates(recipe, oracle, read_frames(mdir / "frames.csv"), embed_traversal(model, mdir, progress=progress),
                                      read_frames(tdir / "frames.csv"), embed_traversal(model, tdir, progress=progress))
            for cand, variant in cands:
                pool.measured[cand.measure.type or "below τ_a"] += 1
                if _in_band(cand, recipe.bands):  # only these can be kept: memory stays with what is in band
                    found.append((env, mname, tname, cand, variant))
        before = {t: pool.count(t) for t in CASE_TYPES}
        _select(pool, found, recipe, rng)
        pool.rounds.append({"round": r, "twins": mode, "worlds": len(plans), "conditions": sorted(set(lightings)),
                            "candidates": sum(pool.measured.values()) - measured_before, "in_band": len(found),
                            "kept": {t: pool.count(t) - before[t] for t in CASE_TYPES}})

    return _write(recipe, out, pool, model.id)


def _write(recipe: GeneratorRecipe, out: Path, pool: Pool, model_id: str) -> dict:
    cases: list[Case] = []
    drafts = sorted(pool.chosen, key=lambda c: (c[0], c[2], c[3].test_rows[-1], c[4]))
    ids = [f"{tname}-{cand.test_rows[-1]:03d}-{variant}" for env, mname, tname, cand, variant in drafts]
    roles = assign_roles(ids, [c[3].measure.type for c in drafts], [c[0] for c in drafts], recipe.val_share, recipe.seed)
    for cid, (env, mname, tname, cand, variant), role in zip(ids, drafts, roles):
        m = cand.measure
        rnd = (lambda x: None if x is None else round(float(x), 9))
        cases.append(Case(id=cid, env=env, type=m.type, variant=variant, role=role,
                          map=SeqRef(mname, cand.map_rows), intermediate=SeqRef(tname, cand.intermediate_rows),
                          test=SeqRef(tname, cand.test_rows), gt=cand.gt,
                          route_to_gt=cand.route_to_gt, s_plus=rnd(m.s_plus),
                          s_minus=rnd(m.s_minus), ratio=rnd(m.ratio), distractor=m.distractor))
    if not cases:
        raise InputError(out, "no candidate landed in a requested band", "widen the bands or add scenes")
    params = SplitParams(name=recipe.name, model=model_id, seed=recipe.seed, L=recipe.L, d=recipe.d, alpha=recipe.alpha,
                         tau_a=recipe.tau_a, la=recipe.la, halo=recipe.halo, val_share=recipe.val_share)
    report = {"target": recipe.cases, "achieved": {t: sum(c.type == t for c in cases) for t in CASE_TYPES},
              "by_variant": {v: sum(c.variant == v for c in cases) for v in recipe.variants},
              "in_band": sum(_in_band(ch[3], recipe.bands) for ch in pool.chosen) / len(pool.chosen),
              "bands": {k: list(v) for k, v in recipe.bands.items()}, "measured": dict(sorted(pool.measured.items())),
              "rounds": pool.rounds}
    gen = out / "generation"
    write_json_atomic(gen / "report.json", report)
    from topobench_sim.report.stats import generation_markdown, ratio_histograms

    write_text_atomic(gen / "report.md", generation_markdown(recipe.name, report, cases))
    ratio_histograms({recipe.name: cases}, gen / "ratios.png")
    # The split files last: their presence marks a finished generation.
    recipe_json = recipe.to_json()
    recipe_json["setting"] = "indoor"
    recipe_json["training"] = sorted(p.name for p in (out / "training" / "traversals").iterdir())
    write_split_files(Split(params, tuple(cases), recipe_json), out)
    write_json_atomic(out / "manifest.json", manifest(out))
    (gen / "progress.json").unlink(missing_ok=True)
    return report
