"""A building's finish schedule: the one door model, floor, ceiling, wall paint, light fitting,
chair and desk family that real buildings reuse throughout, chosen once per world from the
installed catalogs; and the few accents (paint, pictures, plants, door colours) that vary per room.

Buildings alias because they are generic: with one schedule per world, rooms differ by layout and
accents, not by loud random textures. Candidates are catalog keys ("library:id") of the Sweet Home
3D libraries (assets/); `topobench assets list --category …` shows what else is installed."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from topobench_sim.errors import InputError
from topobench_sim.world.materials import ColourMaterial, ImageMaterial

SH3D = "sweethome3d"
CC0, CCBY, KL, SC, RL = "BlendSwap-CC-0:Blend Swap CC-0#", "BlendSwap-CC-BY:Blend Swap CC-BY#", "KatorLegaz:Kator Legaz#", \
    "Scopia:Scopia#", "Reallusion:Reallusion#"
ET = f"{SH3D}:eTeks#"

# Furniture roles → candidate models. A schedule takes one per role for the whole building
# (roles in SHARED), or draws per room from the list (the others: plants, pictures, clutter).
ROLES: dict[str, tuple[str, ...]] = {
    "door": (f"{ET}door", f"{SC}door", f"{KL}exterior-door-03", f"{ET}roundedDoor"),  # leaves, hung open
    "door-frame": (f"{ET}doorFrame",),
    "window": (f"{ET}window85x163", f"{ET}doubleWindow126x163", f"{ET}window85x123", f"{ET}doubleWindow126x123"),
    "office-light": (f"{KL}fluorescent",),
    "home-light": (f"{ET}pendantLamp", f"{SC}ceiling-lamp", f"{CCBY}hangingLight"),
    "office-chair": (f"{KL}office-chair", f"{SC}office_chair"),
    "desk": (f"{CCBY}simpleDesk", f"{SC}wooden_office_pear_table_rect", f"{CC0}lbDesk"),
    "computer": (f"{SC}apple_pc", f"{CCBY}laptop", f"{ET}laptop"),
    "filing": (f"{KL}filing-cabinet",),
    # (not KatorLegaz's utility-shelving: its thin shelves keep their shape only with 27k faces)
    "bookcase": (f"{ET}filledBookcase", f"{KL}full-bookcase", f"{ET}bookcase"),
    "locker": (f"{ET}wardrobe",),
    "whiteboard": (f"{CC0}whiteBoard",),
    "water-cooler": (f"{SC}water_cooler",),
    "bench": (f"{KL}bench",),
    "bin": (f"{CC0}dustbin", f"{KL}recycling-bin", f"{KL}bullet-trash-can"),
    "extinguisher": (f"{CC0}fireExtinguisher",),
    "radiator": (f"{CC0}radiator1", f"{ET}hotWaterRadiator"),
    "exit-sign": (f"{CC0}emergencySign",),
    "plant": (f"{ET}plant", f"{SC}maceta", f"{CCBY}yuccaPlant"),
    "picture": (f"{ET}frame",),
    "sofa": (f"{ET}sofa", f"{KL}mid-century-bench-sofa"),
    "armchair": (f"{CC0}modernArmchair", f"{CC0}armchair2", f"{CCBY}armchair1"),
    "coffee-table": (f"{ET}coffeeTable",),
    "tv-unit": (f"{ET}tvUnit",),
    "bed": (f"{ET}bed140x190", f"{SC}bed1", f"{ET}bed"),
    "bedside": (f"{ET}bedsideTable", f"{CCBY}bedsideTable", f"{CC0}bedsideTable2"),
    "wardrobe": (f"{ET}wardrobe", f"{CCBY}wardrobe", f"{SC}wardrobe1"),
    "chest": (f"{ET}chest", f"{CCBY}chest"),
    "kitchen-lower": (f"{ET}kitchenCabinet", f"{CC0}lowerCabinet"),
    "kitchen-upper": (f"{ET}kitchenUpperCabinet", f"{CC0}upperCabinet"),
    "cooker": (f"{ET}cooker",),
    "sink": (f"{ET}sink",),
    "fridge": (f"{ET}fridgeFreezer", f"{CC0}largeFridge"),
    "dining-table": (f"{ET}table", f"{ET}squareTable"),
    "dining-chair": (f"{ET}chair2", f"{CC0}chair", f"{SC}chair"),
    "toilet": (f"{ET}toiletUnit", f"{CC0}toiletsUnit", f"{CCBY}modernToilet"),
    "washbasin": (f"{ET}washbasin", f"{CCBY}washbasin_jay_hardy"),
    "bath": (f"{ET}bath", f"{ET}shower", f"{CCBY}bath_jay_hardy"),
    "clutter": (f"{KL}coffee-mug", f"{CCBY}backpack", f"{SC}cardboard-box",
                f"{SC}open-cardboard-box", f"{CC0}littlePlant", f"{CCBY}suitcase"),
    "person": (f"{RL}male01", f"{RL}male02", f"{RL}male03", f"{RL}female01", f"{RL}female02", f"{RL}female03",
               f"{KL}male-01-suit", f"{KL}female-01-casual-clothing"),
}
SHARED = ("door", "door-frame", "window", "office-light", "home-light", "office-chair", "desk", "computer", "filing", "bookcase",
          "locker", "whiteboard", "water-cooler", "bench", "bin", "extinguisher", "radiator", "exit-sign", "sofa",
          "coffee-table", "tv-unit", "bed", "bedside", "wardrobe", "chest", "kitchen-lower", "kitchen-upper", "cooker",
          "sink", "fridge", "dining-table", "dining-chair", "toilet", "washbasin", "bath")

# Surfaces: photographed textures of the application's catalog (library `sweethome3d`), tinted.
WALL_PAINTS = {  # sRGB multipliers of a plaster photo flattened to paint
    "neutral": ((0.97, 0.97, 0.95), (0.93, 0.93, 0.92), (0.95, 0.94, 0.90)),
    "warm": ((0.98, 0.95, 0.88), (0.96, 0.91, 0.82), (0.99, 0.96, 0.91)),
    "cool": ((0.92, 0.95, 0.97), (0.90, 0.93, 0.93), (0.95, 0.96, 0.97)),
    "mixed": ((0.97, 0.97, 0.95), (0.96, 0.92, 0.84), (0.90, 0.94, 0.95)),
}
ACCENT_PAINTS = ((0.20, 0.62, 0.58), (0.56, 0.66, 0.52), (0.80, 0.45, 0.32), (0.28, 0.36, 0.55), (0.88, 0.70, 0.30),
                 (0.66, 0.40, 0.45))
DOOR_COLOURS = ((0.96, 0.96, 0.94), (0.80, 0.78, 0.74), (0.62, 0.46, 0.30))
CARPETS = (("darkBlueTile.jpg", (0.42, 0.44, 0.48), 0.8), ("marbleWall.jpg", (0.48, 0.49, 0.50), 0.9),
           ("darkBlueTile.jpg", (0.50, 0.47, 0.43), 0.7), ("marbleWall.jpg", (0.40, 0.43, 0.50), 0.9))
WOOD_FLOORS = (("woodenFloor.jpg", (1.0, 1.0, 1.0), 1.0), ("oldWoodenFloor.jpg", (0.9, 0.85, 0.8), 0.8))
TILE_FLOORS = (("greyTile.jpg", (0.95, 0.95, 0.95), 1.0), ("beigeTile.jpg", (1.0, 1.0, 1.0), 1.0),
               ("blackAndWhiteTiles.jpg", (1.0, 1.0, 1.0), 0.9))
PICTURES = ("cloudy.jpg", "blueSky.jpg", "grass.jpg", "boxTree.jpg", "pebbles.jpg", "veryCloudy.jpg")
METAL_GREY = (0.62, 0.64, 0.66)
ROOM_FLOORS = {"office": "carpet", "cubicle": "carpet", "corridor": "carpet", "aisle": "carpet", "hallway": "wood",
               "living": "wood", "bedroom": "wood", "kitchen": "tiles", "bath": "tiles"}


@dataclass(frozen=True)
class Finish:
    """A building's schedule: one model per shared role, and the surface materials (name → spec)."""

    models: dict[str, str]
    surfaces: dict[str, ImageMaterial | ColourMaterial]
    accents: tuple[str, ...]  # names of accent paint materials (in `surfaces`)
    door_colours: tuple[str, ...]  # names of door-leaf colour materials: the first is the building's
    hinge: int = 1  # the side of every doorway its door is hung on (+1 or −1 along the wall)

    def model(self, role: str) -> str:
        """The building's model for a shared role."""
        return self.models[role]


