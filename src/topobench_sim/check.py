"""Re-check every case of a split against DESIGN §3 from the traversals' poses and the typing model's
descriptors, never from the case's own `gt` or type: the window kernel's verdict, pose ground truth,
the novelty of A.O. windows, route distances that respect geometry, and roles that never share a place.
`topobench verify` prints one line per violation."""

from __future__ import annotations

from collections import defaultdict
from dataclasses import asdict
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from topobench_sim.ambiguity.drift import TOLERANCE, fragile_thresholds
from topobench_sim.ambiguity.classify import sequence_similarity
from topobench_sim.ambiguity.factors import FACTOR_TOL, FactorSources, case_extent, pose_factors
from topobench_sim.ambiguity.rederive import (RouteFn, case_poses, case_similarity, oracle_route, rederive,
                                              travelled_route)
from topobench_sim.ambiguity.window import (NOVEL, REVISIT, Poses, judge_window, nearest_mapping_distance,
                                            pairwise_distance)
from topobench_sim.errors import InputError
from topobench_sim.records import Case, Split, SplitParams
from topobench_sim.world.recipe import SceneRecipe

ROUTE_TOL = 1e-6  # relative: the same poses on the same floor plan (or travelled distances) give the same route
ROUTE_SLACK = 0.2  # m: geodesic distances are measured on a 0.1 m grid, each end snapped to a cell


def _close(a: float | None, b: float | None, tol: float) -> bool:
    if a is None or b is None:
        return a is None and b is None
    return abs(a - b) <= tol


def _ties(case: Case, desc: Mapping[str, np.ndarray], la: int, s_minus: float | None) -> bool:
    """Whether the stored distractor's window scores S⁻ within the tolerance: a tie that last bits decided."""
    if case.distractor is None or s_minus is None:
        return False
    seq = sequence_similarity(case_similarity(case, desc), la, case.n_mapping)
    return bool(abs(seq[case.distractor] - s_minus) <= TOLERANCE.score)


def _extent_fragile(case: Case, src: FactorSources, params, route: RouteFn | None, i: int) -> bool:
    """Whether the window of the first `i` test keyframes was decided within the tolerance of a threshold
    (another host's last bits could turn it, and so the aliased extent)."""
    if not params.la <= i <= len(case.test.frames):
        return False
    test, prior = case_poses(case, src.poses)
    r2g = None if route is None else (lambda members: route(prior, members))
    v = judge_window(case_similarity(case, src.descriptors)[:i], test.take(np.arange(i)), prior, case.n_mapping,
                     params, route_to_gt=r2g)
    return bool(fragile_thresholds(v, params))


def check_factors(case: Case, src: FactorSources, params, route: RouteFn | None = None) -> list[str]:
    """Violations by a case's stored factors of what its poses, descriptors and conditions give
    (ambiguity/factors.py); none for a case that stores none (schema 2). Without `route` a revisit's
    aliased extent is not re-derived (its windows need route distances to every ground-truth set)."""
    f = case.factors
    if f is None:
        return []
    out = []
    fresh = pose_factors(case, src, params)
    if f.condition_pair != fresh.condition_pair:
        out.append(f"{case.id}: stored condition_pair {list(f.condition_pair)}, meta.json gives "
                   f"{list(fresh.condition_pair)}")
    a, b = f.viewpoint_gap, fresh.viewpoint_gap
    pairs = [("spacing_ratio", f.spacing_ratio, fresh.spacing_ratio)]
    if (a is None) != (b is None):
        out.append(f"{case.id}: stored viewpoint_gap {a and asdict(a)}, re-derived {b and asdict(b)}")
    elif a is not None:
        pairs += [("viewpoint_gap.lateral_m", a.lateral_m, b.lateral_m), ("viewpoint_gap.yaw_deg", a.yaw_deg, b.yaw_deg)]
    out += [f"{case.id}: stored {name} {x}, re-derived {y}" for name, x, y in pairs if not _close(x, y, FACTOR_TOL)]
    if route is not None or not case.is_revisit:
        extent = case_extent(case, src, params, route)
        boundary = len(case.test.frames) - min(extent, f.aliased_extent)  # the first window they disagree on
        if extent != f.aliased_extent and not _extent_fragile(case, src, params, route, boundary):
            out.append(f"{case.id}: stored aliased_extent {f.aliased_extent}, re-derived {extent}")
    return out


