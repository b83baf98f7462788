"""Split folders: `split.json`, `cases.jsonl`, `traversals/`, `descriptors/` (DESIGN §2)."""

from __future__ import annotations

import json
from dataclasses import asdict, fields, replace
from pathlib import Path

from topobench_sim.errors import InputError
from topobench_sim.io.atomic import write_json_atomic, write_text_atomic
from topobench_sim.io.fields import Fields, load_json, number_record, read_jsonl
from topobench_sim.io.traversal import read_frames
from topobench_sim.records import (CASE_TYPES, NO_DRIFT, REVISIT_TYPES, ROLES, SPLIT_SCHEMA, SPLIT_SCHEMAS, VARIANTS,
                                   Case, Factors, MeasureParams, OdometryNoise, SeqRef, Split, SplitParams,
                                   ViewpointGap)

_SPLIT_KEYS = frozenset({"schema_version", "name", "model", "seed", "measure", "d", "val_share", "odometry", "recipe"})
_CASE_KEYS = frozenset(f.name for f in fields(Case))
_CASE_KEYS_2 = _CASE_KEYS - {"factors"}  # schema 2 predates the difficulty factors
FACTORS_SCHEMA = 3  # the first split schema whose cases carry `factors`
MEASURE_BOUNDS = {"L": (1, None), "la": (1, None), "alpha": (0.0, None), "t2": (-1.0, 1.0), "halo": (0.0, None),
                  "gt_radius": (0.0, None), "gt_heading_deg": (0.0, 180.0)}
ODOMETRY_BOUNDS = {k: (0.0, None) for k in ("trans", "trans_floor", "rot", "rot_floor", "scale", "turn_scale",
                                            "yaw_per_m")}
# A split.json written before drift existed was made without it: its missing drift fields read as zero,
# so a pinned split keeps the odometry it was scored with (new splits always write all seven fields).
LEGACY_ODOMETRY = replace(OdometryNoise(), **NO_DRIFT)


def measure_params(f: Fields, defaults: MeasureParams | None = None) -> MeasureParams:
    """The measurement constants from an object (a split's `measure`, or a recipe's top level), unknown
    keys left to the caller; every bound checked."""
    return number_record(MeasureParams, f, MEASURE_BOUNDS, defaults)


def params_from_json(f: Fields) -> SplitParams:
    """Validate split parameters; unknown keys are errors."""
    version = f.schema("schema_version", SPLIT_SCHEMAS)
    m = f.obj("measure", {})
    m.reject_unknown({fd.name for fd in fields(MeasureParams)})
    o = f.obj("odometry", {})
    o.reject_unknown({fd.name for fd in fields(OdometryNoise)})
    d = SplitParams.__dataclass_fields__
    return SplitParams(
        name=f.str("name"), model=f.str("model"), seed=f.int("seed"), measure=measure_params(m),
        d=f.float("d", d["d"].default, minimum=0.0),
        val_share=f.float("val_share", d["val_share"].default, minimum=0.0, maximum=1.0),
        odometry=number_record(OdometryNoise, o, ODOMETRY_BOUNDS, LEGACY_ODOMETRY), schema_version=version,
    )


def _seq(f: Fields, key: str, frame_counts: dict[str, int] | None) -> SeqRef:
    s = f.obj(key)
    s.reject_unknown({"traversal", "frames"})
    name = s.str("traversal")
    frames = s.list("frames")
    for i in frames:
        if isinstance(i, bool) or not isinstance(i, int) or i < 0:
            raise s.error("frames", f"expected row indices (integers ≥ 0), got {i!r}")
    if frame_counts is not None and frames:
        if name not in frame_counts:
            raise s.error("traversal", f"traversal {name!r} is not in the split's traversals/ folder")
        if max(frames) >= frame_counts[name]:
            raise s.error("frames", f"row {max(frames)} is past the end of {name} ({frame_counts[name]} frames)")
    return SeqRef(traversal=name, frames=tuple(frames))


