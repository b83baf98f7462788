"""Images per second of each installed VPR model at batch 1, 4 and 16 on this machine, and for the
ONNX models the share of a bare onnxruntime session on the same graph and batch.

Run: .venv/bin/python benchmarks/vpr.py [--images 32] [--size 240x320]

"Ours" is `model.embed` on RGB images: resize, normalise, run, pool, L2-normalise. "Bare" is an
`onnxruntime.InferenceSession` of the same file with default options, run on input tensors made
beforehand (untimed), batch for batch: the ceiling of the inference itself.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from topobench_sim.errors import InputError
from topobench_sim.vpr import available, get_model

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


def measure(model, images: int = 32, size: tuple[int, int] = (240, 320), batches=BATCHES) -> list[float]:
    """Images per second of `model.embed` at each batch size, on random images of `size` (H, W)."""
    imgs = _images(images, size)
    model.embed(imgs[:2], batch=2)  # warm-up: session creation, first allocation
    return [len(imgs) / best_seconds(lambda b=b: model.embed(imgs, batch=b)) for b in batches]


def measure_bare(model, images: int = 32, size: tuple[int, int] = (240, 320), batches=BATCHES) -> list[float]:
    """Images per second of a bare onnxruntime session on `model`'s graph, inputs prepared beforehand."""
    import onnxruntime as ort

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

    session = ort.InferenceSession(str(model.path), providers=ort.get_available_providers())
    imgs = _images(images, size)
    name, out = model.sidecar.input, model.sidecar.output
    feeds = [model.preprocess(imgs[a:a + batch]) for a in range(0, len(imgs), batch)]
    model.embed(imgs[:batch], batch=batch)  # warm-up of both at this batch size
    session.run([out], {name: feeds[0]})
    ours = bare = float("inf")
    for _ in range(rounds):
        ours = min(ours, best_seconds(lambda: model.embed(imgs, batch=batch), 1))
        bare = min(bare, best_seconds(lambda: [session.run([out], {name: x}) for x in feeds], 1))
    return len(imgs) / ours, len(imgs) / bare


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--images", type=int, default=32)
    ap.add_argument("--size", default="240x320", help="HxW of the input images")
    args = ap.parse_args()
    h, w = map(int, args.size.split("x"))
    print(f"{args.images} images of {h}×{w}; images/s, best of 3 (ours / bare onnxruntime = share)")
    print(f"{'model':<20}" + "".join(f"{f'batch {b}':>24}" for b in BATCHES))
    for name in available():
        try:
            model = get_model(name)
        except InputError as exc:
            print(f"{name:<20}  not installed ({exc.what})")
            continue
        ours = measure(model, args.images, (h, w))
        if hasattr(model, "session"):
            bare = measure_bare(model, args.images, (h, w))
            cells = "".join(f"{f'{o:.1f} / {b:.1f} = {o / b:.2f}':>24}" for o, b in zip(ours, bare))
        else:
            cells = "".join(f"{f'{o:.1f}':>24}" for o in ours)
        print(f"{name:<20}{cells}", flush=True)


if __name__ == "__main__":
    main()
