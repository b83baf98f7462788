"""Generator recipes (`generators/*.yaml`): which scenes, how many cases of each type in which
ratio band, test length, conditions, variants, reference model, seed. Unknown keys are errors."""

from __future__ import annotations

import hashlib
import math
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path

from topobench_sim.ambiguity.calibration import (DEFAULT_BANDS, Stratum, defining_value, match_strata, recognition_profile,
                                                 stratum_of)
from topobench_sim.errors import InputError
from topobench_sim.io.fields import Fields, load_yaml
from topobench_sim.io.split import measure_params
from topobench_sim.records import CASE_TYPES, VARIANTS, MeasureParams
from topobench_sim.routes.motion import TestMotion
from topobench_sim.vpr.names import DEFAULT_MAPPING_MODEL, DEFAULT_MODEL
from topobench_sim.world.conditions import LIGHTING_PRESETS, Condition

def default_bands(measure: MeasureParams = MeasureParams()) -> dict[str, tuple[float, float]]:
    """The full type definitions as bands (DESIGN §3): A+P r ≥ α (unbounded: a distractor may score above
    the true place), P.O. r < α, A.O. S⁻ ≥ τ_a."""
    return {"A+P": (measure.alpha, math.inf), "P.O.": (0.0, measure.alpha), "A.O.": (measure.tau_a, 1.0)}


@dataclass(frozen=True)
class ConditionSpec:
    """The appearance of a test traversal (see world.conditions)."""

    lighting: str = "day"
    intensity: float = 1.0
    moved: float = 0.0
    clutter: int = 0
    people: int = 0

    def condition(self, seed: int) -> Condition:
        """The world condition with its seed."""
        return Condition(lighting=self.lighting, intensity=self.intensity, moved=self.moved, clutter=self.clutter,
                         seed=seed, people=self.people)

    def to_json(self) -> dict:
        """As split.json records it (`people` only where there are some)."""
        d = asdict(self)
        if not d["people"]:
            del d["people"]
        return d


@dataclass(frozen=True)
class GeneratorRecipe:
    """A synthetic split's recipe. Bands: the ratio r for A+P and P.O., S⁻ for A.O. Each round builds
    `worlds` environments (world seeds) of every scene."""

    name: str
    scenes: tuple[Path, ...]
    cases: dict[str, int]
    bands: dict[str, tuple[float, float]] = field(default_factory=default_bands)
    measure: MeasureParams = MeasureParams()
    d: float = 3.0
    spacing: float = 0.5
    stride: int = 2
    intermediate: int = 20
    map_condition: ConditionSpec = ConditionSpec("day")
    test_conditions: tuple[ConditionSpec, ...] = (ConditionSpec("dusk"),)
    variants: tuple[str, ...] = VARIANTS
    val_share: float = 0.2
    model: str = DEFAULT_MODEL
    mapping_model: str = DEFAULT_MAPPING_MODEL
    whitening_dim: int = 64
    max_rounds: int = 4
    worlds: int = 1
    seed: int = 0
    scene_names: tuple[str, ...] = ()  # the scenes as the recipe writes them (paths relative to it)
    strata: tuple[Stratum, ...] = ()   # --match: bands with their own counts, inside `bands`
    matched_to: dict = field(default_factory=dict)  # --match: the reference split it was calibrated to
    test_motion: TestMotion | None = None  # how the test tours are driven (None: along the planned line, as the map)

    def uses_assets(self) -> bool:
        """Whether a scene of the recipe is furnished from the asset libraries (the catalog style)."""
        from topobench_sim.world import load_recipe

        return any(load_recipe(p).style == "catalog" for p in self.scenes)

    def digest(self) -> str:
        """sha256 of the resolved recipe: a resumed generation must be the same recipe."""
        return hashlib.sha256(repr(sorted(self.to_json().items())).encode()).hexdigest()[:16]

    def to_json(self) -> dict:
        """The resolved recipe, as stored in split.json: scenes as the recipe names them, with the
        sha256 of each scene file, so the record is the same wherever the checkout lies."""
        d = asdict(self)
        d["scenes"] = list(self.scene_names) or [p.name for p in self.scenes]
        d["scene_sha256"] = [hashlib.sha256(Path(p).read_bytes()).hexdigest() for p in self.scenes]
        if self.uses_assets():  # the libraries the worlds are furnished from: part of what makes them
            from topobench_sim.assets import load_assets

            d["asset_sha256"] = dict(sorted(load_assets().digests().items()))
        del d["scene_names"]
        d["bands"] = {k: [lo, hi if math.isfinite(hi) else None] for k, (lo, hi) in self.bands.items()}
        d["test_conditions"] = [c.to_json() for c in self.test_conditions]
        d["map_condition"] = self.map_condition.to_json()
        d["variants"] = list(self.variants)
        for key in ("strata", "matched_to"):  # only a matched recipe has them: other splits keep their bytes
            if not d[key]:
                del d[key]
        if self.test_motion is None:  # a recipe without the block keeps its bytes too
            del d["test_motion"]
        else:
            d["test_motion"] = self.test_motion.to_json()
        return d

    def band_open(self, ctype: str, value: float | None, kept: int) -> bool:
        """Whether a case of this type and measured value may join `kept` others of its stratum (always,
        for a type without strata)."""
        if not any(s.type == ctype for s in self.strata):
            return True
        k = stratum_of(self.strata, ctype, value)
        return k is not None and kept < self.strata[k].count


