"""What a world's surfaces are made of, and the SIZE×SIZE image each material becomes.

Three kinds: procedural textures (world/textures.py, for the `procedural` style), images from an
asset library (a photographed floor, plaster or tile; a model's own texture), optionally tinted,
flattened towards their mean (`detail` < 1 turns a rough plaster photo into paint) and with a
ceiling grid drawn on; and flat colours (model materials without a texture)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

import topobench_sim.exact as exact
from topobench_sim.world.textures import SIZE, TextureSpec, make_texture


@dataclass(frozen=True)
class ImageMaterial:
    """An image inside an asset library, times `colour` (sRGB multiplier), with its variation scaled
    by `detail`; `grid` > 0 draws a suspended-ceiling T-bar of that many texels along the edges.
    `repeat`: metres of surface one copy of the image covers (a catalog texture's own width);
    `grey`: keep only the photo's light and shade (its grain), the colour is `colour` alone (paint)."""

    library: str
    image: str
    colour: tuple[float, float, float] = (1.0, 1.0, 1.0)
    detail: float = 1.0
    grid: int = 0
    repeat: float = 1.0
    grey: bool = False


@dataclass(frozen=True)
class ColourMaterial:
    """A flat sRGB colour (0–1)."""

    colour: tuple[float, float, float]


MaterialSpec = TextureSpec | ImageMaterial | ColourMaterial


@lru_cache(maxsize=512)
def _library_image(path: str, sha256: str, image: str) -> np.ndarray:
    import cv2

    from topobench_sim.assets.library import read_library

    lib = read_library(path, sha256)
    img = cv2.imdecode(np.frombuffer(lib.read(image), np.uint8), cv2.IMREAD_COLOR)
    if img is None:
        from topobench_sim.errors import InputError

        raise InputError(f"{path}:{image}", "the texture image does not decode",
                         "reinstall the libraries: topobench assets install --force")
    area = cv2.INTER_AREA if min(img.shape[:2]) >= SIZE else cv2.INTER_CUBIC
    return np.ascontiguousarray(cv2.resize(img, (SIZE, SIZE), interpolation=area)[:, :, ::-1])


def material_image(spec: MaterialSpec, assets=None) -> np.ndarray:
    """The RGB uint8 SIZE×SIZE image of a material (assets: the installed libraries, for images)."""
    if isinstance(spec, TextureSpec):
        return make_texture(spec)
    if isinstance(spec, ColourMaterial):
        return np.tile(np.clip(np.round(np.array(spec.colour) * 255), 0, 255).astype(np.uint8), (SIZE, SIZE, 1))
    lib = assets.libraries[spec.library]
    img = _library_image(str(lib.path), lib.sha256, spec.image).astype(np.float32)
    if spec.grey:
        lum = exact.matmul(img, np.array([0.299, 0.587, 0.114], np.float32))
        img = np.repeat((lum / max(float(lum.mean()), 1.0) * 255.0)[..., None], 3, axis=2)
    if spec.detail != 1.0:
        mean = img.reshape(-1, 3).mean(axis=0)
        img = mean + (img - mean) * spec.detail
    img = img * np.array(spec.colour, np.float32)
    if spec.grid:
        g = spec.grid
        img[:g, :] = img[-g:, :] = img[:, :g] = img[:, -g:] = np.array([205.0, 205.0, 200.0])
        img[g:g + 1, g:-g] *= 0.8  # the shadow line of the T-bar
    return np.clip(np.round(img), 0, 255).astype(np.uint8)


def material_images(world) -> dict[str, np.ndarray]:
    """Every material of a world as its SIZE×SIZE image, in sorted order."""
    assets = None
    if any(isinstance(spec, ImageMaterial) for spec in world.materials.values()):
        from topobench_sim.assets import load_assets

        assets = load_assets()
    return {n: material_image(s, assets) for n, s in sorted(world.materials.items())}