def factors_from_json(f: Fields) -> Factors:
    """Validate a case's `factors` object (docs/formats.md); unknown keys are errors."""
    f.reject_unknown({fd.name for fd in fields(Factors)})
    gap = f.raw("viewpoint_gap")
    if gap is not None:
        g = f.obj("viewpoint_gap")
        g.reject_unknown({"lateral_m", "yaw_deg"})
        gap = ViewpointGap(g.float("lateral_m", minimum=0.0), g.float("yaw_deg", minimum=0.0, maximum=180.0))
    pair = f.str_list("condition_pair")
    if len(pair) != 2:
        raise f.error("condition_pair", f"expected [map condition, test condition], got {pair!r}")
    return Factors(aliased_extent=f.int("aliased_extent", minimum=0), viewpoint_gap=gap,
                   spacing_ratio=f.float("spacing_ratio", minimum=0.0, nullable=True), condition_pair=(pair[0], pair[1]))


def case_from_json(data: object, file: str | Path, where: str,
                   frame_counts: dict[str, int] | None = None, schema: int = SPLIT_SCHEMA) -> Case:
    """Validate one case of a split of the given schema (3: with `factors`; 2: without);
    `frame_counts` (traversal → number of frames) checks the row indices."""
    f = Fields(data, file, where)
    f.reject_unknown(_CASE_KEYS if schema >= FACTORS_SCHEMA else _CASE_KEYS_2)
    ctype = f.choice("type", CASE_TYPES)
    variant = f.choice("variant", VARIANTS)
    mp, inter, test = (_seq(f, k, frame_counts) for k in ("map", "intermediate", "test"))
    if not mp.frames:
        raise f.error("map", "the map has no keyframes")
    if not test.frames:
        raise f.error("test", "the test sequence has no keyframes")
    if variant == "kidnapped" and inter.frames:
        raise f.error("intermediate", "a kidnapped case has no intermediate keyframes", "empty it or use variant 'loop'")
    n_map = len(mp.frames) + len(inter.frames)
    gt_raw = f.list("gt")
    if len(gt_raw) != len(test.frames):
        raise f.error("gt", f"{len(gt_raw)} lists for {len(test.frames)} test keyframes", "one list per test keyframe")
    gt: list[tuple[int, ...]] = []
    for members in gt_raw:
        if not isinstance(members, list) or any(
                isinstance(j, bool) or not isinstance(j, int) or not 0 <= j < n_map for j in members):
            raise f.error("gt", f"{members!r} is not a list of map indices in [0, {n_map})")
        gt.append(tuple(members))
    revisit = ctype in REVISIT_TYPES
    if revisit and not gt[-1]:
        raise f.error("type", f"type {ctype} but the last test keyframe has no ground-truth match",
                      "A+P and P.O. are revisits; A.O. is novel")
    if not revisit and any(j < len(mp.frames) for g in gt for j in g):
        raise f.error("gt", "a novel (A.O.) case has a mapping keyframe in its ground truth",
                      "only the robot's own intermediate keyframes may show a novel case's places")
    route = f.list("route_to_gt")
    if revisit and len(route) != n_map:
        raise f.error("route_to_gt", f"{len(route)} distances for {n_map} map indices", "one per map index")
    if not revisit and route:
        raise f.error("route_to_gt", "must be empty for a novel case")
    for r in route:
        if isinstance(r, bool) or not isinstance(r, (int, float)) or not r >= 0:
            raise f.error("route_to_gt", f"{r!r} is not a distance ≥ 0")
    distractor = f.raw("distractor")
    if distractor is not None and (isinstance(distractor, bool) or not isinstance(distractor, int)
                                   or not 0 <= distractor < n_map):
        raise f.error("distractor", f"{distractor!r} is not a map index in [0, {n_map}) or null")
    return Case(id=f.str("id"), env=f.str("env"), type=ctype, variant=variant, role=f.choice("role", ROLES),
                map=mp, intermediate=inter, test=test, gt=tuple(gt),
                route_to_gt=tuple(float(r) for r in route),
                s_plus=f.float("s_plus", nullable=True), s_minus=f.float("s_minus", nullable=True),
                ratio=f.float("ratio", nullable=True), distractor=distractor,
                factors=_factors(f) if schema >= FACTORS_SCHEMA else None)