_MEASURE_KEYS = frozenset(f.name for f in fields(MeasureParams))
_KEYS = frozenset({"name", "scenes", "cases", "bands", "d", "spacing", "stride", "intermediate", "map_condition",
                   "test_conditions", "variants", "val_share", "model", "mapping_model", "whitening_dim", "max_rounds",
                   "worlds", "seed", "test_motion"}) | _MEASURE_KEYS
_MOTION_KEYS = frozenset({"lateral_sigma", "lateral_length", "clearance", "spacing", "rate", "speed_time",
                          "look_amplitude", "look_time", "camera_height", "pitch"})


def _condition(data: object, path: Path, where: str) -> ConditionSpec:
    f = Fields(data, path, where)
    f.reject_unknown({"lighting", "intensity", "moved", "clutter", "people"})
    return ConditionSpec(f.choice("lighting", tuple(LIGHTING_PRESETS), "day"), f.float("intensity", 1.0, minimum=0.05),
                         f.float("moved", 0.0, minimum=0.0, maximum=1.0), f.int("clutter", 0, minimum=0),
                         f.int("people", 0, minimum=0))


def test_motion_block(data: object, path: Path | str, where: str = "test_motion") -> TestMotion:
    """A `test_motion` block (routes/motion.py TestMotion; absent keys take its defaults), each value
    checked: lengths and times positive, spacing [low, high] with low ≤ high, angles within reach."""
    f = Fields({} if data is None else data, path, f"field '{where}'")
    f.reject_unknown(_MOTION_KEYS)
    d = TestMotion()
    spacing = tuple(f.numbers("spacing", 2, list(d.spacing)))
    if spacing[0] < 0.1:
        raise f.error("spacing", f"the least spacing must be at least 0.1 m, got {spacing[0]:g}")
    if spacing[0] > spacing[1]:
        raise f.error("spacing", f"low {spacing[0]:g} exceeds high {spacing[1]:g}", "write [low, high] in metres")
    return TestMotion(
        lateral_sigma=f.float("lateral_sigma", d.lateral_sigma, minimum=0.0, maximum=2.0),
        lateral_length=f.float("lateral_length", d.lateral_length, minimum=0.5, maximum=100.0),
        clearance=f.float("clearance", d.clearance, minimum=0.0, maximum=1.0), spacing=spacing,
        rate=f.float("rate", d.rate, minimum=0.1, maximum=30.0),
        speed_time=f.float("speed_time", d.speed_time, minimum=0.1, maximum=600.0),
        look_amplitude=f.float("look_amplitude", d.look_amplitude, minimum=0.0, maximum=90.0),
        look_time=f.float("look_time", d.look_time, minimum=0.1, maximum=600.0),
        camera_height=f.float("camera_height", d.camera_height, minimum=0.2, maximum=2.5, nullable=True),
        pitch=f.float("pitch", d.pitch, minimum=-60.0, maximum=60.0))


def load_test_motion(path: Path | str) -> TestMotion:
    """The `test_motion` block of a generator recipe (a path, or the name of a shipped one), alone:
    what `topobench world render --test-motion RECIPE` drives its route by."""
    from topobench_sim.recipes import resolve

    path = resolve("generator", path)
    data = load_yaml(path, "recipe", "generators/")
    if not isinstance(data, dict) or "test_motion" not in data:
        raise InputError(path, "has no test_motion block",
                         "add one (docs/generation.md) or pass --test-motion alone for the defaults")
    return test_motion_block(data["test_motion"], path)


def _scene_path(text: str, recipe_path: Path) -> Path:
    from topobench_sim.recipes import packaged

    for base in (recipe_path.parent, recipe_path.parent.parent, Path.cwd()):
        try:
            p = (base / text).resolve()
            if p.is_file():
                return p
        except OSError:  # a name the filesystem refuses (too long, say) is not a scene either
            continue
    if text in packaged("scene"):  # a shipped scene by name
        return packaged("scene")[text]
    raise InputError(recipe_path, f"field 'scenes': {text} not found",
                     "paths are relative to the recipe or the folder above it, or name a shipped scene")


