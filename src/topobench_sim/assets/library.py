"""Sweet Home 3D libraries read in their own format: a furniture library (`.sh3f`, a zip with
`PluginFurnitureCatalog.properties` at its root, the models' OBJ/MTL files and textures, and a
LICENSE.TXT), a texture library (`.sh3t`, `PluginTexturesCatalog.properties`), or the application's
jar, whose default furniture and texture catalogs sit under `com/eteks/sweethome3d/io/`.

Sizes are converted from the catalogs' centimetres to metres; nothing else is changed."""

from __future__ import annotations

import hashlib
import posixpath
import struct
import zipfile
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

from topobench_sim.assets.properties import indexed, parse_properties
from topobench_sim.errors import InputError

FURNITURE_CATALOG = "PluginFurnitureCatalog.properties"
TEXTURES_CATALOG = "PluginTexturesCatalog.properties"
JAR_FURNITURE = "com/eteks/sweethome3d/io/DefaultFurnitureCatalog.properties"
JAR_TEXTURES = "com/eteks/sweethome3d/io/DefaultTexturesCatalog.properties"
JAR_OBJ_LOADER = "com/eteks/sweethome3d/j3d/OBJLoader.class"
IDENTITY = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)


@dataclass(frozen=True)
class LightSource:
    """A light of a catalog model: position in the model's box (m, from its left, back and bottom),
    sRGB colour and diameter (m)."""

    x: float
    y: float
    z: float
    colour: tuple[float, float, float]
    diameter: float


@dataclass(frozen=True)
class CatalogModel:
    """One piece of furniture as its catalog describes it. `key` ("library:id") names it everywhere."""

    library: str
    id: str
    name: str
    category: str
    width: float
    depth: float
    height: float
    elevation: float
    model: str
    rotation: tuple[float, ...] = IDENTITY
    creator: str = ""
    movable: bool = True
    door_or_window: bool = False
    wall_thickness: float | None = None
    wall_distance: float | None = None
    tags: tuple[str, ...] = ()
    lights: tuple[LightSource, ...] = ()

    @property
    def key(self) -> str:  # noqa: D102
        return f"{self.library}:{self.id}"


@dataclass(frozen=True)
class CatalogTexture:
    """A photographed texture: its image inside the library and the real size one repeat covers (m)."""

    library: str
    id: str
    name: str
    category: str
    image: str
    width: float
    height: float
    creator: str = ""

    @property
    def key(self) -> str:  # noqa: D102
        return f"{self.library}:{self.id}"


@dataclass(frozen=True)
class Library:
    """A catalog file: its identity (name, sha256, licence) and what it holds."""

    name: str
    path: Path
    sha256: str
    title: str
    licence: str
    provider: str
    version: str
    models: dict[str, CatalogModel] = field(default_factory=dict)
    textures: dict[str, CatalogTexture] = field(default_factory=dict)
    licence_text: str = ""

    def read(self, member: str) -> bytes:
        """The bytes of a file inside the library (a path as the catalog gives it, with or without '/')."""
        name = posixpath.normpath(member.lstrip("/"))
        try:
            return _zip(self.path).read(name)
        except KeyError:
            raise InputError(self.path, f"no file {name!r} in the library",
                             "reinstall the asset libraries: topobench assets install --force") from None

    def exists(self, member: str) -> bool:
        """Whether the library holds a file."""
        return posixpath.normpath(member.lstrip("/")) in _names(self.path)


@lru_cache(maxsize=16)
def _zip(path: Path) -> zipfile.ZipFile:
    return zipfile.ZipFile(path)


@lru_cache(maxsize=16)
def _names(path: Path) -> frozenset[str]:
    return frozenset(_zip(path).namelist())


