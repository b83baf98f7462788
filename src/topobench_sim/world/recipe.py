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
    """Copy the contents of region `source` into region `target` with fidelity f ∈ [0, 1]."""

    source: str
    target: str
    fidelity: float = 1.0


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


_TOP = frozenset({"name", "layout", "size", "seed", "palette", "furniture_density", "rooms", "camera", "twins",
                  "lighting", "unmapped", "style"})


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
    twins = []
    for i, t in enumerate(f.list("twins", [])):
        tf = Fields(t, path, f"twins[{i}]")
        tf.reject_unknown({"source", "target", "fidelity"})
        twins.append(TwinSpec(tf.str("source"), tf.str("target"), tf.float("fidelity", 1.0, minimum=0.0, maximum=1.0)))
    lighting = f.str_list("lighting", ["day", "dusk", "night"], choices=tuple(LIGHTING_PRESETS))
    unmapped = f.str_list("unmapped", [])
    return SceneRecipe(name=f.str("name"), layout=f.choice("layout", LAYOUTS), size=(float(size[0]), float(size[1])),
                       seed=f.int("seed", 0), palette=f.choice("palette", PALETTES, "mixed"),
                       furniture_density=f.float("furniture_density", 0.6, minimum=0.0, maximum=1.0),
                       rooms=f.int("rooms", 6, minimum=2), camera=cam, twins=tuple(twins), lighting=tuple(lighting),
                       unmapped=tuple(unmapped), style=f.choice("style", STYLES, "catalog"))


def load_recipe(path: Path | str) -> SceneRecipe:
    """Read a scene recipe (a YAML path, or the name of a shipped scene)."""
    from topobench_sim.recipes import resolve

    path = resolve("scene", path)
    data = load_yaml(path, "recipe", "scenes/")
    return recipe_from_dict(data, path)
