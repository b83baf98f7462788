"""Which VPR model should type splits and which should map? Recall on a real corridor pair,
cross-model agreement, the score scale on rendered training worlds, and cost, for each model
and each whitening (raw; PCA on the corridor's map traversal; PCA and supervised whitening
fitted on rendered training worlds).

Run: .venv/bin/python benchmarks/vpr_quality.py [--work out/vpr-quality] [--models a,b,…] [--shrinkage 0.1]
Renders and descriptors are cached in --work, so a second run only refits and prints.
The training worlds are the shipped scenes at seed + 10007 (as generation uses), toured by day,
at dusk and at night; a second set at seed + 20014 (day and night) is held out: nothing is fitted
on it. About 3100 renders; the first run took about 40 min on 2 cores shared with other work (DINOv2
most of it); reruns 1–3 min.
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import scipy.sparse

import vpr as vpr_bench
from topobench_sim.errors import InputError
from topobench_sim.io.traversal import read_frames
from topobench_sim.render.traversal import write_rendered_traversal
from topobench_sim.routes import RouteSpec, plan_route
from topobench_sim.vpr import fit_whitening, get_model
from topobench_sim.vpr.agreement import agreement_from_scores
from topobench_sim.vpr.cache import embed_traversal
from topobench_sim.vpr.images import load_rgb
from topobench_sim.vpr.whitening import fit_supervised_whitening, same_place_pairs
from topobench_sim.world import Condition, GeodesicOracle, build_world, load_recipe

ROOT = Path(__file__).resolve().parents[1]
CORRIDOR = ROOT / "tests" / "data" / "corridor"
MODELS = ("effnet-lite0-gem", "effnet-lite1-gem", "effnet-lite2-gem", "dinov2s-gem", "dinov2s-cls")
WHITENINGS = ("raw", "pw-map", "pw-syn", "lw-syn")
DIM = 64
TRAIN_OFFSET, HELDOUT_OFFSET = 10007, 20014
NEAR_M, MAX_YAW_DEG, FAR_M = 1.5, 40.0, 6.0


@dataclass(frozen=True)
class Tour:
    """One rendered tour of a world: its condition, keyframe spacing, start and route seed."""

    label: str
    condition: Condition
    spacing: float
    reverse: bool
    route_seed: int


# Day as the map; dusk on the same tour with other keyframe positions; night with moved objects
# and clutter on a tour that starts from the other end, so the views differ in pose as well.
TOURS = (Tour("day", Condition("day"), 0.75, False, 1),
         Tour("dusk", Condition("dusk"), 0.6, False, 2),
         Tour("night", Condition("night", moved=0.2, clutter=4), 0.6, True, 3))


def nearest_first(world, oracle: GeodesicOracle, start: int) -> tuple[str, ...]:
    """Region ids in visiting order: from `start`, always on to the geodesically nearest unvisited
    region (unreachable ones are left out)."""
    regions = list(world.plan.regions)
    dist = oracle.distances(np.array([r.center for r in regions]))
    order, left = [start % len(regions)], set(range(len(regions))) - {start % len(regions)}
    while left:
        nxt = min(left, key=lambda j: (dist[order[-1], j], j))
        if not np.isfinite(dist[order[-1], nxt]):
            break
        order.append(nxt)
        left.remove(nxt)
    return tuple(regions[i].id for i in order)


def render_worlds(work: Path, offset: int, tours: tuple[Tour, ...] = TOURS) -> list[Path]:
    """Render every shipped scene at seed + offset under each tour's condition, unless already on
    disk; the traversal folders."""
    dirs = []
    for path in sorted((ROOT / "scenes").glob("*.yaml")):
        scene = load_recipe(path)
        world = None
        for t in tours:
            out = work / "traversals" / f"{scene.name}-{t.label}"
            dirs.append(out)
            if (out / "frames.csv").is_file():
                continue
            if world is None:
                world = build_world(replace(scene, seed=scene.seed + offset))
                oracle = GeodesicOracle(world.free)
            route = plan_route(world, oracle, RouteSpec(nearest_first(world, oracle, -1 if t.reverse else 0),
                                                        t.spacing, seed=offset + t.route_seed))
            write_rendered_traversal(world, route, replace(t.condition, seed=offset + t.route_seed), out,
                                     seed=offset + t.route_seed)
    return dirs


@dataclass
class Synthetic:
    """Frames of a set of rendered worlds with their poses and labels."""

    dirs: list[Path]
    xy: np.ndarray
    yaw: np.ndarray
    condition: np.ndarray
    world: np.ndarray

    @classmethod
    def read(cls, dirs: list[Path]) -> "Synthetic":
        """Poses from each traversal's frames.csv; world and condition from its folder name."""
        xy, yaw, cond, world = [], [], [], []
        for d in dirs:
            frames = read_frames(d / "frames.csv", check_images=False)
            scene, label = d.name.rsplit("-", 1)
            xy += [(f.x, f.y) for f in frames]
            yaw += [f.yaw for f in frames]
            cond += [label] * len(frames)
            world += [scene] * len(frames)
        return cls(dirs, np.array(xy), np.array(yaw), np.array(cond), np.array(world))

    def pairs(self) -> tuple[np.ndarray, np.ndarray]:
        """Same-place cross-condition pairs and different-place pairs."""
        return same_place_pairs(self.xy, self.yaw, self.condition, self.world, NEAR_M, MAX_YAW_DEG, FAR_M)

    def embed(self, model) -> np.ndarray:
        """Descriptors of every frame (cached beside the traversals)."""
        return np.concatenate([embed_traversal(model, d, batch=4, progress=False) for d in self.dirs])


