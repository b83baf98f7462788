"""Real splits rebuilt from downloaded datasets: a recipe names the dataset format and which
traversals are mapped and which are tested; `topobench generate RECIPE --data ROOT` imports them
(in their published layouts), fits the whitening on the maps, mines every pair by the reference
rules and writes one split."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from pathlib import Path

from topobench_sim.errors import InputError
from topobench_sim.io.atomic import staged_dir
from topobench_sim.io.generation_report import GenerationReport, write_generation_report
from topobench_sim.io.fields import Fields, load_yaml
from topobench_sim.io.split import write_split_files
from topobench_sim.io.traversal import read_traversal
from topobench_sim.records import CASE_TYPES, MeasureParams, Split, SplitParams
from topobench_sim.vpr.names import DEFAULT_MODEL

_KEYS = frozenset({"name", "source", "setting", "pairs", "t2", "L", "stride", "d", "model", "seed", "val_share",
                   "stride_m", "sequence_key", "notes"})


@dataclass(frozen=True)
class RealRecipe:
    """Which traversals of which dataset, mined how."""

    name: str
    source: str
    setting: str
    pairs: tuple[tuple[str, tuple[str, ...]], ...]
    t2: float = 0.35
    L: int = 10
    stride: int = 2
    d: float = 3.0
    model: str = DEFAULT_MODEL
    seed: int = 0
    val_share: float = 0.2
    stride_m: float | None = None


def is_real_recipe(path: Path | str) -> bool:
    """A generator recipe that names a dataset `source` rebuilds a real split."""
    from topobench_sim.recipes import resolve

    data = load_yaml(resolve("generator", path), "recipe", "generators/")
    return isinstance(data, dict) and "source" in data


def load_real(path: Path | str) -> RealRecipe:
    """Read and validate a real-split recipe (a path, or the name of a shipped one)."""
    from topobench_sim.adapters import formats
    from topobench_sim.recipes import resolve

    path = resolve("generator", path)
    f = Fields(load_yaml(path, "recipe", "generators/"), path)
    f.reject_unknown(_KEYS)
    pairs = []
    for i, p in enumerate(f.list("pairs")):
        pf = Fields(p, path, f"pairs[{i}]")
        pf.reject_unknown({"map", "tests"})
        tests = pf.list("tests")
        if not tests or not all(isinstance(t, str) and t for t in tests):
            raise pf.error("tests", "expected a list of traversal names")
        pairs.append((pf.str("map"), tuple(tests)))
    if not pairs:
        raise f.error("pairs", "no pairs", "name at least one map and its test traversals")
    return RealRecipe(name=f.str("name"), source=f.choice("source", tuple(formats())), setting=f.choice("setting",
                      ("indoor", "outdoor")), pairs=tuple(pairs), t2=f.float("t2", 0.35, minimum=0.0),
                      L=f.int("L", 10, minimum=1), stride=f.int("stride", 2, minimum=1), d=f.float("d", 3.0, minimum=0.0),
                      model=f.str("model", DEFAULT_MODEL), seed=f.int("seed", 0),
                      val_share=f.float("val_share", 0.2, minimum=0.0, maximum=1.0),
                      stride_m=f.float("stride_m", None, minimum=0.0, nullable=True))


def _roles(recipe: RealRecipe, env_of: dict[str, str], tracks: dict, judged: dict, params: MeasureParams):
    """Block roles per environment over all its test traversals and the windows of every map of it."""
    from topobench_sim.mine import TestRoles, test_roles

    by_env: dict[str, set[str]] = {}
    for m, tests in recipe.pairs:
        by_env.setdefault(env_of[m], set()).update(tests)
    by_track, notes = {}, []
    for env, tests in sorted(by_env.items()):
        windows = [w for m, _ in recipe.pairs if env_of[m] == env for w in judged[m]]
        drawn = test_roles([tracks[t] for t in sorted(tests)], windows, params, recipe.val_share, recipe.seed, env)
        by_track.update(drawn.by_track)
        notes += [f"{env}: {n}" for n in drawn.notes]
    return TestRoles(by_track, tuple(notes))


def generate_real(recipe_path: Path, out: Path, data: Path | None, force: bool = False, progress: bool = True) -> dict:
    """Import, fit the typing model on the maps, mine and write; returns the counts per type and pair."""
    from topobench_sim.adapters import formats
    from topobench_sim.ambiguity.mining import WindowPlan
    from topobench_sim.ambiguity.roles import role_counts
    from topobench_sim.ambiguity.factors import traversal_sources
    from topobench_sim.mine import keyframe_track, mine_cases, mine_windows, with_factors
    from topobench_sim.vpr import get_model
    from topobench_sim.vpr.cache import embed_traversal
    from topobench_sim.vpr.split_models import fitted_model
    from topobench_sim.vpr.vlad import PatchModel

    recipe = load_real(recipe_path)
    if data is None:
        raise InputError(recipe_path, f"rebuilding a {recipe.source} split needs the downloaded data",
                         "pass --data ROOT (docs/datasets.md says what to download)")
    data = Path(data)
    names = sorted({n for m, tests in recipe.pairs for n in (m, *tests)})
    for n in names:
        try:
            found = (data / n).exists()
        except OSError:  # a name the filesystem refuses (too long, say)
            found = False
        if not found:
            raise InputError(data / n, f"traversal {n!r} of {recipe_path} not found", f"download it into {data}")
    imp = formats()[recipe.source].importer
    with staged_dir(out, force) as tmp:
        for n in names:
            imp(data / n, tmp / "traversals" / n, stride_m=recipe.stride_m)
        travs = {n: read_traversal(tmp / "traversals" / n) for n in names}
        base = get_model(recipe.model)
        maps = sorted({m for m, _ in recipe.pairs})
        model = fitted_model(base, [tmp / "traversals" / m for m in maps], tmp, progress=progress)
        desc = {n: embed_traversal(model, tmp / "traversals" / n, progress=progress) for n in names}
        tracks = {n: keyframe_track(travs[n], desc[n]) for n in names}
        params = MeasureParams(L=recipe.L, t2=recipe.t2)
        plan = WindowPlan(stride=recipe.stride)
        judged = {m: mine_windows(tracks[m], [tracks[t] for t in tests], params, plan) for m, tests in recipe.pairs}
        roles = _roles(recipe, {m: travs[m].meta.env for m in maps}, tracks, judged, params)
        cases, per_pair, windows = [], {}, Counter()
        for m, tests in recipe.pairs:
            mined = mine_cases(judged[m], roles, env=travs[m].meta.env, prefix=f"{m}--")
            per_pair[m] = {t: sum(c.type == t for c in mined.cases) for t in CASE_TYPES}
            windows.update(mined.windows)
            cases += mined.cases
        if not cases:
            raise InputError(recipe_path, "no case could be mined from any pair", "check the pairs revisit their maps")
        cases = list(with_factors(cases, traversal_sources(list(travs.values()), desc), params))
        sp = SplitParams(name=recipe.name, model=model.id, seed=recipe.seed, measure=params, d=recipe.d,
                         val_share=recipe.val_share)
        meta = {"source": recipe.source, "setting": recipe.setting, "t2": recipe.t2, "data": str(data),
                "pairs": [{"map": m, "tests": list(t)} for m, t in recipe.pairs], "counts_per_map": per_pair,
                ("vocabulary" if isinstance(base, PatchModel) else "whitening"): "fitted on the maps",
                "role_unit": "block"}
        write_split_files(Split(sp, tuple(cases), meta), tmp)
        details = {**meta, "by_role": role_counts(cases), "validation": list(roles.notes)}
        write_generation_report(tmp, GenerationReport(dict(windows), "block", details=details))
    return {"counts": {t: sum(c.type == t for c in cases) for t in CASE_TYPES}, "per_map": per_pair,
            "by_role": role_counts(cases), "validation": list(roles.notes)}