def check_case(case: Case, poses: Mapping[str, Poses], desc: Mapping[str, np.ndarray], params: SplitParams,
               route: RouteFn | None = None, sources: FactorSources | None = None) -> list[str]:
    """Violations of DESIGN §3 by one case (empty when it is what its type says). `route` measures
    route distances afresh (from the world, or along the traversal); without it the case's stored
    `route_to_gt` is used and only checked against the straight line. With `sources`, the case's
    stored factors are re-derived too (`check_factors`)."""
    out = []
    p = params.measure
    v = rederive(case, poses, desc, p, route)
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
        for name, a, b, tol in (("s_plus", case.s_plus, m.s_plus, TOLERANCE.score),
                                ("s_minus", case.s_minus, m.s_minus, TOLERANCE.score),
                                ("ratio", case.ratio, m.ratio, TOLERANCE.ratio)):
            if not _close(a, b, tol):
                out.append(f"{case.id}: stored {name} {a}, re-derived {b}")
        if case.distractor != m.distractor and not _ties(case, desc, p.la, m.s_minus):
            out.append(f"{case.id}: stored distractor {case.distractor}, re-derived {m.distractor}")
    if case.is_revisit and route is not None and v.gt[-1]:
        fresh = np.asarray(v.route_to_gt)
        off = np.flatnonzero(~np.isclose(np.asarray(case.route_to_gt), fresh, rtol=ROUTE_TOL, atol=ROUTE_TOL))
        if len(off):
            j = int(off[0])
            out.append(f"{case.id}: route_to_gt[{j}] = {case.route_to_gt[j]:.3f} m, but the route measured afresh is "
                       f"{fresh[j]:.3f} m ({len(off)} map indices differ)")
    elif case.is_revisit:
        members = list(v.gt[-1])
        if members:  # a route never beats the straight line
            pts = prior.points
            straight = np.min(pairwise_distance(pts, pts[members]), axis=1)
            short = np.flatnonzero(np.asarray(case.route_to_gt) < straight - ROUTE_SLACK)
            if len(short):
                j = int(short[0])
                out.append(f"{case.id}: route_to_gt[{j}] = {case.route_to_gt[j]:.3f} m is shorter than the straight "
                           f"line ({straight[j]:.3f} m)")
    return out + (check_factors(case, sources, p, route) if sources is not None else [])


def check_roles(cases: Sequence[Case], poses: Mapping[str, Poses], halo: float) -> list[str]:
    """Validation and test cases never share a place: in each environment, no validation case's test
    keyframe within `halo` (straight line, 3D) of a test case's; both variants of a window share a role."""
    out = []
    by_env: dict[str, dict[str, list[tuple[Case, np.ndarray]]]] = defaultdict(lambda: defaultdict(list))
    window_roles: dict[tuple[str, tuple[int, ...]], set[str]] = defaultdict(set)
    for c in cases:
        by_env[c.env][c.role].append((c, poses[c.test.traversal].take(np.asarray(c.test.frames)).points))
        window_roles[(c.test.traversal, c.test.frames)].add(c.role)
    for env, roles in sorted(by_env.items()):
        if not roles.get("val") or not roles.get("test"):
            continue
        test_xy = np.concatenate([xy for _, xy in roles["test"]])
        owner = [c.id for c, xy in roles["test"] for _ in range(len(xy))]
        for c, xy in roles["val"]:
            d = pairwise_distance(xy, test_xy)
            if d.min() <= halo:
                i, j = np.unravel_index(int(np.argmin(d)), d.shape)
                out.append(f"{c.id}: validation case within {d.min():.2f} m of test case {owner[j]} "
                           f"(test keyframe {int(i)}; roles need > {halo:g} m)")
    for (trav, rows), roles in sorted(window_roles.items()):
        if len(roles) > 1:
            out.append(f"{trav} rows {rows[0]}–{rows[-1]}: the variants of one window carry different roles")
    return out


