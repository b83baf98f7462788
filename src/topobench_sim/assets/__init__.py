"""Real model and material libraries (Sweet Home 3D catalogs), read in their own format: the
catalogs, the models' meshes and materials, their licences and digests (DESIGN §1, `assets/`)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

from topobench_sim.assets.library import CatalogModel, CatalogTexture, Library, default_materials_mtl, read_library
from topobench_sim.errors import InputError

__all__ = ["Assets", "CatalogModel", "CatalogTexture", "Library", "load_assets"]


@dataclass(frozen=True)
class Assets:
    """The installed libraries, by name, and lookups by an asset's key ("library:id")."""

    libraries: dict[str, Library]

    def model(self, key: str) -> CatalogModel:
        """A catalog model by key."""
        return self._find(key, "models", "model")

    def texture(self, key: str) -> CatalogTexture:
        """A catalog texture by key."""
        return self._find(key, "textures", "texture")

    def _find(self, key: str, field: str, kind: str):
        lib, _, ident = key.partition(":")
        try:
            return getattr(self.libraries[lib], field)[ident]
        except KeyError:
            raise InputError(key, f"no such {kind} in the installed asset libraries",
                             "topobench assets list shows what is installed") from None

    def models(self) -> list[CatalogModel]:
        """Every model of every library, in library then catalog order."""
        return [m for lib in self.libraries.values() for m in lib.models.values()]

    @property
    def default_mtl(self) -> str:
        """The application's default material table (empty when its jar is not installed)."""
        return next((t for t in (default_materials_mtl(lib) for lib in self.libraries.values()) if t), "")

    def digests(self) -> dict[str, str]:
        """sha256 of every library, by name (what world.json and split.json record)."""
        return {name: lib.sha256 for name, lib in self.libraries.items()}


@lru_cache(maxsize=4)
def _load(root: str, stamp: tuple) -> Assets:
    from pathlib import Path

    from topobench_sim.assets.install import record_entries

    return Assets({e["name"]: read_library(Path(root) / e["file"], e["sha256"]) for e in record_entries()})


def load_assets() -> Assets:
    """The installed libraries (one clear error naming the install command when there are none)."""
    from topobench_sim.assets.install import RECORD, assets_dir

    root = assets_dir()
    record = root / RECORD
    stamp = (record.stat().st_mtime_ns,) if record.is_file() else ()
    return _load(str(root), stamp)