def corridor_descriptors(model, work: Path) -> tuple[np.ndarray, np.ndarray]:
    """Descriptors of the corridor's ref and query frames (cached per model id)."""
    cache = work / "corridor" / f"{model.id}.npz"
    if cache.is_file():
        with np.load(cache) as z:
            return z["ref"], z["query"]
    out = {}
    for part in ("ref", "query"):
        paths = sorted((CORRIDOR / part).glob("*.jpg"))
        out[part] = model.embed([load_rgb(p) for p in paths], batch=4)
    cache.parent.mkdir(parents=True, exist_ok=True)
    np.savez(cache, **out)
    return out["ref"], out["query"]


def recall_at_1(query: np.ndarray, ref: np.ndarray, tolerance: int) -> float:
    """Share of queries i whose most similar ref frame lies within ±tolerance of i."""
    best = np.argmax(query @ ref.T, axis=1)
    return float(np.mean(np.abs(best - np.arange(len(query))) <= tolerance))


def corridor_pairs(n: int, count: int = 200, seed: int = 0, gap: int = 10) -> np.ndarray:
    """(count, 2) (query, ref) index pairs: half same place (i, i), half |i − j| ≥ gap; fixed seed."""
    rng = np.random.default_rng(seed)
    same = rng.choice(n, count // 2, replace=False)
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    far = np.flatnonzero(np.abs(i - j).ravel() >= gap)
    pick = rng.choice(far, count - count // 2, replace=False)
    return np.vstack([np.stack([same, same], axis=1), np.stack([i.ravel()[pick], j.ravel()[pick]], axis=1)])


def mean_cos(d: np.ndarray, pairs: np.ndarray) -> float:
    """Mean cosine over index pairs of one descriptor array, as Σ d_i · (A d)_i with A the sparse
    pair matrix: a million pairs of 1280-D rows never become a (pairs, D) array."""
    adj = scipy.sparse.coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(d),) * 2).tocsr()
    return float(np.sum(d.astype(np.float64) * (adj @ d.astype(np.float64))) / len(pairs))


def synthetic_recall(syn: Synthetic, d: np.ndarray) -> float:
    """Held-out R@1: each dusk/night frame against the day frames of its world; right if the best one
    is the same place (within NEAR_M and MAX_YAW_DEG). Queries with no such day frame are skipped."""
    hits, total = 0, 0
    for w in np.unique(syn.world):
        db = np.flatnonzero((syn.world == w) & (syn.condition == "day"))
        qs = np.flatnonzero((syn.world == w) & (syn.condition != "day"))
        dist = np.linalg.norm(syn.xy[qs, None] - syn.xy[None, db], axis=2)
        turn = np.abs(np.angle(np.exp(1j * (syn.yaw[qs, None] - syn.yaw[None, db]))))
        ok = (dist <= NEAR_M) & (turn <= np.radians(MAX_YAW_DEG))
        has = ok.any(axis=1)
        best = np.argmax(d[qs] @ d[db].T, axis=1)
        hits += int(np.sum(ok[np.arange(len(qs)), best] & has))
        total += int(np.sum(has))
    return hits / max(total, 1)