def library_differences(recipe: dict) -> list[str]:
    """The asset libraries a split's worlds were furnished from (split.json's `asset_sha256`) that
    are not installed here as they were, one line each: the worlds, so their routes and images,
    could not be rebuilt the same."""
    recorded = recipe.get("asset_sha256") or {}
    if not recorded:
        return []
    from topobench_sim.assets import load_assets

    try:
        installed = load_assets().digests()
    except InputError as exc:
        return [f"asset libraries: {exc}"]
    out = []
    for name, sha in sorted(recorded.items()):
        have = installed.get(name)
        if have != sha:
            now = f"sha256 {have[:12]}…" if have else "not installed"
            out.append(f"asset library {name}: {now} here, the split was made with {sha[:12]}…")
    return out


class SplitRoutes:
    """Route distances of a split's cases measured afresh, never read from cases.jsonl (DESIGN §3): on a
    synthetic split, geodesics through each environment's floor plan (through the core between the
    storeys of a building), rebuilt from the scene recipes the split records — shipped, or the file
    at the recorded path — by sha256, the round's twin mode and the world's seed; on a mined or
    real split, |Δs| along each traversal and the straight line between traversals. `note` says why
    a synthetic split's worlds could not be rebuilt (its routes are then only checked against the
    straight line)."""

    def __init__(self, split_dir: Path, split: Split) -> None:
        self.split_dir, self.split = Path(split_dir), split
        self.note: str | None = None
        self._worlds: dict[str, SceneRecipe] | None = None
        self._s: dict[str, np.ndarray] = {}
        self._oracles: dict[str, object] = {}  # env → its route function, each route search reused
        if "scenes" in split.recipe:
            self._worlds = self._world_recipes()

    def _world_recipes(self) -> dict[str, SceneRecipe] | None:
        import hashlib
        import json

        from topobench_sim.generate.units import environment
        from topobench_sim.recipes import packaged
        from topobench_sim.world import load_recipe

        rec = self.split.recipe
        if library_differences(rec):
            self.note = "the asset libraries differ from those the split was made with"
            return None
        try:
            rounds = json.loads((self.split_dir / "generation" / "report.json").read_text())["rounds"]
            modes = {int(r["round"]): str(r["twins"]) for r in rounds if "worlds_of" not in r}  # a test session builds none
        except (OSError, ValueError, KeyError, TypeError) as exc:
            self.note = f"no generation report to rebuild the worlds from ({exc})"
            return None
        shas = rec.get("scene_sha256") or []
        if len(shas) != len(rec["scenes"]):
            self.note = f"split.json records {len(shas)} scene sha256 for {len(rec['scenes'])} scenes"
            return None
        out = {}
        for text, sha in zip(rec["scenes"], shas):
            candidates = [p for p in (packaged("scene").get(Path(text).stem), Path(text)) if p is not None and p.is_file()]
            path = next((p for p in candidates if hashlib.sha256(p.read_bytes()).hexdigest() == sha), None)
            if path is None:
                self.note = f"scene {text} is neither a shipped scene nor a file with the sha256 split.json records"
                return None
            scene = load_recipe(path)
            for r, mode in modes.items():
                for k in range(int(rec.get("worlds", 1))):
                    env, world = environment(scene, r, k, mode)
                    out[env] = world
        return out

    def _route(self, env: str) -> RouteFn:
        """The route function of one environment on its rebuilt floor plan (through the lift between the
        storeys of a building), to every frame of the traversals its cases use (`oracle_route`: one route
        search per member, reused by the environment's cases); the last two kept (cases come grouped by
        environment)."""
        from topobench_sim.io.traversal import read_frames
        from topobench_sim.routes.motion import platform_cameras
        from topobench_sim.world.storeys import build_building, building_oracle

        if env not in self._oracles:
            while len(self._oracles) >= 2:
                self._oracles.pop(next(iter(self._oracles)))
            names = sorted({t for c in self.split.cases if c.env == env for t in (c.map.traversal, c.test.traversal)})
            points = [[f.x, f.y, f.z] for n in names
                      for f in read_frames(self.split_dir / "traversals" / n / "frames.csv", check_images=False)]
            cameras = platform_cameras(self.split.recipe.get("test_motion"))  # a test platform's own camera height
            self._oracles[env] = oracle_route(building_oracle(build_building(self._worlds[env]), cameras),
                                              np.array(points))
        return self._oracles[env]

    def unknown_environment(self, case: Case) -> str | None:
        """Why a synthetic split's case names no world its recipe builds (a violation), or None."""
        if self._worlds is None:
            return None
        if case.env not in self._worlds:
            return f"{case.id}: environment {case.env!r} is no world the split's recipe builds"
        if case.map.traversal != f"{case.env}-map":
            return f"{case.id}: map traversal {case.map.traversal!r} is not environment {case.env!r}'s ({case.env}-map)"
        return None

    def _travelled(self, name: str) -> np.ndarray:
        if name not in self._s:
            from topobench_sim.io.traversal import read_frames

            frames = read_frames(self.split_dir / "traversals" / name / "frames.csv", check_images=False)
            self._s[name] = np.array([f.s for f in frames])
        return self._s[name]

    def for_case(self, case: Case) -> RouteFn | None:
        """route(prior poses, ground-truth members) → route distance of every map index to the nearest member."""
        if self._worlds is not None:
            if self.unknown_environment(case):
                return None
            return self._route(case.env)
        if "scenes" in self.split.recipe:
            return None
        return travelled_route(case, {n: self._travelled(n) for n in (case.map.traversal, case.intermediate.traversal)})


