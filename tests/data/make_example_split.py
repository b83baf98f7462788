"""Make the small example split shipped in tests/data/example-split (run: python tests/data/make_example_split.py).

A numerical stand-in for a rendered world, small enough to commit: a 60 m corridor mapped
at 1 m spacing, whose keyframes 40–49 are near-copies (twins) of keyframes 10–19. A
revisit traversal under changed lighting repeats the corridor; a side-branch traversal 20 m
away passes new places, some of which copy map places (the A.O. material). Descriptors are
unit vectors (one per place, plus condition noise); windows are judged by the window kernel
(`judge_window`, DESIGN §3); validation windows lie in the far part of each traversal, more than
the halo from every test window; each case's difficulty factors are measured as `topobench mine`
measures them; the shipped predictions come from a greedy matcher (the GM
rule) over 101 thresholds. Every byte is a function of SEED.
"""

from __future__ import annotations

import argparse
import csv
import io
import shutil
from pathlib import Path

import cv2
import numpy as np

from topobench_sim.ambiguity.window import Poses, judge_window
from topobench_sim.io.descriptors import image_sha256, write_descriptors
from topobench_sim.io.split import write_split_files
from topobench_sim.io.split_view import factor_sources
from topobench_sim.io.traversal import write_traversal
from topobench_sim.mine import with_factors
from topobench_sim.records import Case, Frame, Intrinsics, SeqRef, Split, SplitParams, Traversal, TraversalMeta
from topobench_sim.scoring.outcomes import outcomes_from_predictions

SEED = 7
DIM = 32
MODEL = "example-synthetic"
L = 10


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _write_traversal(root: Path, name: str, xy: np.ndarray, desc: np.ndarray, condition: str) -> None:
    folder = root / "traversals" / name
    (folder / "images").mkdir(parents=True)
    frames = []
    s = 0.0
    for i, (x, y) in enumerate(xy):
        if i:
            s += float(np.hypot(*(xy[i] - xy[i - 1])))
        # A 32×24 swatch whose colours are read off the descriptor: enough to look at, not to match.
        colours = ((desc[i, :12].reshape(4, 3) * 0.5 + 0.5).clip(0, 1) * 255).astype(np.uint8)
        img = np.repeat(np.repeat(colours[None, :, :], 24, axis=0), 8, axis=1)
        rel = f"images/{i:06d}.png"
        cv2.imwrite(str(folder / rel), img)
        frames.append(Frame(index=i, t=float(i), image=rel, x=float(x), y=float(y), z=1.2, yaw=0.0, s=round(s, 9)))
    meta = TraversalMeta(env="corridor-example", condition=condition,
                         intrinsics=Intrinsics(32, 24, 16.0, 16.0, 16.0, 12.0),
                         source="tests/data/make_example_split.py", licence="CC0-1.0")
    write_traversal(Traversal(name, meta, tuple(frames)), folder)
    hashes = [image_sha256(folder / f.image) for f in frames]
    write_descriptors(root, MODEL, name, desc, hashes)


def greedy_predictions(sim: np.ndarray, taus: np.ndarray) -> np.ndarray:
    """The GM rule over all thresholds: per test keyframe the best map keyframe (ties: lowest index)
    is accepted when its similarity is strictly above τ, else the previous localization is kept."""
    best = np.argmax(sim, axis=1)
    score = sim[np.arange(len(best)), best]
    pred = np.full(len(taus), -1)
    for b, s in zip(best, score):
        pred = np.where(s > taus, b, pred)
    return pred