def _image(assets, name: str, colour, detail: float, grid: int = 0, repeat: float | None = None,
           grey: bool = False) -> ImageMaterial:
    """A photographed texture of the application's catalog, repeating at its catalog width."""
    tex = next((t for t in assets.libraries[SH3D].textures.values() if t.image.endswith("/" + name)), None)
    if tex is None:
        raise InputError(name, "texture missing from the installed Sweet Home 3D catalog",
                         "reinstall the asset libraries: topobench assets install --force")
    return ImageMaterial(SH3D, tex.image.lstrip("/"), tuple(float(c) for c in colour), detail, grid,
                         repeat or tex.width, grey)


def _pick(rng: np.random.Generator, options):
    return options[int(rng.integers(len(options)))]


def check_roles(assets) -> None:
    """Every candidate model is installed (one line naming the first that is not)."""
    for role, keys in ROLES.items():
        for key in keys:
            lib, _, ident = key.partition(":")
            if lib not in assets.libraries or ident not in assets.libraries[lib].models:
                raise InputError(key, f"finish role {role!r} names a model the installed libraries lack",
                                 "reinstall the asset libraries: topobench assets install --force")


def choose_finish(assets, palette: str, office: bool, seed: int) -> Finish:
    """The schedule of one building, drawn from the candidates with the world's seed."""
    check_roles(assets)
    rng = np.random.default_rng([seed, 77])
    models = {role: _pick(rng, ROLES[role]) for role in SHARED}
    carpet = _pick(rng, CARPETS)
    wood, tiles = _pick(rng, WOOD_FLOORS), _pick(rng, TILE_FLOORS)
    surfaces = {
        "wall": _image(assets, "roughcast.jpg", _pick(rng, WALL_PAINTS[palette]), 0.22, grey=True),
        "ceiling": _image(assets, "roughcast.jpg", (0.97, 0.97, 0.96), 0.18, grid=3 if office else 0,
                          repeat=0.6 if office else None, grey=True),
        "floor-carpet": _image(assets, *carpet, grey=True),
        "floor-wood": _image(assets, *wood),
        "floor-tiles": _image(assets, *tiles),
        "partition": _image(assets, "marbleWall.jpg", (0.66, 0.70, 0.76), 0.35, repeat=0.25, grey=True),
        "skirting": ColourMaterial((0.32, 0.31, 0.30)),
        "metal": ColourMaterial(METAL_GREY),
        "ground": _image(assets, "pavingStone.jpg", (0.9, 0.9, 0.9), 1.0),
        "sky": _image(assets, "cloudy.jpg", (1.0, 1.0, 1.0), 1.0, repeat=12.0),
    }
    n_accents = 2 if palette == "mixed" else 1
    order = rng.permutation(len(ACCENT_PAINTS))[:n_accents]
    accents = []
    for i, k in enumerate(order):
        surfaces[f"accent-{i}"] = _image(assets, "roughcast.jpg", ACCENT_PAINTS[int(k)], 0.22, grey=True)
        accents.append(f"accent-{i}")
    doors = []
    first = int(rng.integers(len(DOOR_COLOURS)))
    for i, colour in enumerate(DOOR_COLOURS[first:] + DOOR_COLOURS[:first]):
        surfaces[f"door-{i}"] = ColourMaterial(colour)
        doors.append(f"door-{i}")
    for i, k in enumerate(order):
        surfaces[f"door-accent-{i}"] = ColourMaterial(ACCENT_PAINTS[int(k)])
        doors.append(f"door-accent-{i}")
    for i, pic in enumerate(PICTURES):
        surfaces[f"picture-{i}"] = _image(assets, pic, (1.0, 1.0, 1.0), 1.0)
    return Finish(models, surfaces, tuple(accents), tuple(doors), 1 if rng.random() < 0.5 else -1)
