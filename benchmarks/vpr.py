"""Images per second of each installed VPR model at batch 1, 4 and 16 on this machine.

Run: .venv/bin/python benchmarks/vpr.py [--images 32] [--size 240x320]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from topobench_sim.errors import InputError
from topobench_sim.vpr import available, get_model


def measure(model, images: int = 32, size: tuple[int, int] = (240, 320), batches=(1, 4, 16)) -> list[float]:
    """Images per second of `model` at each batch size, on random images of `size` (H, W)."""
    rng = np.random.default_rng(0)
    imgs = [rng.integers(0, 256, (*size, 3), dtype=np.uint8) for _ in range(images)]
    model.embed(imgs[:2], batch=2)  # warm-up: session creation, first allocation
    rates = []
    for batch in batches:
        t0 = time.perf_counter()
        model.embed(imgs, batch=batch)
        rates.append(len(imgs) / (time.perf_counter() - t0))
    return rates


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--images", type=int, default=32)
    ap.add_argument("--size", default="240x320", help="HxW of the input images")
    args = ap.parse_args()
    h, w = map(int, args.size.split("x"))
    print(f"{args.images} images of {h}×{w}")
    print(f"{'model':<20}{'batch 1 img/s':>15}{'batch 4 img/s':>15}{'batch 16 img/s':>16}")
    for name in available():
        try:
            model = get_model(name)
        except InputError as exc:
            print(f"{name:<20}  not installed ({exc.what})")
            continue
        rates = measure(model, args.images, (h, w))
        print(f"{name:<20}{rates[0]:>15.1f}{rates[1]:>15.1f}{rates[2]:>16.1f}")


if __name__ == "__main__":
    main()
