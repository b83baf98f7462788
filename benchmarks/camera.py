"""Milliseconds per frame of the camera model at 320×240 (and 640×480): composing each lens's views
into the output frame (cv2.remap), and the sensor pipeline with each effect alone and all of them —
to be read against rendering, about 25–40 ms a 320×240 frame on this machine.

Run: .venv/bin/python benchmarks/camera.py [--frames 40]

Each figure is the best of three rounds of `--frames` frames (benchmarks/vpr.py's timing rule), on a
real corridor frame resized to the size, the robot moving 0.5 m and turning 0.2 rad per frame.
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

import cv2
import numpy as np

from topobench_sim.render.camera import CameraEffects, CameraPipeline
from topobench_sim.render.lens import Lens, compose, views

from vpr import best_seconds

FRAME = Path(__file__).resolve().parents[1] / "tests" / "data" / "corridor" / "ref" / "0000030.jpg"
LENSES = {"pinhole 75°": Lens("pinhole", 75), "radial 75° (default)": Lens(), "fisheye 180°": Lens("fisheye", 180)}


def effect_variants() -> dict[str, CameraEffects]:
    """Each effect alone (over the 12-bit ADC and tone curve every variant has), then all defaults."""
    off = CameraEffects.off()
    return {"none (LUTs only)": off, "auto-exposure": replace(off, auto_exposure=True),
            "motion blur": replace(off, auto_exposure=True, motion_blur=True),
            "vignetting": replace(off, vignetting=0.4), "noise": replace(off, noise=True),
            "JPEG 80": replace(off, jpeg_quality=80), "all (defaults)": CameraEffects()}


def ms_per_frame(fn, frames: int) -> float:
    """Milliseconds per call of `fn(k)` over `frames` calls, best of three rounds."""
    return 1000 * best_seconds(lambda: [fn(k) for k in range(frames)]) / frames


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=40)
    args = parser.parse_args()
    base = cv2.imread(str(FRAME))[:, :, ::-1]
    for w, h in ((320, 240), (640, 480)):
        img = np.ascontiguousarray(cv2.resize(base, (w, h), interpolation=cv2.INTER_CUBIC))
        print(f"\n{w}×{h}")
        for name, lens in LENSES.items():
            vs = views(lens, w, h)
            imgs = [np.ascontiguousarray(cv2.resize(base, (v.width, v.height))) for v in vs]
            pixels = sum(v.width * v.height for v in vs) / (w * h)
            t = ms_per_frame(lambda k: compose(lens, imgs, w, h), args.frames)
            print(f"  compose {name:<22} {t:6.2f} ms  ({len(vs)} view(s), {pixels:.2f}× the output's pixels to render)")
        for name, effects in effect_variants().items():
            cam = CameraPipeline(effects, Lens(), w, h, seed=0)
            t = ms_per_frame(lambda k: cam.process(img, k, (0.5, 0.0, 0.2), 0.83), args.frames)
            print(f"  camera  {name:<22} {t:6.2f} ms")


if __name__ == "__main__":
    main()