def build(out: Path) -> None:
    rng = np.random.default_rng(SEED)
    n_map = 60
    places = _unit(rng.normal(size=(n_map, DIM)))
    places[40:50] = _unit(places[10:20] + 0.25 * rng.normal(size=(10, DIM)) / np.sqrt(DIM))
    map_xy = np.stack([np.arange(n_map, dtype=float), np.zeros(n_map)], axis=1)
    map_desc = _unit(places + 0.15 * rng.normal(size=places.shape) / np.sqrt(DIM))
    rev_desc = _unit(places + 0.55 * rng.normal(size=places.shape) / np.sqrt(DIM))
    # Side branch: 48 new places 20 m off the corridor; 20–29 copy map places 25–34, 40–47 map places 50–57.
    n_side = 48
    side_places = _unit(rng.normal(size=(n_side, DIM)))
    side_places[20:30] = _unit(places[25:35] + 0.35 * rng.normal(size=(10, DIM)) / np.sqrt(DIM))
    side_places[40:48] = _unit(places[50:58] + 0.35 * rng.normal(size=(8, DIM)) / np.sqrt(DIM))
    side_xy = np.stack([np.arange(n_side, dtype=float) + 15.0, np.full(n_side, 20.0)], axis=1)
    side_desc = _unit(side_places + 0.55 * rng.normal(size=side_places.shape) / np.sqrt(DIM))

    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    _write_traversal(out, "corridor-map", map_xy, map_desc, "day")
    _write_traversal(out, "corridor-revisit", map_xy, rev_desc, "dusk")
    _write_traversal(out, "corridor-side", side_xy, side_desc, "dusk")

    params = SplitParams(name="example-split", model=MODEL, seed=SEED)
    p = params.measure
    taus = np.linspace(0.0, 1.0, 101)
    # (test traversal, last test row, variant, role): validation windows more than the halo from test ones.
    specs = [("corridor-revisit", end, v, "test") for end in (14, 17, 19, 23, 26, 29, 33) for v in ("loop", "kidnapped")]
    specs += [("corridor-revisit", end, v, "val") for end in (47, 55) for v in ("loop", "kidnapped")]
    specs += [("corridor-side", end, v, "test") for end in (24, 27, 29, 12) for v in ("loop", "kidnapped")]
    specs += [("corridor-side", end, v, "val") for end in (47,) for v in ("loop", "kidnapped")]

    desc = {"corridor-map": map_desc, "corridor-revisit": rev_desc, "corridor-side": side_desc}
    xy = {"corridor-map": map_xy, "corridor-revisit": map_xy, "corridor-side": side_xy}
    drafts = []
    for test_trav, end, variant, role in specs:
        test_rows = list(range(end - p.L + 1, end + 1))
        inter_rows = list(range(max(0, test_rows[0] - 4), test_rows[0])) if variant == "loop" else []
        map_rows = list(range(n_map))
        prior_xy = np.concatenate([map_xy[map_rows], xy[test_trav][inter_rows]])
        prior_desc = np.concatenate([map_desc[map_rows], desc[test_trav][inter_rows]])
        # Route distance on this straight corridor and its parallel branch is the Euclidean distance.
        route = np.linalg.norm(prior_xy[:, None] - prior_xy[None], axis=2)
        sim = desc[test_trav][test_rows] @ prior_desc.T
        v = judge_window(sim, Poses(xy[test_trav][test_rows], np.zeros(len(test_rows))),
                         Poses(prior_xy, np.zeros(len(prior_xy))), n_map, p, route=route)
        if v.type is None:
            continue
        pred = greedy_predictions(sim, taus)
        cid = f"{test_trav.split('-')[1]}-{end:02d}-{variant}"
        drafts.append((cid, v, variant, role, map_rows, inter_rows, test_trav, test_rows, pred))

    cases = []
    rows = []
    for cid, v, variant, role, map_rows, inter_rows, test_trav, test_rows, pred in drafts:
        m = v.measure
        cases.append(Case(id=cid, env="corridor-example", type=m.type, variant=variant, role=role,
                          map=SeqRef("corridor-map", tuple(map_rows)),
                          intermediate=SeqRef(test_trav, tuple(inter_rows)),
                          test=SeqRef(test_trav, tuple(test_rows)), gt=v.gt,
                          route_to_gt=tuple(round(float(r), 9) for r in v.route_to_gt),
                          s_plus=m.s_plus, s_minus=m.s_minus, ratio=m.ratio, distractor=m.distractor))  # stored precision
        rows += [(cid, f"{t:.2f}", int(pr)) for t, pr in zip(taus, pred)]
    # The difficulty factors as mining measures them (routes |Δs| along a traversal: |Δx| here), and verify.
    cases = list(with_factors(cases, factor_sources(out, sorted(desc), MODEL), p))
    write_split_files(Split(params, tuple(cases), {"generator": "tests/data/make_example_split.py", "seed": SEED}), out)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["case_id", "tau", "prediction"])
    w.writerows(rows)
    (out / "predictions.csv").write_text(buf.getvalue(), encoding="utf-8")
    # The same decisions as outcomes (what a mapper that scores itself would hand in).
    pred = np.array([[p for _, _, p in rows[i * len(taus):(i + 1) * len(taus)]] for i in range(len(cases))])
    outcomes = outcomes_from_predictions(cases, taus, pred, params.d)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["case_id", "type", "success", "role", "tau"])
    for i, case in enumerate(cases):
        w.writerows((case.id, case.type, int(ok), case.role, f"{t:.2f}") for t, ok in zip(taus, outcomes.success[i]))
    (out / "outcomes.csv").write_text(buf.getvalue(), encoding="utf-8")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "example-split")
    build(parser.parse_args().out)


if __name__ == "__main__":
    main()
