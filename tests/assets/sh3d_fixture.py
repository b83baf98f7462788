"""Tiny Sweet Home 3D libraries written in the real layout, for tests: `.sh3f` zips with a
`PluginFurnitureCatalog.properties` (ISO-8859-1, `key#index=value`), a LICENSE.TXT and one folder
per model (OBJ + MTL, one with a PNG texture, windows with a `sweethome3d_window_pane` group), and
an application jar with the default furniture and textures catalogs under com/eteks/sweethome3d/io/
and an OBJLoader.class whose constant pool holds the default material table.

Every model the finish schedule can choose (world.finish.ROLES) is there, under its own key, so the
real reader, finish, placement, baking and renderer run on it; each is a small box-like model."""

from __future__ import annotations

import io
import struct
import zipfile
from pathlib import Path

import cv2
import numpy as np

from topobench_sim.world.finish import ROLES

# role → (width, depth, height, elevation) in cm, colour (Kd)
SIZES = {
    "door": (90, 4, 205, 0), "door-frame": (92, 10, 208, 0), "window": (90, 30, 130, 90), "office-light": (110, 25, 10, 0),
    "home-light": (40, 40, 30, 0), "office-chair": (60, 60, 95, 0), "desk": (140, 70, 74, 0), "computer": (40, 30, 40, 0),
    "filing": (40, 55, 65, 0), "bookcase": (90, 35, 190, 0), "locker": (90, 50, 180, 0), "whiteboard": (120, 40, 130, 0),
    "water-cooler": (30, 32, 130, 0), "bench": (120, 45, 45, 0), "bin": (30, 30, 40, 0), "extinguisher": (30, 18, 60, 0),
    "radiator": (120, 12, 60, 15), "exit-sign": (30, 4, 10, 225), "plant": (50, 50, 90, 0), "picture": (50, 2, 35, 150),
    "sofa": (200, 85, 85, 0), "armchair": (80, 80, 80, 0), "coffee-table": (110, 50, 40, 0), "tv-unit": (100, 50, 90, 0),
    "bed": (150, 205, 70, 0), "bedside": (40, 40, 50, 0), "wardrobe": (100, 55, 190, 0), "chest": (100, 55, 80, 0),
    "kitchen-lower": (60, 62, 86, 0), "kitchen-upper": (60, 38, 70, 145), "cooker": (60, 62, 86, 0), "sink": (120, 62, 100, 0),
    "fridge": (60, 65, 185, 0), "dining-table": (150, 80, 74, 0), "dining-chair": (45, 50, 85, 0), "toilet": (40, 70, 75, 0),
    "washbasin": (55, 45, 90, 0), "bath": (165, 75, 60, 0), "clutter": (30, 25, 30, 0), "person": (50, 35, 175, 0),
}
CATEGORY = {"door": "Doors and windows", "door-frame": "Doors and windows", "window": "Doors and windows",
            "office-light": "Lights", "home-light": "Lights", "person": "Characters"}
TEXTURES = ("woodenFloor", "oldWoodenFloor", "greyTile", "beigeTile", "blackAndWhiteTiles", "darkBlueTile", "marbleWall",
            "roughcast", "pavingStone", "cloudy", "blueSky", "grass", "boxTree", "pebbles", "veryCloudy")
JAR_IO = "com/eteks/sweethome3d/io/"
DEFAULT_MTL = "".join(f"newmtl {n}\nKa 0.1 0.1 0.1\nKd {c}\nillum 1\n\n" for n, c in
                      [("white", "1 1 1"), ("flbrown", "0.11 0.012 0.0013"), ("grey", "0.5 0.5 0.5")] +
                      [(f"filler{i}", "0.3 0.3 0.3") for i in range(10)])


def _box_obj(pane: bool, texture: bool) -> str:
    """A unit box (x right, y up, front towards +z, as Sweet Home 3D models are) with `usemtl body`;
    a window also has a pane group (glass, left out by the reader)."""
    v = [(x, y, z) for x in (0, 1) for y in (0, 1) for z in (0, 1)]
    lines = [f"v {x} {y} {z}" for x, y, z in v] + ["vt 0 0", "vt 1 0", "vt 1 1", "vt 0 1"]
    lines += ["mtllib model.mtl", "usemtl body", "s 1"]
    for a, b, c, d in ((1, 3, 4, 2), (5, 6, 8, 7), (1, 2, 6, 5), (3, 7, 8, 4), (1, 5, 7, 3), (2, 4, 8, 6)):
        lines.append("f " + " ".join(f"{i}/{k + 1}" if texture else str(i) for k, i in enumerate((a, b, c, d))))
    if pane:
        lines += ["v 0.2 0.2 0.5", "v 0.8 0.2 0.5", "v 0.8 0.8 0.5", "v 0.2 0.8 0.5",
                  "g sweethome3d_window_pane_on_hinge_1", "usemtl white", "f -4 -3 -2 -1"]
    return "\n".join(lines) + "\n"


U = ((0, 0), (0.1, 0), (0.1, 0.9), (0.9, 0.9), (0.9, 0), (1, 0), (1, 1), (0, 1))  # a frame: jambs and a head


def _frame_obj() -> str:
    """A door frame: the U outline (area 0.28) extruded along the depth; its faces are the concave
    8-gon (ear clipping, where a fan would fill the opening) and the quads around it."""
    lines = [f"v {x} {y} {z}" for z in (0, 1) for x, y in U]
    lines += ["mtllib model.mtl", "usemtl body", "s off", "f " + " ".join(str(i) for i in range(8, 0, -1)),
              "f " + " ".join(str(i) for i in range(9, 17))]
    for k in range(8):
        a, b = k + 1, (k + 1) % 8 + 1
        lines.append(f"f {a} {b} {b + 8} {a + 8}")
    return "\n".join(lines) + "\n"