def _factors(f: Fields) -> Factors:
    if "factors" not in f.data:
        raise f.error("factors", f"missing in a split of schema {FACTORS_SCHEMA}",
                      "regenerate the split, or give split.json schema_version 2 (no factors)")
    return factors_from_json(f.obj("factors"))


def case_to_json(case: Case) -> dict:
    """The JSON object of one case, fields in DESIGN order (`factors` last, left out where a case has none)."""
    d = asdict(case)
    if case.factors is None:
        del d["factors"]
    else:
        d["factors"]["condition_pair"] = list(case.factors.condition_pair)
    for key in ("map", "intermediate", "test"):
        d[key]["frames"] = list(d[key]["frames"])
    d["gt"] = [list(g) for g in case.gt]
    d["route_to_gt"] = list(case.route_to_gt)
    return d


def read_cases(path: Path, frame_counts: dict[str, int] | None = None, schema: int = SPLIT_SCHEMA) -> tuple[Case, ...]:
    """Read cases.jsonl of a split of the given schema; ids must be unique."""
    path = Path(path)
    if not path.is_file():
        raise InputError(path, "file not found", "a split folder needs cases.jsonl")
    cases: list[Case] = []
    seen: set[str] = set()
    for line_no, data in read_jsonl(path):
        case = case_from_json(data, path, f"line {line_no}", frame_counts, schema)
        if case.id in seen:
            raise InputError(path, f"line {line_no}, field 'id': duplicate case id {case.id!r}")
        seen.add(case.id)
        cases.append(case)
    if not cases:
        raise InputError(path, "no cases", "a split needs at least one case")
    return tuple(cases)


def traversal_frame_counts(split_dir: Path) -> dict[str, int]:
    """Number of frames of every traversal stored in a split."""
    root = Path(split_dir) / "traversals"
    if not root.is_dir():
        return {}
    return {p.name: len(read_frames(p / "frames.csv", check_images=False))
            for p in sorted(root.iterdir()) if p.is_dir()}


def read_split(split_dir: Path) -> Split:
    """Read a split folder and check every case against its traversals."""
    split_dir = Path(split_dir)
    if not split_dir.is_dir():
        raise InputError(split_dir, "split folder not found", "check the path")
    f = Fields(load_json(split_dir / "split.json"), split_dir / "split.json")
    f.reject_unknown(_SPLIT_KEYS)
    params = params_from_json(f)
    recipe = f.raw("recipe", {})
    if not isinstance(recipe, dict):
        raise f.error("recipe", "expected an object")
    cases = read_cases(split_dir / "cases.jsonl", traversal_frame_counts(split_dir), params.schema_version)
    return Split(params=params, cases=cases, recipe=recipe)


def write_split_files(split: Split, split_dir: Path) -> None:
    """Write split.json and cases.jsonl into `split_dir` (traversals and descriptors are written by their
    makers). A split of schema 3 must give every case its factors, one of schema 2 none (as read)."""
    split_dir = Path(split_dir)
    with_factors = split.params.schema_version >= FACTORS_SCHEMA
    bad = next((c.id for c in split.cases if (c.factors is None) == with_factors), None)
    if bad is not None:
        raise ValueError(f"case {bad} {'lacks' if with_factors else 'has'} factors in a split of schema "
                         f"{split.params.schema_version}")
    params = asdict(split.params)
    doc = {"schema_version": params.pop("schema_version"), **params, "recipe": split.recipe}  # measure, odometry nested
    lines = [json.dumps(case_to_json(c), allow_nan=False) for c in split.cases]  # all of them before any file:
    write_text_atomic(split_dir / "cases.jsonl", "\n".join(lines) + "\n")     # split.json marks a finished split
    write_json_atomic(split_dir / "split.json", doc)