def check_split(split_dir: Path, routes: SplitRoutes | None = None) -> list[str]:
    """Every DESIGN §3 violation of a split on disk, one line each."""
    from topobench_sim.io.split import read_split
    from topobench_sim.io.split_view import case_traversals, factor_sources

    split_dir = Path(split_dir)
    routes = routes or SplitRoutes(split_dir, read_split(split_dir))
    split = routes.split  # read once: reading a split checks every traversal's frames
    src = factor_sources(split_dir, case_traversals(split), split.params.model)
    out = []
    for c in sorted(split.cases, key=lambda c: c.env):
        unknown = routes.unknown_environment(c)
        out += ([unknown] if unknown else []) + check_case(c, src.poses, src.descriptors, split.params,
                                                           routes.for_case(c), src)
    order = {c.id: i for i, c in enumerate(split.cases)}
    out.sort(key=lambda line: order.get(line.split(":", 1)[0], len(order)))
    return out + check_roles(split.cases, src.poses, split.params.measure.halo)


def verify_split(split_dir: Path, against: Path | None = None) -> tuple[list[str], bool]:
    """`topobench verify`: the split against a pin (`against`: identical, equivalent or different, each
    difference named) or else against its own manifest.json (bytes) when it has one, then every case
    against DESIGN §3. Returns the lines to print and whether all holds."""
    from topobench_sim.io.manifest import read_pin, verify
    from topobench_sim.io.split import read_split

    split_dir = Path(split_dir)
    if not split_dir.is_dir():
        raise InputError(split_dir, "split folder not found", "check the path")
    lines: list[str] = []
    same = True
    if against is not None:
        from topobench_sim.equivalence import DIFFERENT, compare_to_pin

        comparison = compare_to_pin(split_dir, read_pin(Path(against)))
        lines += [*comparison.lines, comparison.summary]
        same = comparison.level != DIFFERENT
    elif (split_dir / "manifest.json").exists():
        diffs = verify(split_dir)
        own = split_dir / "manifest.json"
        lines += diffs + [f"{split_dir}: {'matches' if not diffs else f'{len(diffs)} differences from'} {own}"]
        same = not diffs
    split = read_split(split_dir)
    libraries = library_differences(split.recipe)
    lines += libraries
    routes = SplitRoutes(split_dir, split)
    violations = check_split(split_dir, routes)
    lines += [f"violation: {v}" for v in violations]
    if routes.note:
        lines.append(f"{split_dir}: route distances checked against the straight line only, and revisits' aliased "
                     f"extents not re-derived: {routes.note}")
    factors = ("with their difficulty factors" if all(c.factors is not None for c in split.cases)
               else f"(schema {split.params.schema_version}: no difficulty factors stored)")
    lines.append(f"{split_dir}: {len(split.cases)} cases {factors} re-checked against DESIGN §3 from poses, descriptors and "
                 f"{'straight lines' if routes.note else 'routes measured afresh'}: "
                 f"{len(violations) or 'no'} violation{'s' if len(violations) != 1 else ''}")
    return lines, same and not violations and not libraries
