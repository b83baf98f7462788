"""Scene recipes (`scenes/*.yaml`): frozen dataclasses, loaded with unknown keys rejected."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from topobench_sim.io.fields import Fields, load_yaml
from topobench_sim.render.camera import CameraEffects, camera_effects_from_dict, lens_from_dict
from topobench_sim.render.lens import Lens

LAYOUTS = ("corridor", "office", "apartment")
PALETTES = ("neutral", "warm", "cool", "mixed")
STYLES = ("catalog", "procedural")  # furnished from the asset libraries, or boxes and procedural textures
# Floor to floor of an office building: the CTBUH height calculator's typical office storey (3.9 m;
# 3.1 m for hotels and residences). It must exceed the rooms' 2.6 m plus the slab.
STOREY_HEIGHT_M = 3.9


@dataclass(frozen=True)
class CameraSpec:
    """The robot's camera: image size, height above the floor, its lens (render/lens.py: radial by
    default, at `fov_deg`) and the sensor's effects (render/camera.py: exposure, blur, noise, ...)."""

    width: int = 320
    height: int = 240
    fov_deg: float = 75.0
    height_m: float = 1.3
    lens: Lens | None = None  # None: a radial lens of `fov_deg`
    effects: CameraEffects = field(default_factory=CameraEffects)

    def __post_init__(self) -> None:
        if self.lens is None:
            object.__setattr__(self, "lens", Lens("radial", self.fov_deg))


@dataclass(frozen=True)
class TwinSpec:
    """Copy the contents of region `source` into region `target` with fidelity f ∈ [0, 1] — or, for
    a twin suite, of a run of regions (a tuple: a corridor segment and the rooms off it) into as many
    target regions, copied as one unit: one rigid move, one fidelity whose changes are drawn over
    the whole suite's units."""

    source: str | tuple[str, ...]
    target: str | tuple[str, ...]
    fidelity: float = 1.0

    @property
    def pairs(self) -> tuple[tuple[str, str], ...]:
        """(source region, target region) of every region the twin copies, in order."""
        src = (self.source,) if isinstance(self.source, str) else tuple(self.source)
        dst = (self.target,) if isinstance(self.target, str) else tuple(self.target)
        return tuple(zip(src, dst))


@dataclass(frozen=True)
class SceneRecipe:
    """Everything that determines a world: same recipe and seed, same world."""

    name: str
    layout: str
    size: tuple[float, float]
    seed: int = 0
    palette: str = "mixed"
    furniture_density: float = 0.6
    rooms: int = 6
    camera: CameraSpec = field(default_factory=CameraSpec)
    twins: tuple[TwinSpec, ...] = ()
    lighting: tuple[str, ...] = ("day", "dusk", "night")
    unmapped: tuple[str, ...] = ()  # region-id patterns (fnmatch) that mapping traversals never enter
    style: str = "catalog"
    storeys: int = 1  # floors built to one plan, stacked around a core (world/storeys.py)
    storey_height_m: float = STOREY_HEIGHT_M  # floor to floor
    core: str = ""  # the plan region that becomes the core (lift and stair) when storeys > 1
    storey_fidelity: tuple[float, ...] = ()  # per storey above the ground floor: how alike it is (default 1)

    def fidelity_of_storey(self, k: int) -> float:
        """How alike storey k is to the ground storey (1: the same furniture, finishes and notices)."""
        return 1.0 if k == 0 or not self.storey_fidelity else self.storey_fidelity[k - 1]


_TOP = frozenset({"name", "layout", "size", "seed", "palette", "furniture_density", "rooms", "camera", "twins",
                  "lighting", "unmapped", "style", "storeys", "storey_height_m", "core", "storey_fidelity"})


def _camera(f: Fields, path: str | Path) -> CameraSpec:
    """The `camera:` section: size, height, and the lens and effects (both optional)."""
    cam = CameraSpec()
    if "camera" not in f.data:
        return cam
    c = f.obj("camera")
    c.reject_unknown({"width", "height", "fov_deg", "height_m", "lens", "effects"})
    width, height = c.int("width", cam.width, minimum=16), c.int("height", cam.height, minimum=16)
    fov = c.float("fov_deg", cam.fov_deg, minimum=20.0, maximum=150.0)
    lens_data = c.raw("lens", {})
    if isinstance(lens_data, dict) and "fov_deg" not in lens_data and lens_data.get("kind", "radial") != "fisheye":
        lens_data = {**lens_data, "fov_deg": fov}  # the camera's field of view is the lens's unless it says
    lens = lens_from_dict(lens_data, path, "camera.lens", size=(width, height))
    effects = camera_effects_from_dict(c.raw("effects", {}), path, "camera.effects")
    return CameraSpec(width=width, height=height, fov_deg=lens.fov_deg if lens.kind != "fisheye" else fov,
                      height_m=c.float("height_m", cam.height_m, minimum=0.2, maximum=2.5), lens=lens, effects=effects)