def evaluate_model(name: str, work: Path, train: Synthetic, heldout: Synthetic, shrinkage: float) -> dict:
    """Every figure of one model under each whitening; descriptors per whitening for the agreement."""
    model = get_model(name)
    t0 = time.perf_counter()
    ref, query = corridor_descriptors(model, work)
    x_train, x_held = train.embed(model), heldout.embed(model)
    embed_s = time.perf_counter() - t0
    same, diff = train.pairs()
    h_same, h_diff = heldout.pairs()
    fits = {"raw": None,
            "pw-map": fit_whitening(ref, DIM, model.id),
            "pw-syn": fit_whitening(x_train, DIM, model.id),
            "lw-syn": fit_supervised_whitening(x_train, same, diff, DIM, model.id, shrinkage)}
    rows, corridor = {}, {}
    pairs = corridor_pairs(len(query))
    for kind, w in fits.items():
        tf = (lambda d: d) if w is None else w.apply
        r, q, tr, he = tf(ref), tf(query), tf(x_train), tf(x_held)
        s = np.sum(q[pairs[:, 0]] * r[pairs[:, 1]], axis=1)
        corridor[kind] = s
        rows[kind] = {"r1_1": recall_at_1(q, r, 1), "r1_2": recall_at_1(q, r, 2),
                      "corr_same": float(s[:100].mean()), "corr_diff": float(s[100:].mean()),
                      "train_same": mean_cos(tr, same), "train_diff": mean_cos(tr, diff),
                      "held_same": mean_cos(he, h_same), "held_diff": mean_cos(he, h_diff),
                      "held_r1": synthetic_recall(heldout, he),
                      "id": model.id if w is None else f"{model.id}+{w.tag}-{w.digest}"}
    return {"name": name, "rows": rows, "corridor_scores": corridor, "embed_s": embed_s,
            "pairs": (len(same), len(diff), len(h_same), len(h_diff))}


def images_per_second(names: list[str], rounds: int = 5) -> dict[str, float]:
    """Best of `rounds` interleaved measurements at 320×240, batch 4: other work on the machine
    slows single runs down unevenly, and the best run is the closest to the model's own cost."""
    models = {n: get_model(n) for n in names}
    best = dict.fromkeys(names, 0.0)
    for _ in range(rounds):
        for n, m in models.items():
            best[n] = max(best[n], vpr_bench.measure(m, 32, (240, 320), batches=(4,))[0])
    return best


def print_tables(results: list[dict]) -> dict:
    """The per-model table and the agreement matrices; returns the agreements for the JSON."""
    print(f"\n{'model':<18}{'whitening':<10}{'R@1±1':>7}{'R@1±2':>7}{'cor s/d':>13}{'train s/d':>13}"
          f"{'held s/d':>13}{'held R@1':>9}{'img/s':>7}")
    for res in results:
        for kind, r in res["rows"].items():
            print(f"{res['name']:<18}{kind:<10}{r['r1_1']:>7.2f}{r['r1_2']:>7.2f}"
                  f"{r['corr_same']:>7.2f}/{r['corr_diff']:<5.2f}{r['train_same']:>7.2f}/{r['train_diff']:<5.2f}"
                  f"{r['held_same']:>7.2f}/{r['held_diff']:<5.2f}{r['held_r1']:>9.2f}{res['img_s']:>7.1f}")
    names = [r["name"] for r in results]
    pair_labels = [(str(i), str(i)) for i in range(200)]
    agreements = {}
    for kind in WHITENINGS:
        a = agreement_from_scores(names, pair_labels, np.stack([r["corridor_scores"][kind] for r in results]))
        agreements[kind] = a.correlation.tolist()
        print(f"\nagreement on 200 corridor pairs, {kind} (Pearson; mean off-diagonal {a.mean_correlation:.2f})")
        print(" " * 18 + "".join(f"{n[:12]:>13}" for n in names))
        for n, row in zip(names, a.correlation):
            print(f"{n:<18}" + "".join(f"{v:>13.2f}" for v in row))
    return agreements


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--work", type=Path, default=ROOT / "out" / "vpr-quality")
    ap.add_argument("--models", default=",".join(MODELS))
    ap.add_argument("--shrinkage", type=float, default=0.1, help="of the supervised whitening's C_S")
    args = ap.parse_args()
    t0 = time.perf_counter()
    train = Synthetic.read(render_worlds(args.work / "train", TRAIN_OFFSET))
    heldout = Synthetic.read(render_worlds(args.work / "heldout", HELDOUT_OFFSET, (TOURS[0], TOURS[2])))
    print(f"rendered: {len(train.xy)} training frames, {len(heldout.xy)} held-out frames "
          f"({time.perf_counter() - t0:.0f} s incl. cache)")
    results = []
    for name in args.models.split(","):
        try:
            res = evaluate_model(name, args.work, train, heldout, args.shrinkage)
        except InputError as exc:
            print(f"{name}: not installed ({exc.what})")
            continue
        print(f"{name}: {res['embed_s']:.0f} s to embed (0 when cached); pairs same/diff train "
              f"{res['pairs'][0]}/{res['pairs'][1]}, held-out {res['pairs'][2]}/{res['pairs'][3]}")
        results.append(res)
    for res, rate in zip(results, images_per_second([r["name"] for r in results]).values()):
        res["img_s"] = rate
    agreements = print_tables(results)
    out = {"shrinkage": args.shrinkage, "agreement": agreements, "models": [
        {k: v for k, v in r.items() if k != "corridor_scores"} for r in results]}
    (args.work / "results.json").write_text(json.dumps(out, indent=1))
    print(f"\n{time.perf_counter() - t0:.0f} s in all; {args.work / 'results.json'}")


if __name__ == "__main__":
    main()
