"""Make docs/camera.md's two figures: a real corridor frame through each stage of the camera model,
and an analytic cube room through each lens (with the fisheye's cube faces unfolded).

Run: .venv/bin/python scripts/camera-figures.py [--out docs/images]
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

import cv2
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from topobench_sim.render.camera import CameraEffects, CameraPipeline  # noqa: E402
from topobench_sim.render.lens import Lens, compose, view_rays, views  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
W, H = 320, 240
FRAME = ROOT / "tests" / "data" / "corridor" / "ref" / "0000030.jpg"


def stages(out: Path) -> None:
    """Cumulative stages on one frame: the scene dimmed to 3% (a dim corridor at night), turning left."""
    bright = cv2.resize(cv2.imread(str(FRAME))[:, :, ::-1], (W, H), interpolation=cv2.INTER_CUBIC)
    lin = ((bright / 255.0 + 0.055) / 1.055) ** 2.4
    dim = np.rint(255 * np.where(lin * 0.03 <= 0.0031308, 12.92 * lin * 0.03,
                                 1.055 * (lin * 0.03) ** (1 / 2.4) - 0.055)).astype(np.uint8)
    motion, dt, lens = (0.5, 0.0, 0.5), 0.83, Lens("pinhole", 75)  # 0.6 m/s, turning 0.6 rad/s
    none = CameraEffects.off()
    steps = [("rendered (a dim corridor)", none, False),
             ("+ auto-exposure (settled)", replace(none, auto_exposure=True), False),
             ("… one frame after a 30× brighter one", replace(none, auto_exposure=True), True),
             ("+ motion blur (turning left)", replace(none, auto_exposure=True, motion_blur=True), False),
             ("+ vignetting 0.4", replace(none, auto_exposure=True, motion_blur=True, vignetting=0.4), False),
             ("+ shot and read noise", replace(CameraEffects(), jpeg_quality=0), False),
             ("+ JPEG 80 (all defaults)", CameraEffects(), False)]
    fig, axes = plt.subplots(2, 4, figsize=(16, 7.2))
    for ax, (title, effects, lag) in zip(axes.flat, steps):
        cam = CameraPipeline(effects, lens, W, H, seed=1)
        cam.process(bright if lag else dim, 0, (0, 0, 0), 0.0)
        img = cam.process(dim, 1, motion, dt)
        exp = cam.exposure
        ax.imshow(img)
        ax.set_title(f"{title}\n{exp.shutter_s * 1000:.1f} ms, gain {exp.gain:.1f}", fontsize=10)
        ax.axis("off")
    crop = img[105:165, 200:280]
    axes.flat[-1].imshow(cv2.resize(crop, None, fx=4, fy=4, interpolation=cv2.INTER_NEAREST))
    axes.flat[-1].set_title("the last one, 4× crop: blur, noise, JPEG blocks", fontsize=10)
    axes.flat[-1].axis("off")
    fig.tight_layout()
    fig.savefig(out, dpi=80)
    plt.close(fig)


def room(rays: np.ndarray) -> np.ndarray:
    """A cube room around the camera: one colour per wall, floor and ceiling, a grid of lines on each."""
    colours = np.array([[230, 200, 150], [150, 200, 230], [200, 230, 150], [230, 150, 200], [240, 240, 240],
                        [120, 120, 140]], float)  # front, back, left, right, up, down
    axis = np.argmax(np.abs(rays), axis=-1)
    major = np.take_along_axis(rays, axis[..., None], -1)[..., 0]
    face = np.choose(axis, [np.where(major > 0, 0, 1), np.where(major > 0, 2, 3), np.where(major > 0, 4, 5)])
    local = rays / np.abs(major)[..., None]
    grid = np.ones(rays.shape[:-1])
    for k in range(3):
        off = np.abs(local[..., k] * 4 - np.round(local[..., k] * 4))
        grid = np.where((axis != k) & (off < 0.04), 0.35, grid)
    return colours[face] * grid[..., None]


def lenses(out: Path) -> None:
    """The cube room through each lens, and the fisheye's cube faces as the renderer draws them."""
    cases = [("pinhole 75°", Lens("pinhole", 75)), ("radial 75°, EuRoC k1, k2 (default)", Lens()),
             ("fisheye 180°", Lens("fisheye", 180)), ("fisheye 200°, circle 1.2", Lens("fisheye", 200, circle=1.2))]
    fig, axes = plt.subplots(1, 5, figsize=(22, 3.9))
    for ax, (title, lens) in zip(axes, cases):
        imgs = [np.clip(np.rint(room(view_rays(v))), 0, 255).astype(np.uint8) for v in views(lens, W, H)]
        ax.imshow(compose(lens, imgs, W, H))
        ax.set_title(f"{title}: {len(imgs)} view{'s' if len(imgs) > 1 else ''}", fontsize=11)
        ax.axis("off")
    fish = Lens("fisheye", 180)
    faces = {v.name: np.clip(np.rint(room(view_rays(v))), 0, 255).astype(np.uint8) for v in views(fish, W, H)}
    n = faces["front"].shape[0]
    cross = np.full((3 * n, 3 * n, 3), 255, np.uint8)
    # Unfolded as seen from inside: left face left of the front, up face above it.
    for name, (r, c) in {"up": (0, 1), "left": (1, 0), "front": (1, 1), "right": (1, 2), "down": (2, 1)}.items():
        cross[r * n:(r + 1) * n, c * n:(c + 1) * n] = faces[name]
    axes[-1].imshow(cross)
    axes[-1].set_title(f"fisheye 180°: the five {n}×{n} cube faces", fontsize=11)
    axes[-1].axis("off")
    fig.tight_layout()
    fig.savefig(out, dpi=80)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "images")
    out = parser.parse_args().out
    out.mkdir(parents=True, exist_ok=True)
    stages(out / "camera-stages.png")
    lenses(out / "camera-lenses.png")
    print(f"wrote {out / 'camera-stages.png'} and {out / 'camera-lenses.png'}")


if __name__ == "__main__":
    main()
