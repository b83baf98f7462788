"""`topobench generate`: render what a recipe needs, judge every candidate window with the window
kernel on the typing model's descriptors, keep the ones in the requested bands for each role, and
adjust the worlds until the counts are filled. Resumable: rendered traversals and descriptors are
reused; the split files appear last.

Every world has an unmapped wing (the scene's `unmapped` regions): mapping traversals never enter
it, test traversals visit it (until every A.O. quota is filled), so whole test sequences run where
the map has never been (A.O. candidates); twins inside the mapped part make revisits ambiguous (A+P)."""

from __future__ import annotations

import hashlib
import json
import logging
import math
import shutil
from collections import Counter
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from topobench_sim.ambiguity.calibration import DEFAULT_BANDS, band_fill, recognition_profile, stratum_of, unfilled_bands
from topobench_sim.ambiguity.drift import TOLERANCE, fragile_thresholds
from topobench_sim.ambiguity.mining import Candidate, Track, WindowPlan, measure_windows
from topobench_sim.ambiguity.roles import environment_roles, role_counts, uses_environment_roles
from topobench_sim.ambiguity.window import frame_poses, pairwise_distance
from topobench_sim.errors import InputError
from topobench_sim.executor import Executor
from topobench_sim.extras import require
from topobench_sim.generate.recipe import ConditionSpec, GeneratorRecipe, default_bands, load_generator, matched_recipe
from topobench_sim.generate.units import RenderUnit, environment, run_units, tour, variant_recipe
from topobench_sim.io.atomic import remove_stale_temporaries, write_json_atomic, write_text_atomic
from topobench_sim.io.generation_report import GenerationReport, write_generation_report
from topobench_sim.io.host import numeric_stack
from topobench_sim.io.manifest import manifest
from topobench_sim.io.split import write_split_files
from topobench_sim.io.traversal import read_frames
from topobench_sim.records import CASE_TYPES, ROLES, Case, SeqRef, Split, SplitParams
from topobench_sim.routes.motion import platform_cameras
from topobench_sim.routes.storeys import storey_tour
from topobench_sim.world import GeodesicOracle, SceneRecipe, load_recipe
from topobench_sim.world.storey_geodesic import route_oracle
from topobench_sim.world.storeys import build_building, storey_grid

log = logging.getLogger(__name__)
TRAIN_SEED_OFFSET = 10007
OUT_OF_BAND = "out of band"


@dataclass(frozen=True)
class Chosen:
    """A candidate window with its environment, the positions of its test keyframes (x, y, z: the
    halo is 3D), and its role: fixed by the environment (environment roles) or None until selection
    claims it (block roles)."""

    env: str
    role: str | None
    cand: Candidate
    xy: np.ndarray


@dataclass
class Pool:
    """Candidates judged so far and the ones chosen, with the bookkeeping the report needs."""

    chosen: list[Chosen] = field(default_factory=list)
    windows: Counter = field(default_factory=Counter)   # by outcome: a type, or why the window is not a case
    kinds: Counter = field(default_factory=Counter)     # revisit / novel / neither
    fragile: Counter = field(default_factory=Counter)   # judged windows within tolerance of a threshold, by threshold
    rounds: list[dict] = field(default_factory=list)
    grid: dict[str, object] = field(default_factory=dict)  # what each judged environment's route oracle is made from
    roles: dict[str, str] = field(default_factory=dict)    # each judged environment's role (roles per environment)
    conditions: dict[str, list[int]] = field(default_factory=dict)  # the test conditions each environment was toured in

    def count(self, ctype: str, role: str | None = None) -> int:
        """Chosen cases of a type (and role)."""
        return sum(1 for c in self.chosen if c.cand.type == ctype and (role is None or c.role == role))

    def in_stratum(self, strata, ctype: str, value: float | None) -> int:
        """Chosen cases of a type in the stratum that holds `value` (--match)."""
        k = stratum_of(strata, ctype, value)
        return sum(1 for c in self.chosen if c.cand.type == ctype and stratum_of(strata, ctype, _value(c.cand)) == k)


def quotas(recipe: GeneratorRecipe) -> dict[tuple[str, str], int]:
    """Cases wanted per (type, role): round(val_share · n) validation cases of each type (at least one
    when the type asks for two or more), the rest test cases."""
    out = {}
    for t, n in recipe.cases.items():
        n_val = int(np.floor(recipe.val_share * n + 0.5))
        if n >= 2 and recipe.val_share > 0:
            n_val = max(1, n_val)
        out[(t, "val")], out[(t, "test")] = n_val, n - n_val
    return out


def _value(c: Candidate) -> float | None:
    """A typed window's defining measure: S⁻ for A.O., r otherwise."""
    return c.verdict.measure.s_minus if c.type == "A.O." else c.verdict.measure.ratio


