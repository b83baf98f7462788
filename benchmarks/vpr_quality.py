"""Which VPR model should type splits and which should map? Recall on a real corridor pair,
cross-model agreement, the score scale on rendered worlds and on the real corridor, and cost, for
each model and each way of fitting it: the ImageNet models raw, PCA-whitened on the corridor's map
traversal, and PCA- or supervised-whitened on rendered training worlds; the AnyLoc VLAD models
(DINOv2-S value facets of one block, k centres) with the vocabulary fitted on the evaluated domain's
map traversal (the corridor's ref; the held-out worlds' day tours) and fitted on rendered training
worlds (what the generator does), the latter applied to the real corridor too.

Run: .venv/bin/python benchmarks/vpr_quality.py [--work out/vpr-quality] [--models a,b,…]
     [--blocks 5,6,7,8,9] [--ks 16,32,64] [--sizes 168x224,224x224] [--seeds 0,1,2]
The shipped choice (docs/vpr.md): --blocks 6,7 --ks 16,32 --sizes 126x168,140x182 --seeds 0.
Renders and the EfficientNet descriptors are cached in --work; the DINOv2 value facets of every asked
block are computed in one pass per input size (one graph with one output per block).
The training worlds are the scenes in SCENES at seed + 10007 (as generation uses), toured by day,
at dusk and at night; a second set at seed + 20014 (day and night) is held out: nothing but the
"map" vocabularies (fitted on its day tours) is fitted on it.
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
from topobench_sim.routes.plan import nearest_first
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


# The scenes rendered: those shipped when the grid of docs/vpr.md was measured (a scene shipped since,
# such as office-storeys, would change every rendered figure; add it here and measure again).
SCENES = ("apartment", "corridor-long", "corridor-rooms", "office-cubicles", "tiny-corridor")


def render_worlds(work: Path, offset: int, tours: tuple[Tour, ...] = TOURS, camera: dict | None = None,
                  folder: str = "traversals") -> list[Path]:
    """Render each of SCENES at seed + offset under each tour's condition, unless already on disk,
    into work/folder; the traversal folders. `camera`: fields of each scene's camera to replace
    (e.g. width, height, lens), the rest kept."""
    dirs = []
    for path in (ROOT / "scenes" / f"{name}.yaml" for name in SCENES):
        scene = load_recipe(path)
        if camera:
            scene = replace(scene, camera=replace(scene.camera, **camera))
        world = None
        for t in tours:
            out = work / folder / f"{scene.name}-{t.label}"
            dirs.append(out)
            if (out / "frames.csv").is_file():
                continue
            if world is None:
                world = build_world(replace(scene, seed=scene.seed + offset))
                oracle = GeodesicOracle(world.free)
                ids = [r.id for r in world.plan.regions]
            route = plan_route(world, oracle, RouteSpec(tuple(nearest_first(world, ids, ids[-1 if t.reverse else 0])),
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
            "pairs": (len(same), len(diff), len(h_same), len(h_diff)),
            "short_map": short_map_dims(ref, query, heldout, x_held, model.id)}


SHORT_MAP_DIMS = (4, 8, 12, 16, 24, 32, 48, 64)


def short_map_dims(ref: np.ndarray, query: np.ndarray, heldout: Synthetic, x_held: np.ndarray, model_id: str) -> dict:
    """PCA whitening fitted on a map of 111 frames, to each dimension of SHORT_MAP_DIMS: on the real
    corridor (fitted on its ref traversal) and on the held-out worlds (fitted on 111 of their day frames,
    evenly spread): recall and the same / unrelated scores. Which dimension suits 111 frames?"""
    from topobench_sim.vpr.split_models import spread

    pairs = corridor_pairs(len(query))
    h_same, h_diff = heldout.pairs()
    day = np.flatnonzero(heldout.condition == "day")
    fit_on = x_held[day[spread(len(day), len(ref))]]
    out = {}
    for dim in SHORT_MAP_DIMS:
        w, wh = fit_whitening(ref, dim, model_id), fit_whitening(fit_on, dim, model_id)
        r, q, he = w.apply(ref), w.apply(query), wh.apply(x_held)
        sc = np.sum(q[pairs[:, 0]] * r[pairs[:, 1]], axis=1)
        out[dim] = {"r1_1": recall_at_1(q, r, 1), "corr_same": float(sc[:100].mean()), "corr_diff": float(sc[100:].mean()),
                    "held_r1": synthetic_recall(heldout, he), "held_same": mean_cos(he, h_same),
                    "held_diff": mean_cos(he, h_diff)}
    return out


# --- AnyLoc: VLAD over DINOv2-S value facets ------------------------------------------------------

def facet_pass(work: Path, blocks: list[int], size: tuple[int, int], images: dict[str, list[Path]]) -> dict:
    """Value facets (float16, patch tokens only) of every block in `blocks` for every image list, from one
    graph with one output per block; cached in `work` per (size, image list)."""
    import onnxruntime as ort

    from topobench_sim.vpr.dinov2 import INPUT, cut_graph, source_graph, value_facet
    from topobench_sim.vpr.images import load_rgb
    from topobench_sim.vpr.onnx_model import OnnxModel, Sidecar

    h, w = size
    tag = f"{h}x{w}"
    out: dict = {}
    todo = {name: paths for name, paths in images.items()
            if not all((work / "facets" / f"{name}-{tag}-b{b}.npy").is_file() for b in blocks)}
    if todo:
        graph = work / "facets" / f"value-{'-'.join(map(str, blocks))}-{tag}.onnx"
        if not graph.is_file():
            cut_graph(source_graph(), graph, [value_facet(b) for b in blocks], size)
        session = ort.InferenceSession(str(graph), providers=["CPUExecutionProvider"])
        prep = OnnxModel.__new__(OnnxModel)  # only its preprocessing: resize, scale, normalise
        prep.sidecar = Sidecar("facets", INPUT, value_facet(blocks[0]), "NCHW", size, "bicubic", 255.0,
                               (0.485, 0.456, 0.406), (0.229, 0.224, 0.225), "none", 3.0, 1, "MIT", "")
        for name, paths in todo.items():
            t0 = time.perf_counter()
            arrays = {b: np.zeros((len(paths), (h // 14) * (w // 14), 384), np.float16) for b in blocks}
            for a in range(0, len(paths), 8):
                x = prep.preprocess([load_rgb(q) for q in paths[a:a + 8]])
                for b, o in zip(blocks, session.run([value_facet(b) for b in blocks], {INPUT: x})):
                    arrays[b][a:a + 8] = o[:, 1:, :]
            for b in blocks:
                np.save(work / "facets" / f"{name}-{tag}-b{b}.npy", arrays[b])
            print(f"facets {name} {tag}: {len(paths)} images, {time.perf_counter() - t0:.0f} s", flush=True)
    for name in images:
        out[name] = {b: np.load(work / "facets" / f"{name}-{tag}-b{b}.npy", mmap_mode="r") for b in blocks}
    return out


def _vlad_all(facets: np.ndarray, vocab) -> np.ndarray:
    from topobench_sim.vpr.vlad import vlad

    return np.concatenate([vlad(np.asarray(facets[a:a + 64], np.float32), vocab) for a in range(0, len(facets), 64)])


def _vocab(facets: np.ndarray, k: int, seed: int):
    from topobench_sim.vpr.vlad import fit_vocabulary

    return fit_vocabulary(np.asarray(facets, np.float32).reshape(-1, facets.shape[2]), k, seed=seed)


def evaluate_vlad(facets: dict, block: int, size: str, k: int, seed: int, heldout: Synthetic) -> dict:
    """Every figure of one VLAD configuration and vocabulary seed: vocabulary fitted on the evaluated
    domain's map traversal (`map`), and on the rendered training worlds (`syn`, applied to both)."""
    f = {name: part[block] for name, part in facets.items()}
    pairs = corridor_pairs(111)
    h_same, h_diff = heldout.pairs()
    vocab = {"map": (_vocab(f["corridor-ref"], k, seed), _vocab(f["heldout-day"], k, seed)),
             "syn": (_vocab(f["train-day"], k, seed),) * 2}
    rows, corridor = {}, {}
    for kind, (v_real, v_syn) in vocab.items():
        r, q, he = _vlad_all(f["corridor-ref"], v_real), _vlad_all(f["corridor-query"], v_real), _vlad_all(f["heldout"], v_syn)
        sc = np.sum(q[pairs[:, 0]] * r[pairs[:, 1]], axis=1)
        corridor[kind] = sc
        rows[kind] = {"r1_1": recall_at_1(q, r, 1), "r1_2": recall_at_1(q, r, 2), "corr_same": float(sc[:100].mean()),
                      "corr_diff": float(sc[100:].mean()), "held_same": mean_cos(he, h_same),
                      "held_diff": mean_cos(he, h_diff), "held_r1": synthetic_recall(heldout, he),
                      "recognised": recognised_share(q, r, 0.35)}
    return {"name": f"vlad b{block} {size} k{k}", "block": block, "size": size, "k": k, "seed": seed,
            "rows": rows, "corridor_scores": corridor}