def load_generator(path: Path | str) -> GeneratorRecipe:
    """Read and validate a generator recipe (a path, or the name of a shipped one)."""
    from topobench_sim.recipes import resolve

    path = resolve("generator", path)
    data = load_yaml(path, "recipe", "generators/")
    f = Fields(data, path)
    f.reject_unknown(_KEYS)
    scenes = f.str_list("scenes")
    if not scenes:
        raise f.error("scenes", "no scenes", "name at least one scenes/*.yaml")
    cases = f.obj("cases")
    cases.reject_unknown(set(CASE_TYPES))
    counts = {t: cases.int(t, 0, minimum=0) for t in CASE_TYPES}
    if sum(counts.values()) == 0:
        raise f.error("cases", "asks for no cases")
    measure = measure_params(f)
    bands = default_bands(measure)
    if "bands" in f.data:
        b = f.obj("bands")
        b.reject_unknown(set(CASE_TYPES))
        for t in CASE_TYPES:
            if t in b.data:
                v = b.list(t)
                if len(v) == 2 and v[1] is None:  # an open upper bound
                    v = [v[0], math.inf]
                if (len(v) != 2 or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)
                        or any(math.isnan(float(x)) for x in v) or float(v[0]) > float(v[1])):
                    raise b.error(t, f"expected [low, high], got {v!r}")
                bands[t] = (float(v[0]), float(v[1]))
    inside = default_bands(measure)
    for t, (lo, hi) in bands.items():
        if lo < inside[t][0] - 1e-12 or hi > inside[t][1] + 1e-12:
            raise f.error("bands", f"{t} band [{lo:g}, {hi:g}] leaves the type's definition [{inside[t][0]:g}, {inside[t][1]:g}]",
                          "a band may only narrow its type (DESIGN §3)")
    variants = tuple(f.list("variants", list(VARIANTS)))
    for v in variants:
        if v not in VARIANTS:
            raise f.error("variants", f"unknown variant {v!r}", f"use {', '.join(VARIANTS)}")
    conds = tuple(_condition(c, path, f"test_conditions[{i}]") for i, c in enumerate(f.list("test_conditions", [{"lighting": "dusk"}])))
    if not conds:
        raise f.error("test_conditions", "empty", "give at least one condition")
    return GeneratorRecipe(
        name=f.str("name"), scenes=tuple(_scene_path(str(s), path) for s in scenes), cases=counts, bands=bands,
        scene_names=tuple(str(s) for s in scenes), measure=measure,
        d=f.float("d", 3.0, minimum=0.0), spacing=f.float("spacing", 0.5, minimum=0.1),
        stride=f.int("stride", 2, minimum=1), intermediate=f.int("intermediate", 20, minimum=0),
        map_condition=_condition(f.raw("map_condition", {"lighting": "day"}), path, "map_condition"),
        test_conditions=conds, variants=variants, val_share=f.float("val_share", 0.2, minimum=0.0, maximum=1.0),
        model=f.str("model", DEFAULT_MODEL), mapping_model=f.str("mapping_model", DEFAULT_MAPPING_MODEL),
        whitening_dim=f.int("whitening_dim", 64, minimum=2),
        max_rounds=f.int("max_rounds", 4, minimum=1), worlds=f.int("worlds", 1, minimum=1), seed=f.int("seed", 0),
        test_motion=test_motion_block(f.raw("test_motion"), path) if "test_motion" in f.data else None)


def matched_recipe(recipe: GeneratorRecipe, reference: Path, bands: int = DEFAULT_BANDS) -> GeneratorRecipe:
    """The recipe calibrated to a reference split (`generate --match`): per type the reference has,
    quantile bands of its r or S⁻ with counts in its proportions, scaled to the recipe's total; the
    other types keep the recipe's counts and bands. The reference must be measured with the recipe's
    constants (its typing model is checked against the split's by `generate`)."""
    from topobench_sim.io.split import read_split

    ref = read_split(reference)
    if ref.params.measure != recipe.measure:
        differ = ", ".join(f"{k} {v} (recipe {getattr(recipe.measure, k)})" for k, v in asdict(ref.params.measure).items()
                           if getattr(recipe.measure, k) != v)
        raise InputError(reference, f"measured with other constants: {differ}",
                         "mine the reference with the recipe's constants or set them in the recipe")
    if bands < 1:
        raise InputError("--match-bands", f"must be at least 1, got {bands}")
    strata = match_strata(ref.cases, recipe.cases, bands)
    counts = {t: (sum(s.count for s in strata if s.type == t) if any(s.type == t for s in strata) else recipe.cases[t])
              for t in CASE_TYPES}
    hull = {t: (min(s.low for s in strata if s.type == t), max(s.high for s in strata if s.type == t))
            for t in CASE_TYPES if any(s.type == t for s in strata)}
    digest = hashlib.sha256((Path(reference) / "cases.jsonl").read_bytes()).hexdigest()
    source = {"split": ref.params.name, "model": ref.params.model, "cases_sha256": digest, "bands": bands,
              "cases": {t: sum(c.type == t and defining_value(c) is not None for c in ref.cases) for t in CASE_TYPES},
              "s_plus": recognition_profile(ref.cases)}
    return replace(recipe, cases=counts, bands={**recipe.bands, **hull}, strata=strata, matched_to=source)