def in_band(c: Candidate, bands: dict[str, tuple[float, float]]) -> bool:
    """Whether a typed window's defining measure (S⁻ for A.O., r otherwise) lies in its type's band."""
    t = c.type
    if t is None:
        return False
    value = _value(c)
    if value is None:  # no distractor outside the halo, or S⁺ ≤ 0: the window cannot be placed in a band
        return False
    lo, hi = bands[t]
    return lo <= value <= hi


def _track(name: str, folder: Path, desc: np.ndarray) -> Track:
    frames = read_frames(folder / "frames.csv")
    return Track(name, np.arange(len(frames)), frame_poses(frames), np.array([f.s for f in frames]), desc)


def selection_order(found: list[Chosen], seed: int) -> list[int]:
    """The order in which candidates are offered to the quotas: by a hash of the seed and each case
    id, so a candidate's place does not depend on how many others there are — a window that another
    host judges the other way (a fragile one) moves no other candidate."""
    key = [hashlib.sha256(f"{seed}:{ch.cand.case_id}".encode()).digest() for ch in found]
    return sorted(range(len(found)), key=key.__getitem__)


def _near(ch: Chosen, others: list[np.ndarray], halo: float) -> bool:
    """Whether a candidate's test keyframes come within the halo (straight line, 3D) of any of `others`."""
    return any(float(np.min(pairwise_distance(ch.xy, o))) <= halo for o in others)