def _png(seed: int, size: int = 32) -> bytes:
    rng = np.random.default_rng(seed)
    img = (rng.random((size, size, 3)) * 90 + 120).astype(np.uint8)
    return cv2.imencode(".png", img)[1].tobytes()


def _jpg(seed: int, size: int = 64) -> bytes:
    rng = np.random.default_rng(seed)
    img = cv2.GaussianBlur((rng.random((size, size, 3)) * 255).astype(np.uint8), (5, 5), 0)
    return cv2.imencode(".jpg", img)[1].tobytes()


def class_file(texts: list[str]) -> bytes:
    """A Java class file whose constant pool holds `texts` as UTF-8 constants (and a class entry)."""
    pool = b"".join(b"\x01" + struct.pack(">H", len(t.encode())) + t.encode() for t in texts)
    pool += b"\x07" + struct.pack(">H", 1)  # CONSTANT_Class → entry 1
    return b"\xca\xfe\xba\xbe" + struct.pack(">HHH", 0, 52, len(texts) + 2) + pool + b"\x00" * 8


def _entries(keys: list[str], prefix: str = "") -> tuple[str, dict[str, bytes]]:
    """Catalog properties and model files (under `prefix` in the archive) for `keys` (library:id)."""
    roles = {k: role for role, ks in ROLES.items() for k in ks}
    props = ["# PluginFurnitureCatalog.properties (test fixture)", "id=Fixture", "name=Fixture catalog",
             "license=Creative Commons Attribution 3.0 \\u00a9 Fixture", "provider=tests", "version=1.0", ""]
    files = {}
    for i, key in enumerate(sorted(keys), 1):
        ident = key.split(":", 1)[1]
        role = roles.get(key, "clutter")
        w, d, h, elev = SIZES[role]
        folder = "m" + "".join(c if c.isalnum() else "_" for c in ident)
        textured = role == "picture"
        props += [f"id#{i}={ident}", f"name#{i}={role.title()} {i}", f"category#{i}={CATEGORY.get(role, 'Office')}",
                  f"model#{i}=/{prefix}{folder}/model.obj", f"width#{i}={w}", f"depth#{i}={d}", f"height#{i}={h}",
                  f"elevation#{i}={elev}", f"creator#{i}=Creator {i % 3}", f"movable#{i}=true",
                  f"doorOrWindow#{i}={'true' if role in ('door', 'door-frame', 'window') else 'false'}"]
        if role in ("door-frame", "window"):
            props += [f"doorOrWindowWallThickness#{i}={min(d, 8)}", f"doorOrWindowWallDistance#{i}=1"]
        props.append("")
        files[f"{folder}/model.obj"] = (_frame_obj() if role == "door-frame" else _box_obj(role == "window", textured)).encode()
        mtl = f"newmtl body\nKd {0.3 + 0.5 * (i % 5) / 4:.2f} 0.5 0.4\n"
        if textured:
            mtl += "\nnewmtl Picture\nKd 0.9 0.9 0.9\n" + "map_Kd picture.png\n"
            mtl = mtl.replace("newmtl body\n", "newmtl body\nmap_Kd picture.png\n")
            files[f"{folder}/picture.png"] = _png(i)
        files[f"{folder}/model.mtl"] = mtl.encode()
    return "\n".join(props) + "\n", files


def write_libraries(folder: Path) -> Path:
    """Every library the finish schedule names, written into `folder` (what `assets install --from` takes)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    by_lib: dict[str, list[str]] = {}
    for keys in ROLES.values():
        for k in keys:
            by_lib.setdefault(k.split(":", 1)[0], []).append(k)
    for lib, keys in sorted(by_lib.items()):
        jar = lib == "sweethome3d"
        props, files = _entries(sorted(set(keys)), JAR_IO if jar else "")
        path = folder / (f"{lib}.jar" if jar else f"{lib}.sh3f")
        with zipfile.ZipFile(path, "w") as z:
            if jar:
                z.writestr(JAR_IO + "DefaultFurnitureCatalog.properties", props.encode("latin-1"))
                for name, data in files.items():
                    z.writestr(JAR_IO + name, data)
                tex = ["id=SweetHome3D#DefaultTextures", "name=Default Textures catalog", "license=GNU GPL / CC-BY 3.0", ""]
                for j, t in enumerate(TEXTURES, 1):
                    tex += [f"id#{j}=eTeks#{t}", f"name#{j}={t}", f"category#{j}=Floor",
                            f"image#{j}=/{JAR_IO}resources/textures/{t}.jpg", f"width#{j}=40", f"height#{j}=40",
                            f"creator#{j}=eTeks", ""]
                    z.writestr(f"{JAR_IO}resources/textures/{t}.jpg", _jpg(j))
                z.writestr(JAR_IO + "DefaultTexturesCatalog.properties", "\n".join(tex).encode("latin-1"))
                z.writestr("com/eteks/sweethome3d/j3d/OBJLoader.class", class_file(["newmtl", DEFAULT_MTL, "OBJLoader"]))
            else:
                z.writestr("LICENSE.TXT", f"{lib}: Creative Commons Attribution 3.0 (test fixture)\n")
                z.writestr("PluginFurnitureCatalog.properties", props.encode("latin-1"))
                for name, data in files.items():
                    z.writestr(name, data)
    return folder


def zip_bytes(files: dict[str, bytes]) -> bytes:
    """A zip archive of `files` in memory."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        for name, data in files.items():
            z.writestr(name, data)
    return buf.getvalue()
