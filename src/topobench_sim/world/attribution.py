"""Credit for every asset a world uses. CC-BY requires it: world.json lists each model and texture
(library, name, creator, licence), every rendered traversal carries its world's credits in
meta.json, and a split writes them all to ATTRIBUTION.md."""

from __future__ import annotations

from dataclasses import asdict, dataclass

from topobench_sim.world.materials import ImageMaterial
from topobench_sim.world.record import World


@dataclass(frozen=True)
class Credit:
    """One asset a world uses: a catalog model or a photographed texture."""

    library: str
    id: str
    name: str
    creator: str
    licence: str
    kind: str  # "model" or "texture"


def world_credits(world: World, assets=None) -> list[Credit]:
    """The assets a world uses (its models, the conditions' clutter and people, its textures),
    sorted; empty for a procedural world."""
    if world.recipe.style != "catalog":
        return []
    if assets is None:
        from topobench_sim.assets import load_assets

        assets = load_assets()
    keys = {p.model for p in world.pieces()}
    keys |= {name.split("|", 1)[0] for name in world.materials if "|" in name}  # what conditions may add
    out = set()
    for key in keys:
        m = assets.model(key)
        out.add(Credit(m.library, m.id, m.name, m.creator, assets.libraries[m.library].licence, "model"))
    images = {(s.library, s.image) for s in world.materials.values() if isinstance(s, ImageMaterial)}
    for lib_name, image in images:
        lib = assets.libraries[lib_name]
        tex = next((t for t in lib.textures.values() if t.image.lstrip("/") == image), None)
        if tex is not None:
            out.add(Credit(lib_name, tex.id, tex.name, tex.creator, lib.licence, "texture"))
    return sorted(out, key=lambda c: (c.library, c.kind, c.id))


def credits_json(credits: list[Credit]) -> list[dict]:
    """Credits as JSON records."""
    return [asdict(c) for c in credits]


def credits_markdown(credits: list[Credit], libraries: dict[str, dict]) -> str:
    """ATTRIBUTION.md: per library, its licence and source, then every asset used with its creator."""
    lines = ["# Attribution", "",
             "The rendered images of this split show 3D models and textures from the Sweet Home 3D libraries",
             "(Debian packages `sweethome3d-furniture` and `sweethome3d`; also published by the Sweet Home 3D",
             "project). Each is used under the licence its library states; CC-BY requires this credit.", ""]
    by_lib: dict[str, list[Credit]] = {}
    for c in credits:
        by_lib.setdefault(c.library, []).append(c)
    for lib in sorted(by_lib):
        info = libraries.get(lib, {})
        lines += [f"## {lib}", "", f"Licence: {info.get('licence') or by_lib[lib][0].licence}  ",
                  f"sha256 of the library file: `{info.get('sha256', '')}`", ""]
        for c in by_lib[lib]:
            who = f" by {c.creator}" if c.creator else ""
            lines.append(f"- {c.kind} “{c.name}” (`{c.id}`){who}")
        lines.append("")
    return "\n".join(lines)