def _select(pool: Pool, found: list[Chosen], recipe: GeneratorRecipe, want: dict[tuple[str, str], int]) -> None:
    """Fill the open (type, role) quotas from eligible candidates in `selection_order`, spread over
    environments round robin, windows of one test traversal and variant at least L/2 keyframes apart.

    A candidate without a role (block roles) claims its place for the first role whose quota is open
    and that no chosen case of the other role comes within the halo of, so validation and test cases
    of one environment end up in separate stretches of the test traversal, more than the halo apart."""
    taken = {(c.cand.test, c.cand.variant, c.cand.end) for c in pool.chosen}
    placed: dict[tuple[str, str], list[np.ndarray]] = {}
    for c in pool.chosen:
        placed.setdefault((c.env, c.role), []).append(c.xy)
    by_env: dict[str, list[int]] = {}
    for i in selection_order(found, recipe.seed):
        by_env.setdefault(found[i].env, []).append(i)
    queues = [by_env[e] for e in sorted(by_env)]
    gap, halo = max(1, recipe.measure.L // 2), recipe.measure.halo
    while any(queues):
        for q in queues:
            if not q:
                continue
            ch = found[q.pop(0)]
            c = ch.cand
            if any(k[0] == c.test and k[1] == c.variant and abs(k[2] - c.end) < gap for k in taken):
                continue
            if recipe.strata and not recipe.band_open(c.type, _value(c), pool.in_stratum(recipe.strata, c.type, _value(c))):
                continue  # its band (--match) is full
            for role in ((ch.role,) if ch.role is not None else ROLES):
                other = ROLES[1 - ROLES.index(role)]
                if pool.count(c.type, role) >= want[(c.type, role)] or _near(ch, placed.get((ch.env, other), []), halo):
                    continue
                taken.add((c.test, c.variant, c.end))
                pool.chosen.append(Chosen(ch.env, role, c, ch.xy))
                placed.setdefault((ch.env, role), []).append(ch.xy)
                break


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


@dataclass(frozen=True)
class _Plan:
    """One environment of a round: its traversals, what its route oracle is made from (the world's
    walkable grid, or a building's StoreyGrid), its scene, the share of its mapped regions the test
    tour revisits, and the test condition's index in the recipe."""

    env: str
    scene: str
    map_name: str
    test_name: str
    grid: object
    revisited: float
    condition: int


def _world_tours(wrecipe, cameras: tuple[float, ...] = ()):
    """A world's toured regions, its unmapped ones, what its route oracle is made from (with the
    mounting heights of the test platform's `cameras`, where they differ from the scene's), and the
    tour rule: nearest region next on one storey; storey by storey, riding the lift, in a building."""
    building = build_building(wrecipe)
    if not building.multi:
        world = building.storeys[0]
        oracle = GeodesicOracle(world.free)
        return ([x.id for x in world.plan.regions], set(world.unmapped_regions()), world.free,
                lambda regions, start: tour(world, oracle, regions, start))
    regions = building.region_ids(toured=True)
    return (regions, set(building.unmapped_regions()) & set(regions), storey_grid(building, cameras),
            lambda todo, start: storey_tour(building, todo, start))


AIM_MARGIN = 1.5  # worlds for 1.5× the predicted shortfall: a round too small costs a whole extra round
FAVOURS = {"lower": ("P.O.",), "raise": ("A+P", "A.O.")}  # the types a twin mode makes more of


@dataclass(frozen=True)
class Aim:
    """A round's size: validation and test worlds per scene (roles per environment), and the cases of each
    type they are predicted to keep (None: no prediction, the recipe's full round with its share). A round
    of test sessions whose open quotas need less than one world per scene drives through `scenes` of
    them only (None: every scene)."""

    val: int
    test: int
    predicted: dict[str, int] | None = None
    scenes: int | None = None

    @property
    def worlds(self) -> int:
        return self.val + self.test


def aimed_round(rounds: list[dict], short: dict[tuple[str, str], int], mode: str, scenes: int, most: int,
                revisited: float | None = None, banded: bool = False,
                most_by_role: dict[str, int] | None = None) -> Aim | None:
    """Validation and test worlds per scene for the next round, and what they are predicted to keep.

    The yield of an open (type, role) quota is what the latest earlier round of the same twin mode (else
    any earlier round) kept of it per world of that role — a lower bound where the quota capped it —
    scaled by the share of the mapped regions the next round's test tours revisit (`revisited`) over
    that round's: revisits are cut from the revisited stretch, L/2 keyframes apart. Each role gets the
    fewest worlds whose predicted yield covers AIM_MARGIN × each of its open quotas — 1 × for a type the
    next round's twin mode makes more of (FAVOURS: "lower" twins turn aliased revisits into P.O. ones,
    "raise" the reverse) where the yield was measured under another mode, an expected direction (not a
    bound) unless the recipe narrows the types to bands (`banded`: a mode can push a measure out of
    them) — at most `most` worlds per scene together (the test role keeping one while it has an open
    quota) — or, for a round of test sessions through existing worlds, at most `most_by_role[role]` of
    each role (the worlds of that role there are), and in only as many scenes as the worlds it needs in all
    when those are fewer than the scenes (`Aim.scenes`: the last few cases do not cost a session in every
    scene). None (the recipe's full round) when a quota is open that no earlier round kept any of."""
    need = {"val": 0, "test": 0}  # worlds in all
    yields: dict[tuple[str, str], float] = {}
    for (t, role), n in short.items():
        if n <= 0:
            continue
        past = [r for r in rounds if r["kept_by_role"][role].get(t, 0) > 0 and r["worlds_by_role"][role] > 0]
        if not past:
            return None
        r = ([x for x in past if x["twins"] == mode] or past)[-1]
        scale = revisited / r["revisited"] if revisited and r.get("revisited") else 1.0
        yields[(t, role)] = scale * r["kept_by_role"][role][t] / r["worlds_by_role"][role]
        margin = 1.0 if r["twins"] != mode and t in FAVOURS.get(mode, ()) and not banded else AIM_MARGIN
        need[role] = max(need[role], math.ceil(margin * n / yields[(t, role)]))
    if not yields:
        return None
    spread = None
    if most_by_role is not None:
        val, test = (min(math.ceil(need[role] / scenes), most_by_role[role]) for role in ("val", "test"))
        if max(need.values()) < scenes:  # a few cases left: sessions in as many scenes as they need, not all
            spread = max(need.values())
    else:
        val = min(math.ceil(need["val"] / scenes), most - (1 if need["test"] else 0))
        test = min(math.ceil(need["test"] / scenes), most - val)
    predicted: dict[str, int] = {}
    for (t, role), y in yields.items():
        worlds = (spread or scenes) * (val if role == "val" else test)
        predicted[t] = predicted.get(t, 0) + min(short[(t, role)], int(y * worlds))
    return Aim(val, test, predicted, spread)


def _round_roles(recipe: GeneratorRecipe, plans: list[_Plan], r: int, aim: Aim | None) -> dict[str, str] | None:
    """Each new environment's role in round r (roles per environment: `aim.val` validation worlds per scene
    when aimed), or None (roles per block of the test traversal)."""
    if not uses_environment_roles(recipe.worlds, recipe.val_share):
        return None
    groups: dict[str, list[str]] = {}
    for p in plans:
        groups.setdefault(f"{p.scene}-r{r}", []).append(p.env)
    return environment_roles(groups, recipe.val_share, recipe.seed, None if aim is None else aim.val)


def _first_roles(recipe: GeneratorRecipe, scene, roles: dict[str, str]) -> list[str]:
    """The role round 0 gave each of a scene's worlds, by index k."""
    return [roles[environment(scene, 0, k, "as-is")[0]] for k in range(recipe.worlds)]


def _sessions(recipe: GeneratorRecipe, scenes, roles: dict[str, str] | None, aim: Aim | None,
              r: int) -> dict[str, list[int]]:
    """The worlds of round 0 (per scene, by index k) round r's test sessions drive through: `aim.val` of
    each scene's validation worlds and `aim.test` of its test worlds, the first by k (every world without an
    aim or with roles per block) — in `aim.scenes` scenes only where the aim says so, drawn by a shuffle
    seeded with the recipe's seed and the round (no scene is always the one left out)."""
    taking = None
    if aim is not None and aim.scenes is not None:
        order = np.random.default_rng([recipe.seed, r]).permutation(len(scenes))
        taking = {scenes[i][1].name for i in order[:aim.scenes]}
    out = {}
    for _, scene in scenes:
        ks = list(range(recipe.worlds))
        if roles is not None and aim is not None:
            role = _first_roles(recipe, scene, roles)
            ks = sorted([k for k in ks if role[k] == "val"][:aim.val] + [k for k in ks if role[k] == "test"][:aim.test])
        out[scene.name] = ks if taking is None or scene.name in taking else []
    return out


def _role_worlds(recipe: GeneratorRecipe, scenes, roles: dict[str, str]) -> dict[str, int]:
    """The fewest worlds of each role any scene has in round 0: what a round of test sessions can drive through."""
    return {role: min(_first_roles(recipe, s, roles).count(role) for _, s in scenes) for role in ROLES}


def _round_record(pool: Pool, r: int, rd: _Round, before: dict[tuple[str, str], int], candidates: int,
                  in_band: int) -> dict:
    """What the generation report says of a round: its worlds (by role), conditions, windows, what it was
    predicted to keep and what it kept (by role), the frames it rendered, and the mean share of the mapped
    regions its test tours revisited. A round of test sessions through round 0's worlds renders only its
    test tours and says so ("worlds_of": 0), and one aimed at fewer scenes than the recipe has says how many
    ("scenes")."""
    plans, units, roles = rd.plans, rd.units, rd.roles
    by_role = {role: {t: pool.count(t, role) - before[(t, role)] for t in CASE_TYPES} for role in ROLES}
    worlds_by_role = {role: sum(roles[p.env] == role for p in plans) for role in ROLES} if roles \
        else {"val": 0, "test": 0}
    return {"round": r, "twins": rd.mode, "worlds": len(plans), "worlds_by_role": worlds_by_role,
            "conditions": sorted(set(rd.lightings)), "candidates": candidates, "in_band": in_band,
            "predicted": rd.aim.predicted if rd.aim else None, "frames": _frames(units[1::2] if rd.sessions else units),
            "revisited": round(float(np.mean([p.revisited for p in plans])), 4),
            "kept": {t: sum(by_role[role][t] for role in ROLES) for t in CASE_TYPES}, "kept_by_role": by_role,
            **({"worlds_of": 0} if rd.sessions else {}), **({"scenes": rd.aim.scenes} if rd.aim and rd.aim.scenes else {})}


def _frames(units: list[RenderUnit]) -> int:
    """Frames the round's traversals hold (rendered now or reused from a resumed run)."""
    return sum(len(read_frames(Path(u.out) / "frames.csv")) for u in units)


def _round_plans(recipe: GeneratorRecipe, scenes, r: int, mode: str, out: Path, worlds: int | None = None,
                 revisits_only: bool = False, sessions: dict[str, list[int]] | None = None,
                 had: dict[str, list[int]] | None = None) -> tuple[list[_Plan], list[RenderUnit], list[str]]:
    """The worlds of round r (`worlds` per scene, the recipe's by default): for each, a mapping tour of the
    mapped part and a test tour of 60% of the mapped regions and every unmapped one, under the round's
    test condition, driven as the recipe's `test_motion` says (as the map, along the planned line,
    without one); in a building whose unmapped wing is another storey, the test tour rides the lift to
    it. With `revisits_only` (every A.O. quota filled: no window the wing can give is still wanted) the
    test tour revisits every mapped region instead and never enters the wing. With `sessions` (scene →
    world indices) the round builds no world: it drives another test session through those worlds of
    round 0 (twins as they are, `mode` "as-is"), whose mapping units are round 0's, already rendered —
    a second robot coming back to a mapped building under a test condition the world's earlier test
    tours (`had`: environment → condition indices) have not had, while one is left (then the round's
    own, as a fresh world's: the same condition on another day)."""
    if sessions is not None and mode != "as-is":
        raise ValueError(f"test sessions run through round 0's worlds as they are, not {mode!r}")
    names = [s.name for _, s in scenes]
    plans, units, lightings = [], [], []
    built = 0 if sessions is not None else r  # the round whose world (and mapping tour) this is
    for (path, scene), k in ((s, k) for s in scenes
                             for k in (sessions[s[1].name] if sessions is not None else range(worlds or recipe.worlds))):
        env, wrecipe = environment(scene, built, k, mode)
        wseed = wrecipe.seed
        regions, wing, grid, tour_of = _world_tours(wrecipe, platform_cameras(recipe.test_motion))
        mapped = [x for x in regions if x not in wing]
        srng = np.random.default_rng([recipe.seed, r, len(regions), len(names), names.index(scene.name)] + ([k] if k else []))
        sample = {mapped[i] for i in srng.permutation(len(mapped))[: max(2, int(0.6 * len(mapped)))]}
        visit = mapped if revisits_only else sorted(sample | wing, key=regions.index)
        n = len(recipe.test_conditions)
        j = (r + k) % n
        if sessions is not None:
            j = next((i % n for i in range(r + k, r + k + n) if i % n not in (had or {}).get(env, ())), j)
        cond = recipe.test_conditions[j]
        mname, tname = f"{env}-map", f"{env}-{cond.lighting}" + (f"-s{r}" if sessions is not None else "")
        units.append(RenderUnit(path, wseed, mode, tour_of(mapped, mapped[0]), recipe.map_condition,
                                recipe.seed, recipe.seed + built, recipe.spacing, str(out / "traversals" / mname)))
        start = visit[int(srng.integers(len(visit)))]
        units.append(RenderUnit(path, wseed, mode, tour_of(visit, start), cond, recipe.seed + 17 * r + 1,
                                recipe.seed + 31 * r + 3, recipe.spacing, str(out / "traversals" / tname),
                                recipe.test_motion))  # the intermediate stretch and the test: one traversal
        plans.append(_Plan(env, scene.name, mname, tname, grid,  # the oracle is rebuilt from the grid
                           len(set(visit) - wing) / len(mapped), j))
        lightings.append(cond.lighting)
    return plans, units, lightings


@dataclass
class _Judged:
    """One environment's judged windows: the eligible ones, and its counts for the report."""

    found: list[Chosen]
    kinds: Counter
    windows: Counter
    fragile: Counter


def _render_and_judge(recipe: GeneratorRecipe, plans: list[_Plan], units: list[RenderUnit], model, out: Path,
                      pool: Pool, r: int, executor: Executor, progress: bool,
                      env_roles: dict[str, str] | None = None) -> list[Chosen]:
    """Render the round's traversals and judge every window of its environments (each of the role
    `env_roles` gives it; None: roles per block); the eligible ones (typed, in band, one role). An environment is judged
    in this process as soon as both its traversals are written, while the workers render the next ones;
    its counts join the pool's in plan order, so the round's windows and report are the same as judged
    after the last render."""
    window_plan = WindowPlan(recipe.stride, recipe.intermediate, recipe.variants)
    if len(units) != 2 * len(plans):
        raise ValueError(f"{len(units)} units for {len(plans)} plans: _round_plans gives a map and a test unit per plan")
    judged: dict[int, _Judged] = {}

    def judge(i: int) -> _Judged:
        return _judge_env(recipe, plans[i], model, out, window_plan, env_roles, progress)

    def rendered(u: int) -> None:  # plan u // 2, once both its traversals are complete on disk
        i = u // 2
        if i not in judged and all((Path(x.out) / "frames.csv").is_file() for x in units[2 * i:2 * i + 2]):
            judged[i] = judge(i)

    run_units(units, executor, progress, f"render round {r}", on_done=rendered)
    found = []
    for i, p in enumerate(plans):  # environments found whole on disk (a resumed round) are judged now
        j = judged.pop(i) if i in judged else judge(i)
        pool.grid[p.env] = p.grid
        pool.kinds.update(j.kinds)
        pool.windows.update(j.windows)
        pool.fragile.update(j.fragile)
        found.extend(j.found)
    return found


def _judge_env(recipe: GeneratorRecipe, p: _Plan, model, out: Path, window_plan: WindowPlan,
               env_roles: dict[str, str] | None, progress: bool) -> _Judged:
    """Every window of one environment, measured on the typing model's descriptors of its traversals."""
    from topobench_sim.vpr.cache import embed_traversal

    mdir, tdir = out / "traversals" / p.map_name, out / "traversals" / p.test_name
    mapt = _track(p.map_name, mdir, embed_traversal(model, mdir, progress=progress))
    test = _track(p.test_name, tdir, embed_traversal(model, tdir, progress=progress))
    route = route_oracle(p.grid).distances(np.concatenate([mapt.poses.points, test.poses.points]))
    j = _Judged([], Counter(), Counter(), Counter())
    for c in measure_windows(mapt, test, route, recipe.measure, window_plan):
        j.kinds[c.verdict.kind] += 1
        near = fragile_thresholds(c.verdict, recipe.measure, recipe.bands)
        j.fragile.update(near + (("any",) if near else ()))
        if c.type is None:
            j.windows[c.verdict.reason] += 1
        elif not in_band(c, recipe.bands) and stratum_of(recipe.strata, c.type, _value(c)) is None:
            j.windows[OUT_OF_BAND] += 1
        else:
            j.windows[c.type] += 1  # only these can be kept: memory stays with what is eligible
            j.found.append(Chosen(p.env, env_roles[p.env] if env_roles else None, c,
                                  test.poses.points[list(c.test_keys)]))
    return j


def training_unit(path: str, scene: SceneRecipe, condition: ConditionSpec, seed: int, spacing: float,
                  out: Path) -> RenderUnit:
    """The training tour of a scene: every region of its training world (the scene at another seed, a
    building storey by storey), under `condition` with `seed` for its draws, keyframed every `spacing` m.
    Training traversals are never evaluated; FabMap's shipped codebook is learned from these too."""
    world_seed = scene.seed + TRAIN_SEED_OFFSET
    regions, _, _, tour_of = _world_tours(variant_recipe(scene, world_seed, "as-is"))
    return RenderUnit(path, world_seed, "as-is", tour_of(regions, regions[0]), condition, seed, seed, spacing, str(out))


def _render_training(recipe: GeneratorRecipe, scenes, out: Path, executor: Executor, progress: bool) -> list[Path]:
    """A tour of every region of a training world per scene (the scene with another seed), never evaluated."""
    units = [training_unit(path, scene, recipe.map_condition, recipe.seed, recipe.spacing * 1.5,
                           out / "training" / "traversals" / f"{scene.name}-train") for path, scene in scenes]
    run_units(units, executor, progress, "render training")
    return [Path(u.out) for u in units]


@dataclass(frozen=True)
class _Round:
    """What a round renders and judges: its twin mode, aim, plans and units (a map and a test unit per
    plan), test lightings, each environment's role (None: roles per block), and whether it is a round
    of test sessions through round 0's worlds."""

    mode: str
    aim: Aim | None
    plans: list[_Plan]
    units: list[RenderUnit]
    lightings: list[str]
    roles: dict[str, str] | None
    sessions: bool


def _next_round(recipe: GeneratorRecipe, scenes, pool: Pool, want: dict[tuple[str, str], int], r: int,
                short: dict[str, int], banded: bool, out: Path) -> _Round:
    """Round r, composed from what the pool holds (its roles recorded in the pool)."""
    # Adjust the twins towards what is missing most: exact twins make A+P and A.O. cases, less
    # faithful ones make P.O. cases.
    need = {t: short[t] / max(1, recipe.cases[t]) for t in CASE_TYPES}
    mode = "as-is" if r == 0 else ("lower" if need["P.O."] > max(need["A+P"], need["A.O."]) else "raise")
    # Every A.O. quota filled: only novel windows can be A.O., so the test tours revisit the whole
    # mapped part instead of the wing (and the aim scales the earlier yields by what is revisited). Where
    # P.O. is then wanted most, they do it as another test session through round 0's worlds, twins as they
    # are, whose maps are already rendered (measured on the full benchmark of 35 worlds: 35 sessions kept 196
    # P.O. cases from 3 127 frames, where 30 new worlds with half-faithful twins had kept 207 from 6 093). Where A+P is wanted
    # most, new worlds with exact twins make it (a session's twins stay as they were).
    revisits_only = short["A.O."] <= 0
    again = revisits_only and mode == "lower"
    env_roles = uses_environment_roles(recipe.worlds, recipe.val_share)
    have = _role_worlds(recipe, scenes, pool.roles) if again and env_roles else None
    if have is not None:  # a role that still wants cases but has no world in round 0 gets new worlds instead
        again = all(have[role] > 0 for (t, role), n in want.items() if n > pool.count(t, role))
    mode = "as-is" if again else mode
    # Aim (roles per environment): only the validation and test worlds the earlier rounds' yields say
    # the open quotas need; the first round, or one without a prediction, is the recipe's full round.
    aim = aimed_round(pool.rounds, {k: n - pool.count(*k) for k, n in want.items()}, mode, len(scenes),
                      recipe.worlds, 1.0 if revisits_only else None, banded, have if again else None
                      ) if env_roles and pool.rounds else None
    sessions = _sessions(recipe, scenes, pool.roles if env_roles else None, aim, r) if again else None
    plans, units, lightings = _round_plans(recipe, scenes, r, mode, out, aim.worlds if aim else None,
                                           revisits_only, sessions, pool.conditions)
    roles = ({p.env: pool.roles[p.env] for p in plans} if env_roles else None) if again \
        else _round_roles(recipe, plans, r, aim)
    pool.roles.update(roles or {})
    for p in plans:
        pool.conditions.setdefault(p.env, []).append(p.condition)
    return _Round(mode, aim, plans, units, lightings, roles, again)


def generate(recipe_path: Path, out: Path, executor: Executor = Executor(), force: bool = False,
             progress: bool = True, match: Path | None = None, match_bands: int = DEFAULT_BANDS) -> dict:
    """Generate the split a recipe describes into `out` — calibrated to the reference split `match`
    when given (generate/recipe.py, `matched_recipe`) — and return the achieved-vs-target report."""
    from topobench_sim.vpr import get_model
    from topobench_sim.vpr.split_models import fitted_model

    require("sim", "topobench generate")
    recipe = load_generator(recipe_path)
    base = get_model(recipe.model)
    if match is not None:
        recipe = matched_recipe(recipe, Path(match), match_bands)
        _check_reference_model(recipe, base, Path(match))
    out = Path(out)
    _prepare_out(out, recipe, force)
    scenes = [(str(p), load_recipe(p)) for p in recipe.scenes]
    names = [s.name for _, s in scenes]
    if len(set(names)) != len(names):
        raise InputError(recipe_path, "field 'scenes': two scenes share a name", "give each scene recipe its own name")

    # 1. The typing model's vocabulary (or whitening), fitted on training worlds (other seeds of the same
    #    scenes), never on evaluated traversals.
    train_dirs = _render_training(recipe, scenes, out, executor, progress)
    model = fitted_model(base, train_dirs, out, dim=recipe.whitening_dim, progress=progress)

    # 2. Rounds of world variants (then of test sessions through round 0's) until every (type, role) count is filled.
    want = quotas(recipe)
    banded = bool(recipe.strata) or recipe.bands != default_bands(recipe.measure)  # types narrowed to bands
    pool = Pool()
    for r in range(recipe.max_rounds):
        short = {t: recipe.cases[t] - pool.count(t) for t in CASE_TYPES}
        if not any(v > 0 for v in short.values()):
            break
        rd = _next_round(recipe, scenes, pool, want, r, short, banded, out)
        judged_before = sum(pool.windows.values())
        found = _render_and_judge(recipe, rd.plans, rd.units, model, out, pool, r, executor, progress, rd.roles)
        before = {k: pool.count(*k) for k in want}
        _select(pool, found, recipe, want)
        pool.rounds.append(_round_record(pool, r, rd, before, sum(pool.windows.values()) - judged_before, len(found)))

    _prune_unused(out, pool)
    if recipe.mapping_model != recipe.model:
        _embed_mapping_model(recipe, train_dirs, out, progress)
    return _write(recipe, out, pool, model.id)


def _check_reference_model(recipe: GeneratorRecipe, base, reference: Path) -> None:
    """A split calibrated to a reference must be typed by the reference's model family (the base model and
    what it is fitted with, a vocabulary or a PCA whitening; each split fits its own on traversals it does
    not evaluate)."""
    from topobench_sim.io.manifest import model_family
    from topobench_sim.vpr.vlad import PatchModel, vocabulary_tag

    ours = f"{base.id}+{vocabulary_tag(base.vocabulary_k)}" if isinstance(base, PatchModel) else f"{base.id}+pw"
    theirs = model_family(recipe.matched_to["model"])
    if ours != theirs:
        raise InputError(reference, f"typed with {theirs}, the recipe types with {ours}",
                         "mine the reference with the recipe's model (topobench mine --model), or set the recipe's "
                         "model to the reference's")


def _embed_mapping_model(recipe: GeneratorRecipe, train_dirs: list[Path], out: Path, progress: bool) -> None:
    """The mapping model (≠ the typing model): fitted on the same training worlds and embedded for every
    kept traversal, so evaluation reads descriptors and never writes into the split."""
    from topobench_sim.vpr import get_model
    from topobench_sim.vpr.cache import embed_traversal
    from topobench_sim.vpr.split_models import fitted_model

    base = get_model(recipe.mapping_model)
    mapping = fitted_model(base, train_dirs, out, dim=recipe.whitening_dim, progress=progress)
    for folder in sorted((out / "traversals").iterdir()):
        embed_traversal(mapping, folder, progress=progress)


def _prune_unused(out: Path, pool: Pool) -> None:
    """Remove the traversals (and their descriptors) that no chosen case uses."""
    used = {c.cand.map for c in pool.chosen} | {c.cand.test for c in pool.chosen}
    for folder in sorted((out / "traversals").iterdir()):
        if folder.name not in used:
            shutil.rmtree(folder)
            for rows in (out / "descriptors").glob(f"*/{folder.name}.*"):
                rows.unlink()


def _case(ch: Chosen) -> Case:
    c, m = ch.cand, ch.cand.verdict.measure
    return Case(id=c.case_id, env=ch.env, type=c.type, variant=c.variant, role=ch.role,
                map=SeqRef(c.map, c.map_rows), intermediate=SeqRef(c.test, c.intermediate_rows),
                test=SeqRef(c.test, c.test_rows), gt=c.verdict.gt, route_to_gt=c.verdict.route_to_gt,
                s_plus=m.s_plus, s_minus=m.s_minus, ratio=m.ratio, distractor=m.distractor)  # at stored precision


def _with_factors(cases: list[Case], out: Path, pool: Pool, model_id: str, measure) -> list[Case]:
    """The chosen cases with their difficulty factors, measured as `topobench verify` measures them: from
    the stored traversals and typing descriptors, routes on each environment's floor plan."""
    from topobench_sim.ambiguity.factors import case_factors
    from topobench_sim.ambiguity.rederive import oracle_route
    from topobench_sim.io.split_view import factor_sources

    names = sorted({r.traversal for c in cases for r in (c.map, c.intermediate, c.test) if r.frames})
    src = factor_sources(out, names, model_id)
    done, route, env = [], None, None
    for c in cases:  # grouped by environment: one oracle at a time, each route search reused by its cases
        if c.env != env:
            env = c.env
            travs = sorted({t for k in cases if k.env == env for t in (k.map.traversal, k.test.traversal)})
            route = oracle_route(route_oracle(pool.grid[env]), np.concatenate([src.poses[t].points for t in travs]))
        done.append(replace(c, factors=case_factors(c, src, measure, route)))
    return done


def _write(recipe: GeneratorRecipe, out: Path, pool: Pool, model_id: str) -> dict:
    chosen = sorted(pool.chosen, key=lambda ch: (ch.env, ch.cand.test, ch.cand.end, ch.cand.variant))
    cases = [_case(ch) for ch in chosen]
    if not cases:
        raise InputError(out, "no candidate landed in a requested band", "widen the bands or add scenes")
    cases = _with_factors(cases, out, pool, model_id, recipe.measure)
    params = SplitParams(name=recipe.name, model=model_id, seed=recipe.seed, measure=recipe.measure, d=recipe.d,
                         val_share=recipe.val_share)
    fragile = {ch.cand.case_id: list(near) for ch in chosen
               if (near := fragile_thresholds(ch.cand.verdict, recipe.measure, recipe.bands))}
    report = GenerationReport(
        windows=dict(pool.windows), kinds=dict(pool.kinds),
        role_unit="environment" if uses_environment_roles(recipe.worlds, recipe.val_share) else "block",
        details={"target": recipe.cases, "achieved": {t: sum(c.type == t for c in cases) for t in CASE_TYPES},
                 "by_role": role_counts(cases),
                 "by_variant": {v: sum(c.variant == v for c in cases) for v in recipe.variants},
                 "bands": {k: [lo, hi if np.isfinite(hi) else None] for k, (lo, hi) in recipe.bands.items()},
                 "rounds": pool.rounds,
                 "fragile": {"tolerance": {"score": TOLERANCE.score, "ratio": TOLERANCE.ratio},
                             "windows": dict(sorted(pool.fragile.items())), "cases": fragile},
                 "built_with": numeric_stack()})
    if recipe.strata:
        fill = band_fill(recipe.strata, cases)
        report.details["match"] = {**recipe.matched_to, "strata": fill, "unfilled": unfilled_bands(fill),
                                   "s_plus_achieved": recognition_profile(cases)}
    gen = out / "generation"
    write_generation_report(out, report)
    from topobench_sim.report.stats import generation_markdown, ratio_histograms

    write_text_atomic(gen / "report.md", generation_markdown(recipe.name, report.to_json(), cases))
    ratio_histograms({recipe.name: cases}, gen / "ratios.png")
    if recipe.strata:
        from topobench_sim.report.stats import match_histograms

        match_histograms(report.details["match"]["strata"], gen / "match.png")
    # The split files last: their presence marks a finished generation.
    recipe_json = recipe.to_json()
    recipe_json["setting"] = "indoor"
    recipe_json["role_unit"] = report.role_unit
    recipe_json["training"] = sorted(p.name for p in (out / "training" / "traversals").iterdir())
    from topobench_sim.io.attribution import write_attribution

    write_attribution(out, recipe_json.get("asset_sha256"))
    write_split_files(Split(params, tuple(cases), recipe_json), out)
    write_json_atomic(out / "manifest.json", manifest(out))
    (gen / "progress.json").unlink(missing_ok=True)
    return report.to_json()