def recipe_from_dict(data: object, path: str | Path) -> SceneRecipe:
    """Validate a parsed recipe."""
    from topobench_sim.world.conditions import LIGHTING_PRESETS

    f = Fields(data, path)
    f.reject_unknown(_TOP)
    size = f.numbers("size", 2)
    if min(size) < 6:
        raise f.error("size", f"expected [x, y] in metres, each at least 6, got {size!r}")
    cam = _camera(f, path)
    twins = tuple(_twin(Fields(t, path, f"twins[{i}]")) for i, t in enumerate(f.list("twins", [])))
    lighting = f.str_list("lighting", ["day", "dusk", "night"], choices=tuple(LIGHTING_PRESETS))
    unmapped = f.str_list("unmapped", [])
    return SceneRecipe(name=f.str("name"), layout=f.choice("layout", LAYOUTS), size=(float(size[0]), float(size[1])),
                       seed=f.int("seed", 0), palette=f.choice("palette", PALETTES, "mixed"),
                       furniture_density=f.float("furniture_density", 0.6, minimum=0.0, maximum=1.0),
                       rooms=f.int("rooms", 6, minimum=2), camera=cam, twins=twins, lighting=tuple(lighting),
                       unmapped=tuple(unmapped), style=f.choice("style", STYLES, "catalog"), **_storeys(f))


def _names(tf: Fields, key: str) -> str | tuple[str, ...]:
    """A twin's `source` or `target`: one region id, or a list of them (a suite)."""
    if isinstance(tf.raw(key), list):
        names = tf.str_list(key)
        if not names:
            raise tf.error(key, "an empty suite", "list the regions to copy")
        if len(set(names)) != len(names):
            raise tf.error(key, "names a region twice", "list each region of a suite once")
        return tuple(names)
    return tf.str(key)


def _twin(tf: Fields) -> TwinSpec:
    """One entry of `twins:`, a region or a suite of regions (same count on both sides, disjoint)."""
    tf.reject_unknown({"source", "target", "fidelity"})
    src, dst = _names(tf, "source"), _names(tf, "target")
    if isinstance(src, str) != isinstance(dst, str) or (not isinstance(src, str) and len(src) != len(dst)):
        count = lambda v: 1 if isinstance(v, str) else len(v)  # noqa: E731
        raise tf.error("target", f"names {count(dst)} region(s) for the {count(src)} of source",
                       "a suite copies the k-th source region into the k-th target region: list as many of each")
    both = set((src,) if isinstance(src, str) else src) & set((dst,) if isinstance(dst, str) else dst)
    if both:
        raise tf.error("target", f"{sorted(both)[0]} is both copied and copied into", "source and target must not overlap")
    return TwinSpec(src, dst, tf.float("fidelity", 1.0, minimum=0.0, maximum=1.0))


def _storeys(f: Fields) -> dict:
    """`storeys`, `storey_height_m`, `core` and `storey_fidelity` (a number, or one per storey above the
    ground floor): a building of several floors built to one plan needs a core to join them."""
    n = f.int("storeys", 1, minimum=1)
    if n == 1:
        for key in ("storey_height_m", "core", "storey_fidelity"):
            if key in f.data:
                raise f.error(key, "only a building of several storeys has it", "set storeys: 2 or more, or leave it out")
        return {}
    core = f.str("core") if "core" in f.data else None
    if core is None:
        raise f.error("core", "missing: storeys are joined through a core (a lift and a stair)",
                      "name the plan region that becomes the core, e.g. core: room-3")
    fid = f.raw("storey_fidelity", 1.0)
    values = fid if isinstance(fid, list) else [fid] * (n - 1)
    if len(values) != n - 1:
        raise f.error("storey_fidelity", f"{len(values)} values for {n - 1} storeys above the ground floor",
                      "give one number for all, or one per storey above the ground floor")
    probe = Fields({str(i): v for i, v in enumerate(values)}, f.file, f"{f.where + ', ' if f.where else ''}field 'storey_fidelity'")
    fids = tuple(probe.float(str(i), minimum=0.0, maximum=1.0) for i in range(n - 1))
    return {"storeys": n, "core": core, "storey_fidelity": fids,
            "storey_height_m": f.float("storey_height_m", STOREY_HEIGHT_M, minimum=2.8, maximum=6.0)}


def load_recipe(path: Path | str) -> SceneRecipe:
    """Read a scene recipe (a YAML path, or the name of a shipped scene)."""
    from topobench_sim.recipes import resolve

    path = resolve("scene", path)
    data = load_yaml(path, "recipe", "scenes/")
    recipe = recipe_from_dict(data, path)
    from topobench_sim.world.plan_checks import check_plan

    check_plan(recipe, path)  # regions the recipe names exist, twins fit, the core fits: one line naming the file
    return recipe