def file_sha256(path: Path) -> str:
    """sha256 of a file, read in blocks."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _cm(entry: dict[str, str], key: str, default: float | None = None) -> float | None:
    text = entry.get(key, "").strip()
    if not text:
        return default
    return float(text) / 100.0


def _colour(text: str) -> tuple[float, float, float]:
    text = text.strip().lstrip("#")
    value = int(text[-6:], 16) if text else 0xFFFFFF
    return ((value >> 16 & 255) / 255.0, (value >> 8 & 255) / 255.0, (value & 255) / 255.0)


def _lights(entry: dict[str, str]) -> tuple[LightSource, ...]:
    xs = entry.get("lightSourceX", "").split()
    if not xs:
        return ()
    ys, zs = entry.get("lightSourceY", "").split(), entry.get("lightSourceZ", "").split()
    colours = entry.get("lightSourceColor", "").split() or ["#FFFFFF"]
    diameters = entry.get("lightSourceDiameter", "").split() or ["10"]
    return tuple(LightSource(float(x) / 100, float(ys[i]) / 100, float(zs[i]) / 100, _colour(colours[min(i, len(colours) - 1)]),
                             float(diameters[min(i, len(diameters) - 1)]) / 100) for i, x in enumerate(xs))


def _model(library: str, entry: dict[str, str]) -> CatalogModel:
    rotation = tuple(float(v) for v in entry.get("modelRotation", "").split()) or IDENTITY
    if len(rotation) != 9:
        raise ValueError(f"modelRotation of {entry.get('id')} has {len(rotation)} numbers")
    return CatalogModel(
        library=library, id=entry["id"], name=entry.get("name", entry["id"]), category=entry.get("category", ""),
        width=_cm(entry, "width"), depth=_cm(entry, "depth"), height=_cm(entry, "height"),
        elevation=_cm(entry, "elevation", 0.0), model=entry["model"], rotation=rotation,
        creator=entry.get("creator", ""), movable=entry.get("movable", "true") == "true",
        door_or_window=entry.get("doorOrWindow", "false") == "true",
        wall_thickness=_cm(entry, "doorOrWindowWallThickness"), wall_distance=_cm(entry, "doorOrWindowWallDistance"),
        tags=tuple(t.strip() for t in entry.get("tags", "").split(",") if t.strip()), lights=_lights(entry))


def _texture(library: str, entry: dict[str, str]) -> CatalogTexture:
    return CatalogTexture(library=library, id=entry["id"], name=entry.get("name", entry["id"]),
                          category=entry.get("category", ""), image=entry["image"], width=_cm(entry, "width"),
                          height=_cm(entry, "height"), creator=entry.get("creator", ""))


def _catalog(path: Path, member: str, make, library: str) -> tuple[dict[str, str], dict]:
    props = parse_properties(_zip(path).read(member))
    out = {}
    for idx, entry in indexed(props).items():
        try:
            item = make(library, entry)
        except (KeyError, ValueError, TypeError) as exc:
            raise InputError(path, f"{member}: entry #{idx} is not a catalog entry ({exc})",
                             "reinstall the asset libraries: topobench assets install --force") from None
        out[item.id] = item
    return props, out


@lru_cache(maxsize=16)
def _read_library(path: Path, sha256: str) -> Library:
    names = _names(path)
    name = path.stem
    header: dict[str, str] = {}
    models: dict[str, CatalogModel] = {}
    textures: dict[str, CatalogTexture] = {}
    for member, make, into in ((FURNITURE_CATALOG, _model, models), (JAR_FURNITURE, _model, models),
                               (TEXTURES_CATALOG, _texture, textures), (JAR_TEXTURES, _texture, textures)):
        if member in names:
            props, items = _catalog(path, member, make, name)
            header = header or props
            into.update(items)
    if not models and not textures:
        raise InputError(path, "holds no Sweet Home 3D catalog", f"expected {FURNITURE_CATALOG} or {TEXTURES_CATALOG} inside")
    licence_text = _zip(path).read("LICENSE.TXT").decode("latin-1") if "LICENSE.TXT" in names else ""
    return Library(name=name, path=path, sha256=sha256, title=header.get("name", name),
                   licence=header.get("license", "").strip(), provider=header.get("provider", ""),
                   version=header.get("version", ""), models=models, textures=textures, licence_text=licence_text)


def read_library(path: Path | str, sha256: str | None = None) -> Library:
    """A library file's catalogs. `sha256` (known from the install record) spares hashing the file."""
    path = Path(path).resolve()
    if not path.is_file():
        raise InputError(path, "asset library not found", "install the libraries: topobench assets install")
    try:
        return _read_library(path, sha256 or file_sha256(path))
    except zipfile.BadZipFile:
        raise InputError(path, "is not a zip archive (a Sweet Home 3D library is one)",
                         "reinstall the asset libraries: topobench assets install --force") from None


def _utf8_constants(data: bytes) -> list[bytes]:
    """The UTF-8 strings of a Java class file's constant pool (JVM spec §4.4)."""
    if data[:4] != b"\xca\xfe\xba\xbe":
        raise ValueError("not a Java class file")
    count = struct.unpack(">H", data[8:10])[0]
    sizes = {3: 4, 4: 4, 5: 8, 6: 8, 7: 2, 8: 2, 9: 4, 10: 4, 11: 4, 12: 4, 15: 3, 16: 2, 17: 4, 18: 4, 19: 2, 20: 2}
    out, i, pos = [], 1, 10
    while i < count:
        tag = data[pos]
        pos += 1
        if tag == 1:
            n = struct.unpack(">H", data[pos:pos + 2])[0]
            out.append(data[pos + 2:pos + 2 + n])
            pos += 2 + n
        else:
            pos += sizes[tag]
        i += 2 if tag in (5, 6) else 1
    return out


def default_materials_mtl(library: Library) -> str:
    """The MTL text of the materials a Sweet Home 3D OBJ may name without a `mtllib` ("white",
    "flbrown", …): the application's own table, read from its OBJ loader in the jar."""
    if not library.exists(JAR_OBJ_LOADER):
        return ""
    texts = [s for s in _utf8_constants(library.read(JAR_OBJ_LOADER)) if s.count(b"newmtl") > 10]
    return texts[0].decode("utf-8", "replace") if texts else ""