def recognised_share(query: np.ndarray, ref: np.ndarray, t2: float) -> float:
    """Share of corridor queries i whose best ref frame within ±1 (1 m: the ground-truth radius of the
    mined corridor) scores at least t2: revisits the window kernel would call recognisable."""
    sim = query @ ref.T
    idx = np.arange(len(query))
    best = np.max(np.stack([sim[idx, np.clip(idx + d, 0, len(ref) - 1)] for d in (-1, 0, 1)]), axis=0)
    return float(np.mean(best >= t2))


def vlad_grid(work: Path, train: Synthetic, heldout: Synthetic, blocks: list[int], sizes: list[str], ks: list[int],
              seeds: list[int]) -> list[dict]:
    """The VLAD configurations, averaged over vocabulary seeds (k-means++ draws): one result per (block, size, k)."""
    from topobench_sim.vpr.split_models import VOCABULARY_FRAMES, spread

    day = [d for d in train.dirs if d.name.endswith("-day")]
    train_day = [q for d in day for q in _paths(d)]
    held_day = [q for d in heldout.dirs if d.name.endswith("-day") for q in _paths(d)]
    images = {"corridor-ref": sorted((CORRIDOR / "ref").glob("*.jpg")),
              "corridor-query": sorted((CORRIDOR / "query").glob("*.jpg")),
              "train-day": [train_day[i] for i in spread(len(train_day), VOCABULARY_FRAMES)],
              "heldout-day": [held_day[i] for i in spread(len(held_day), VOCABULARY_FRAMES)],
              "heldout": [q for d in heldout.dirs for q in _paths(d)]}
    (work / "facets").mkdir(parents=True, exist_ok=True)
    results = []
    for size in sizes:
        h, w = map(int, size.split("x"))
        facets = facet_pass(work, blocks, (h, w), images)
        for b in blocks:
            for k in ks:
                runs = [evaluate_vlad(facets, b, size, k, seed, heldout) for seed in seeds]
                res = runs[0]
                for kind in res["rows"]:
                    res["rows"][kind] = {m: float(np.mean([r["rows"][kind][m] for r in runs])) for m in res["rows"][kind]}
                    res["rows"][kind]["r1_1_sd"] = float(np.std([r["rows"][kind]["r1_1"] for r in runs]))
                    res["rows"][kind]["held_r1_sd"] = float(np.std([r["rows"][kind]["held_r1"] for r in runs]))
                results.append(res)
                _print_vlad(res)
    return results


