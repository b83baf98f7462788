"""Texture atlas: every material of a world in one texture page, so a world draws in one call a page.

Box faces repeat their texture (REPEAT wrapping, UVs past [0, 1] at a per-box `tile` scale), which
a cell of an atlas cannot do by itself. So the repeat is done in the fragment shader: pyrender's
mesh.frag is patched (`patch_mesh_frag`, applied only to primitives that carry a second UV set)
to sample `origin + fract(uv) · SIZE/page` with the derivatives of the unwrapped `uv`, where
`origin` (TEXCOORD_1) is the material's cell. Faces keep their quads and UVs as they were.

Each texture sits in a cell twice its size (CELL), wrapped around itself: the cell holds the
texture repeated, shifted by half a texture, and samples come from its middle. What bilinear
filtering reads across a repeat seam is then what REPEAT reads. Mipmaps stay the lone texture's:
a cell, aligned to CELL, halves into the wrapped cell of the texture's next level down to level
log2(SIZE), where the cell is 2×2 texels of the texture's mean (the lone texture's last, 1×1
level); sampling is capped there (`MAX_LEVEL`), as deeper levels would average neighbouring cells.
So the atlas renders what one texture per material rendered, up to the rounding of the sampler
(tests/render/test_atlas.py: at most a few grey levels).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from topobench_sim.world.geometry import MeshBatch
from topobench_sim.world.meshes import concat
from topobench_sim.world.textures import SIZE

CELL = 2 * SIZE  # a texture with half a texture of its own wrap on every side
PAD = SIZE // 2
MAX_LEVEL = int(math.log2(SIZE))  # the lone SIZE×SIZE texture's last mip level (1×1)
MAX_PAGE_CELLS = 32  # cells per page side (8192 texels: within GL_MAX_TEXTURE_SIZE of the drivers we use)
SAMPLE_CALL = "texture(material.base_color_texture, uv_0)"


@dataclass(frozen=True)
class AtlasPage:
    """One atlas texture: `image` (top row first, as pyrender uploads images) and, per material,
    its cell as (column, row counted from the bottom, as OpenGL counts texture rows)."""

    image: np.ndarray
    cells: dict[str, tuple[int, int]]

    def origin(self, name: str) -> np.ndarray:
        """Page UV of the lower-left corner of `name`'s texture (UV (0, 0) of the lone texture)."""
        h, w = self.image.shape[:2]
        return (np.array(self.cells[name], float) * CELL + PAD) / np.array([w, h], float)


def wrapped_cell(texture: np.ndarray) -> np.ndarray:
    """A CELL×CELL image (top row first) of a SIZE×SIZE texture repeated around itself: its middle
    SIZE×SIZE, as OpenGL addresses it from the bottom (PAD texels up and right), is the texture at
    UV [0, 1]²."""
    rest = CELL - SIZE - PAD  # image rows run top down, OpenGL's bottom up: PAD goes below the texture
    return np.pad(texture, ((rest, PAD), (PAD, rest), (0, 0)), mode="wrap")


def _page_shape(n: int) -> tuple[int, int]:
    """(columns, rows) of a near-square page of `n` cells."""
    cols = max(1, math.ceil(math.sqrt(n)))
    return cols, max(1, math.ceil(n / cols))


def pack_atlas(textures: dict[str, np.ndarray]) -> list[AtlasPage]:
    """Pages holding every texture in its wrapped cell. Materials fill pages in the given order, so
    sorted materials keep the draw order of one call per material (page by page)."""
    names = list(textures)
    per_page = MAX_PAGE_CELLS * MAX_PAGE_CELLS
    pages = []
    for start in range(0, max(len(names), 1), per_page):
        chunk = names[start:start + per_page]
        cols, rows = _page_shape(len(chunk))
        image = np.zeros((rows * CELL, cols * CELL, 3), np.uint8)
        cells = {}
        for i, name in enumerate(chunk):
            cx, cy = i % cols, i // cols
            top = (rows - 1 - cy) * CELL  # cell rows count from the bottom, image rows from the top
            image[top:top + CELL, cx * CELL:(cx + 1) * CELL] = wrapped_cell(textures[name])
            cells[name] = (cx, cy)
        pages.append(AtlasPage(image, cells))
    return pages


def page_batches(batches: dict[str, MeshBatch], pages: list[AtlasPage],
                 colours: dict[str, np.ndarray] | None = None) -> list[tuple[int, MeshBatch, np.ndarray, np.ndarray | None]]:
    """Per page that has geometry: its index, its materials' batches as one (in material order, so
    triangles are drawn in the order one call per material drew them and depth ties resolve as
    before), each vertex's cell origin (n, 2), and the vertices' colours when given."""
    out = []
    for i, page in enumerate(pages):
        names = [m for m in batches if m in page.cells]
        if not names:
            continue
        parts = [batches[m] for m in names]
        counts = [len(b.positions) for b in parts]
        origins = np.repeat(np.array([page.origin(m) for m in names]), counts, axis=0).astype(np.float32)
        cols = np.concatenate([colours[m] for m in names]) if colours is not None else None
        out.append((i, concat(parts), origins, cols))
    return out


def patch_mesh_frag(text: str) -> str:
    """pyrender's mesh.frag (after its defines are applied) sampling the base colour from the
    atlas: `uv_1` is the cell origin, `uv_0` repeats in the cell, the mip level is that of the
    unwrapped `uv_0`. Raises if the shader no longer has the one sampling call this replaces."""
    if text.count(SAMPLE_CALL) != 1 or "in vec2 uv_1;" not in text or "\nvoid main()" not in text:
        raise RuntimeError("pyrender's mesh.frag changed: cannot add atlas sampling (see render/atlas.py)")
    sampler = f"""
// Atlas sampling (topobench_sim.render.atlas): REPEAT inside the material's cell.
vec4 atlas_base_colour(vec2 uv)
{{
    vec2 scale = vec2({SIZE}.0) / vec2(textureSize(material.base_color_texture, 0));
    return textureGrad(material.base_color_texture, uv_1 + fract(uv) * scale, dFdx(uv) * scale, dFdy(uv) * scale);
}}
"""
    text = text.replace(SAMPLE_CALL, "atlas_base_colour(uv_0)")
    return text.replace("\nvoid main()", sampler + "\nvoid main()", 1)
