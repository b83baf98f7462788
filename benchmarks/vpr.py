"""Images per second of each installed VPR model at batch 1, 4 and 16 on this machine, and for the
ONNX models the share of a bare onnxruntime session on the same graph and batch; then the shipped
typing and mapping models against EfficientNet-Lite0 in the same run, taking turns.

Run: .venv/bin/python benchmarks/vpr.py [--images 32] [--size 240x320] [--models a,b,…] [--rounds 5]

"Ours" is `model.embed` on RGB images: resize, normalise, run, pool (for a VLAD model: assign and
aggregate its patches), L2-normalise. "Bare" is an `onnxruntime.InferenceSession` of the same file
with default options, run on input tensors made beforehand (untimed), batch for batch: the ceiling of
the inference itself. A VLAD model is measured with a vocabulary fitted on the patches of random
images: its cost does not depend on where the centres lie.
"""

from __future__ import annotations

import argparse
import time

from topobench_sim.cli import one_blas_thread

one_blas_thread()  # as every topobench command runs (before numpy loads): the figures are what generate gets

import numpy as np  # noqa: E402

from topobench_sim.errors import InputError  # noqa: E402
from topobench_sim.vpr import DEFAULT_MAPPING_MODEL, DEFAULT_MODEL, available, get_model  # noqa: E402

BATCHES = (1, 4, 16)


def _images(images: int, size: tuple[int, int]) -> list[np.ndarray]:
    rng = np.random.default_rng(0)
    return [rng.integers(0, 256, (*size, 3), dtype=np.uint8) for _ in range(images)]


def best_seconds(fn, repeat: int = 3) -> float:
    """The fastest of `repeat` timed calls of `fn`, in seconds (the benchmarks' one timing rule)."""
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def ready_model(name: str):
    """A model that can embed: a VLAD (patch) model with a vocabulary fitted on random images' patches,
    any other as the registry gives it."""
    from topobench_sim.vpr.vlad import PatchModel, VladModel, fit_vocabulary

    model = get_model(name)
    if isinstance(model, PatchModel):
        patches = model.patches(_images(16, (240, 320)))
        model = VladModel(model, fit_vocabulary(patches.reshape(-1, model.dim), model.vocabulary_k, model.id))
    return model


def graph_of(model):
    """The OnnxModel whose session does the inference (a VLAD model's patch graph), or None."""
    base = getattr(model, "base", model)
    base = getattr(base, "onnx", base)
    return base if hasattr(base, "session") else None


def measure(model, images: int = 32, size: tuple[int, int] = (240, 320), batches=BATCHES) -> list[float]:
    """Images per second of `model.embed` at each batch size, on random images of `size` (H, W)."""
    imgs = _images(images, size)
    model.embed(imgs[:2], batch=2)  # warm-up: session creation, first allocation
    return [len(imgs) / best_seconds(lambda b=b: model.embed(imgs, batch=b)) for b in batches]


def measure_bare(model, images: int = 32, size: tuple[int, int] = (240, 320), batches=BATCHES) -> list[float]:
    """Images per second of a bare onnxruntime session on `model`'s graph, inputs prepared beforehand."""
    import onnxruntime as ort

    model = graph_of(model)
    session = ort.InferenceSession(str(model.path), providers=ort.get_available_providers())
    imgs = _images(images, size)
    name, out = model.sidecar.input, model.sidecar.output
    session.run([out], {name: model.preprocess(imgs[:2])})
    rates = []
    for b in batches:
        feeds = [model.preprocess(imgs[a:a + b]) for a in range(0, len(imgs), b)]
        rates.append(len(imgs) / best_seconds(lambda f=feeds: [session.run([out], {name: x}) for x in f]))
    return rates


def measure_share(model, images: int = 32, size: tuple[int, int] = (240, 320), batch: int = 4,
                  rounds: int = 5) -> tuple[float, float]:
    """(ours, bare) images per second at one batch size, the two taking turns `rounds` times and each
    keeping its best round, so that load from other jobs on the machine weighs on both alike."""
    import onnxruntime as ort

    graph = graph_of(model)
    session = ort.InferenceSession(str(graph.path), providers=ort.get_available_providers())
    imgs = _images(images, size)
    name, out = graph.sidecar.input, graph.sidecar.output
    feeds = [graph.preprocess(imgs[a:a + batch]) for a in range(0, len(imgs), batch)]
    model.embed(imgs[:batch], batch=batch)  # warm-up of both at this batch size
    session.run([out], {name: feeds[0]})
    ours = bare = float("inf")
    for _ in range(rounds):
        ours = min(ours, best_seconds(lambda: model.embed(imgs, batch=batch), 1))
        bare = min(bare, best_seconds(lambda: [session.run([out], {name: x}) for x in feeds], 1))
    return len(imgs) / ours, len(imgs) / bare


def shipped_against_lite0(images: int = 32, size: tuple[int, int] = (240, 320), batch: int = 4,
                          rounds: int = 5) -> dict[str, float]:
    """Images per second of the shipped typing and mapping models and of EfficientNet-Lite0 at one batch
    size, taking turns `rounds` times, each keeping its best round (load from other jobs weighs on all alike)."""
    names = list(dict.fromkeys((DEFAULT_MODEL, DEFAULT_MAPPING_MODEL, "effnet-lite0-gem")))
    models = {n: ready_model(n) for n in names}
    imgs = _images(images, size)
    for m in models.values():
        m.embed(imgs[:batch], batch=batch)
    best = dict.fromkeys(names, float("inf"))
    for _ in range(rounds):
        for n, m in models.items():
            best[n] = min(best[n], best_seconds(lambda m=m: m.embed(imgs, batch=batch), 1))
    return {n: images / t for n, t in best.items()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--images", type=int, default=32)
    ap.add_argument("--size", default="240x320", help="HxW of the input images")
    ap.add_argument("--models", default=None, help="comma-separated model names (default: every installed one)")
    ap.add_argument("--rounds", type=int, default=5, help="turns of the shipped models against Lite0")
    args = ap.parse_args()
    h, w = map(int, args.size.split("x"))
    print(f"{args.images} images of {h}×{w}; images/s, best of 3 (ours / bare onnxruntime = share)")
    print(f"{'model':<20}" + "".join(f"{f'batch {b}':>24}" for b in BATCHES))
    for name in (args.models.split(",") if args.models else available()):
        try:
            model = ready_model(name)
        except InputError as exc:
            print(f"{name:<20}  not installed ({exc.what})")
            continue
        ours = measure(model, args.images, (h, w))
        if graph_of(model) is not None:
            bare = measure_bare(model, args.images, (h, w))
            cells = "".join(f"{f'{o:.1f} / {b:.1f} = {o / b:.2f}':>24}" for o, b in zip(ours, bare))
        else:
            cells = "".join(f"{f'{o:.1f}':>24}" for o in ours)
        print(f"{name:<20}{cells}", flush=True)
    for batch in (4, 8):
        rates = shipped_against_lite0(args.images, (h, w), batch, args.rounds)
        lite0 = rates["effnet-lite0-gem"]
        print(f"\nbatch {batch}, best of {args.rounds} turns: " + ", ".join(
            f"{n} {r:.1f} img/s ({r / lite0:.2f} of Lite0)" for n, r in rates.items()), flush=True)


if __name__ == "__main__":
    main()