def _paths(d: Path) -> list[Path]:
    return [d / f.image for f in read_frames(d / "frames.csv", check_images=False)]


def _print_vlad(res: dict) -> None:
    for kind, r in res["rows"].items():
        print(f"{res['name']:<22}{kind:<5} corridor R@1 ±1 {r['r1_1']:.2f} (sd {r['r1_1_sd']:.2f}) ±2 {r['r1_2']:.2f} "
              f"same/diff {r['corr_same']:.2f}/{r['corr_diff']:.2f} recognised@0.35 {r['recognised']:.2f} | held-out "
              f"R@1 {r['held_r1']:.2f} (sd {r['held_r1_sd']:.2f}) same/diff {r['held_same']:.2f}/{r['held_diff']:.2f}",
              flush=True)


def images_per_second(names: list[str], rounds: int = 5) -> dict[str, float]:
    """Best of `rounds` interleaved measurements at 320×240, batch 4: other work on the machine
    slows single runs down unevenly, and the best run is the closest to the model's own cost."""
    models = {n: vpr_bench.ready_model(n) for n in names}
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


def print_vlad_agreement(effnets: list[dict], vlads: list[dict], typing: str | None) -> dict:
    """Pearson agreement on the 200 corridor pairs of each VLAD configuration (vocabulary on the map) with
    the EfficientNets (raw) and with the typing candidate."""
    cols = [(f"{r['name']} raw", r["corridor_scores"]["raw"]) for r in effnets]
    typ = next((v for v in vlads if v["name"] == typing), None)
    if typ is not None:
        cols.append((typing, typ["corridor_scores"]["map"]))
    out = {}
    print(f"\nagreement on 200 corridor pairs (Pearson), VLAD with the vocabulary fitted on the map")
    print(" " * 26 + "".join(f"{c[:14]:>16}" for c, _ in cols))
    for v in vlads:
        row = [float(np.corrcoef(v["corridor_scores"]["map"], sc)[0, 1]) for _, sc in cols]
        out[v["name"]] = dict(zip([c for c, _ in cols], row))
        print(f"{v['name']:<26}" + "".join(f"{x:>16.2f}" for x in row))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--work", type=Path, default=ROOT / "out" / "vpr-quality")
    ap.add_argument("--models", default="effnet-lite0-gem,effnet-lite1-gem", help="models measured with whitenings")
    ap.add_argument("--shrinkage", type=float, default=0.1, help="of the supervised whitening's C_S")
    ap.add_argument("--blocks", default="5,6,7,8,9", help="DINOv2-S blocks whose value facets VLAD aggregates")
    ap.add_argument("--ks", default="16,32,64", help="vocabulary sizes")
    ap.add_argument("--sizes", default="168x224", help="input sizes HxW (multiples of 14)")
    ap.add_argument("--seeds", default="0,1,2", help="k-means++ seeds each VLAD figure is averaged over")
    ap.add_argument("--typing", default="vlad b6 140x182 k16", help="the VLAD row the agreement is taken against "
                    "(the shipped typing model's)")
    ap.add_argument("--cost", default="effnet-lite0-gem,dinov2s-b6-vlad,dinov2s-b7-vlad", help="registered models whose cost is measured")
    args = ap.parse_args()
    t0 = time.perf_counter()
    train = Synthetic.read(render_worlds(args.work / "train", TRAIN_OFFSET))
    heldout = Synthetic.read(render_worlds(args.work / "heldout", HELDOUT_OFFSET, (TOURS[0], TOURS[2])))
    print(f"rendered: {len(train.xy)} training frames, {len(heldout.xy)} held-out frames "
          f"({time.perf_counter() - t0:.0f} s incl. cache)")
    results = []
    for name in [n for n in args.models.split(",") if n]:
        try:
            res = evaluate_model(name, args.work, train, heldout, args.shrinkage)
        except InputError as exc:
            print(f"{name}: not installed ({exc.what})")
            continue
        print(f"{name}: {res['embed_s']:.0f} s to embed (0 when cached); pairs same/diff train "
              f"{res['pairs'][0]}/{res['pairs'][1]}, held-out {res['pairs'][2]}/{res['pairs'][3]}")
        results.append(res)
    vlads = vlad_grid(args.work, train, heldout, [int(b) for b in args.blocks.split(",")], args.sizes.split(","),
                      [int(k) for k in args.ks.split(",")], [int(x) for x in args.seeds.split(",")])
    cost = images_per_second([n for n in args.cost.split(",") if n])
    for res in results:
        res["img_s"] = cost.get(res["name"], float("nan"))
    print("\ncost at 320×240, batch 4, best of 5 interleaved rounds: "
          + ", ".join(f"{n} {r:.1f} img/s" for n, r in cost.items()))
    agreements = print_tables(results) if results else {}
    for res in results:
        print(f"\n{res['name']}: PCA whitening fitted on a map of 111 frames (corridor ref; held-out day frames)")
        for dim, r in res["short_map"].items():
            print(f"  dim {dim:>3}: corridor R@1 ±1 {r['r1_1']:.2f} same/diff {r['corr_same']:.2f}/{r['corr_diff']:.2f} | "
                  f"held-out R@1 {r['held_r1']:.2f} same/diff {r['held_same']:.2f}/{r['held_diff']:.2f}")
    vlad_agreement = print_vlad_agreement(results, vlads, args.typing)
    out = {"shrinkage": args.shrinkage, "agreement": agreements, "vlad_agreement": vlad_agreement, "cost": cost,
           "models": [{k: v for k, v in r.items() if k != "corridor_scores"} for r in results],
           "vlad": [{k: v for k, v in r.items() if k != "corridor_scores"} for r in vlads]}
    (args.work / "results.json").write_text(json.dumps(out, indent=1))
    print(f"\n{time.perf_counter() - t0:.0f} s in all; {args.work / 'results.json'}")


if __name__ == "__main__":
    main()
