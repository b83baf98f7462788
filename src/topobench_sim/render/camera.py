"""The robot camera's sensor and image pipeline, applied to every rendered (lens-composed) frame in
traversal order: auto-exposure with lag, motion blur along the step, vignetting, shot and read noise
scaled by the gain, a 12-bit ADC, the sRGB tone curve and JPEG compression. Every random draw comes
from (seed, frame index): same seed, same bytes, whatever the thread count or the wall clock.

The rendered sRGB image is taken as the scene's radiance: linearised, it is what the sensor would
record at the reference exposure (`reference_shutter_s`, gain 1). Vignetting is applied before the
noise because it is optical: the corners receive less light, so they are relatively noisier, as on a
real sensor. Defaults and their sources are in docs/camera.md.
"""

from __future__ import annotations

import functools
import math
from dataclasses import asdict, dataclass, fields
from pathlib import Path

import numpy as np

from topobench_sim.render.lens import (EUROC_K1, EUROC_K2, FOV_RANGE, LENS_KINDS, Lens, centre_focal_px, coverage,
                                       lens_intrinsics, ray_angles, views)

ADC_MAX = 4095  # a 12-bit converter
MAX_BLUR_SAMPLES = 24
METER_STEP = 4
_NOISE_TAG = 0x6E6F6973


def srgb_to_linear(v: np.ndarray) -> np.ndarray:
    """The sRGB decoding curve (IEC 61966-2-1) on values in [0, 1]."""
    v = np.asarray(v, dtype=np.float64)
    return np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4)


def linear_to_srgb(v: np.ndarray) -> np.ndarray:
    """The sRGB encoding curve (IEC 61966-2-1) on linear values in [0, 1]."""
    v = np.clip(np.asarray(v, dtype=np.float64), 0.0, 1.0)
    return np.where(v <= 0.0031308, 12.92 * v, 1.055 * v ** (1 / 2.4) - 0.055)


@functools.cache
def _luts() -> tuple[np.ndarray, np.ndarray]:
    """8-bit sRGB → linear float32, and the 12-bit ADC's linear codes → 8-bit sRGB."""
    return (srgb_to_linear(np.arange(256) / 255).astype(np.float32),
            np.rint(255 * linear_to_srgb(np.arange(ADC_MAX + 1) / ADC_MAX)).astype(np.uint8))


@dataclass(frozen=True)
class CameraEffects:
    """Every knob of the camera model, with its default (sources in docs/camera.md).

    Auto-exposure: `exposure_target` is the centre-weighted mean the camera aims at, in linear light;
    it moves its (log) exposure towards it with time constant `exposure_time_constant_s`, shutter
    first (up to `shutter_max_s`), then gain (up to `gain_max`); `auto_exposure: false` holds the
    reference exposure. Motion blur: the motion of the step while the shutter is open, scene depth
    taken as `blur_depth_m`. Noise: shot noise of `full_well_e` electrons at full scale and
    `read_noise_e` of read noise, both amplified by the gain. `vignetting`: 0 none, 1 the full cos⁴
    falloff. `jpeg_quality`: 1–100, 0 no compression."""

    auto_exposure: bool = True
    exposure_target: float = 0.18
    exposure_time_constant_s: float = 0.5
    reference_shutter_s: float = 0.010
    shutter_min_s: float = 0.0001
    shutter_max_s: float = 1 / 30
    gain_max: float = 16.0
    motion_blur: bool = True
    blur_depth_m: float = 3.0
    noise: bool = True
    full_well_e: float = 6000.0
    read_noise_e: float = 3.0
    vignetting: float = 0.4
    jpeg_quality: int = 80

    def __post_init__(self) -> None:
        for name, (lo, hi) in EFFECT_BOUNDS.items():
            value = getattr(self, name)
            if not (lo is None or value >= lo) or not (hi is None or value <= hi):
                raise ValueError(f"{name} must be in [{lo}, {hi}], got {value}")
        if self.shutter_min_s > self.shutter_max_s:
            raise ValueError(f"shutter_min_s {self.shutter_min_s} exceeds shutter_max_s {self.shutter_max_s}")

    @classmethod
    def off(cls) -> "CameraEffects":
        """No effect at all: the pipeline returns the rendered image unchanged."""
        return cls(auto_exposure=False, motion_blur=False, noise=False, vignetting=0.0, jpeg_quality=0)


EFFECT_BOUNDS: dict[str, tuple[float | None, float | None]] = {
    "exposure_target": (0.01, 0.9), "exposure_time_constant_s": (0.0, 60.0), "reference_shutter_s": (1e-6, 1.0),
    "shutter_min_s": (1e-6, 1.0), "shutter_max_s": (1e-6, 1.0), "gain_max": (1.0, 1024.0), "blur_depth_m": (0.1, 100.0),
    "full_well_e": (10.0, 1e7), "read_noise_e": (0.0, 1000.0), "vignetting": (0.0, 1.0), "jpeg_quality": (0, 100)}


@dataclass(frozen=True)
class Exposure:
    """The exposure of one frame: shutter time and gain; `value` is relative to the reference exposure."""

    shutter_s: float
    gain: float
    value: float


def exposure_for(effects: CameraEffects, value: float) -> Exposure:
    """The shutter and gain that give a relative exposure `value`, held within the camera's limits:
    shutter first (less noise), gain only once the shutter is at its longest."""
    ref = effects.reference_shutter_s
    lo, hi = effects.shutter_min_s / ref, effects.shutter_max_s / ref * effects.gain_max
    value = min(max(value, lo), hi)
    shutter = min(max(value * ref, effects.shutter_min_s), effects.shutter_max_s)
    gain = min(max(value * ref / shutter, 1.0), effects.gain_max)
    return Exposure(shutter, gain, shutter / ref * gain)


def metering_weights(lens: Lens, width: int, height: int) -> np.ndarray:
    """(H, W) weights summing to 1: a Gaussian centred on the image (σ = 0.3 of its width and height),
    zero outside the fisheye circle, the centre-weighted average real cameras meter."""
    x = (np.arange(width) + 0.5) / width - 0.5
    y = (np.arange(height) + 0.5) / height - 0.5
    g = np.exp(-0.5 * (y[:, None] ** 2 + x[None, :] ** 2) / 0.3 ** 2) * coverage(lens, width, height)
    return (g / g.sum()).astype(np.float32)


def motion_blur(linear: np.ndarray, motion: tuple[float, float, float], dt: float, shutter_s: float,
                focal_px: float, depth_m: float) -> np.ndarray:
    """The blur a shutter open for `shutter_s` records while the robot moves `motion` = (forward m,
    left m, yaw rad) in `dt` s at constant speed, the image being the one at the shutter's close:
    forward motion zooms about the image centre (scene depth `depth_m`), yaw and sideways motion
    shift the image horizontally. The average of warped copies, at most a pixel apart."""
    import cv2

    forward, left, yaw = motion
    if dt <= 0 or shutter_s <= 0:
        return linear
    share = shutter_s / dt
    shift = focal_px * (yaw * share + left * share / depth_m)  # px: content moves right as the camera turns left
    zoom = forward * share / depth_m  # earlier in the exposure the camera was further back: the scene smaller
    h, w = linear.shape[:2]
    extent = max(abs(shift), abs(zoom) * math.hypot(w / 2, h / 2))
    if extent < 0.25:
        return linear
    n = min(MAX_BLUR_SAMPLES, math.ceil(extent) + 1)
    cx, cy = w / 2 - 0.5, h / 2 - 0.5
    acc = np.zeros_like(linear)
    for tau in np.linspace(0.0, 1.0, n):
        s = 1 + zoom * tau
        m = np.array([[s, 0.0, cx * (1 - s) + shift * tau], [0.0, s, cy * (1 - s)]])
        acc += cv2.warpAffine(linear, m, (w, h), flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP,
                              borderMode=cv2.BORDER_REPLICATE)
    return acc / n


def noise_variance(signal: np.ndarray, gain: float, effects: CameraEffects) -> np.ndarray:
    """Variance of the sensor's output (full scale 1) at `signal` and `gain`: shot noise of the
    electrons collected (signal·full_well/gain of them, Poisson) plus read noise, both amplified by
    the gain — the Poisson–Gaussian model: signal·gain/full_well + (read·gain/full_well)²."""
    return signal * (gain / effects.full_well_e) + (effects.read_noise_e * gain / effects.full_well_e) ** 2


def frame_rng(seed: int, frame: int) -> np.random.Generator:
    """The generator of one frame's random draws, from (seed, frame) alone."""
    return np.random.default_rng([seed % 2 ** 64, frame % 2 ** 64, _NOISE_TAG])


class CameraPipeline:
    """One camera along one traversal: call `process` on its frames in order (the exposure lags).
    `exposure` is the last frame's shutter and gain."""

    def __init__(self, effects: CameraEffects, lens: Lens, width: int, height: int, seed: int) -> None:
        self.effects, self.lens, self.width, self.height, self.seed = effects, lens, int(width), int(height), int(seed)
        views(lens, self.width, self.height)  # refuses a lens that folds over at this size
        falloff = 1 - effects.vignetting * (1 - np.cos(ray_angles(lens, self.width, self.height)) ** 4)
        self._vignette = (falloff * (coverage(lens, self.width, self.height) > 0)).astype(np.float32)[..., None]
        # The meter reads every 4th pixel of each 4th row, as cameras meter a coarse grid.
        weights = metering_weights(lens, self.width, self.height)[::METER_STEP, ::METER_STEP]
        self._weights = (weights / weights.sum())[..., None] * self._vignette[::METER_STEP, ::METER_STEP] / 3
        self._focal = centre_focal_px(lens, self.width, self.height)
        self._log_value: float | None = None
        self.exposure: Exposure | None = None

    def _expose(self, linear: np.ndarray, dt: float) -> Exposure:
        e = self.effects
        if not e.auto_exposure:
            return exposure_for(e, 1.0)
        mean = float(np.sum(self._weights * linear[::METER_STEP, ::METER_STEP]))
        wanted = exposure_for(e, e.exposure_target / mean if mean > 0 else math.inf).value
        if self._log_value is None:  # the first frame starts settled
            self._log_value = math.log(wanted)
        else:
            a = 1.0 if e.exposure_time_constant_s == 0 else 1 - math.exp(-max(dt, 0.0) / e.exposure_time_constant_s)
            self._log_value += a * (math.log(wanted) - self._log_value)
        return exposure_for(e, math.exp(self._log_value))

    def process(self, image: np.ndarray, frame: int, motion: tuple[float, float, float], dt: float) -> np.ndarray:
        """The camera's uint8 RGB image of one rendered frame. `image`: uint8 RGB as rendered (sRGB, the
        composed lens output); `frame`: its index in the traversal (seeds its noise); `motion`: (forward
        m, left m, yaw rad) since the previous frame, (0, 0, 0) for the first; `dt`: seconds since it."""
        import cv2

        if image.shape != (self.height, self.width, 3) or image.dtype != np.uint8:
            raise ValueError(f"expected a uint8 ({self.height}, {self.width}, 3) image, got {image.dtype} {image.shape}")
        to_linear, to_srgb = _luts()
        e = self.effects
        linear = cv2.LUT(np.ascontiguousarray(image), to_linear)
        self.exposure = exp = self._expose(linear, dt)
        if e.motion_blur:
            linear = motion_blur(linear, motion, dt, exp.shutter_s, self._focal, e.blur_depth_m)
        signal = linear * self._vignette
        signal *= np.float32(exp.value)
        np.minimum(signal, 1.0, out=signal)  # the well saturates
        if e.noise:
            z = frame_rng(self.seed, frame).standard_normal(signal.shape, dtype=np.float32)
            sd = noise_variance(signal, exp.gain, e)
            z *= np.sqrt(sd, out=sd)
            signal += z
        np.clip(signal, 0.0, 1.0, out=signal)
        signal *= ADC_MAX
        signal += 0.5
        out = np.take(to_srgb, signal.astype(np.uint16))  # the 12-bit ADC's codes through the tone curve
        if e.jpeg_quality:
            ok, data = cv2.imencode(".jpg", out[:, :, ::-1], [cv2.IMWRITE_JPEG_QUALITY, e.jpeg_quality])
            out = cv2.imdecode(data, cv2.IMREAD_COLOR)[:, :, ::-1]
        return np.ascontiguousarray(out)

    def describe(self) -> dict:
        """What meta.json records of the camera: the lens (model, parameters, intrinsics to undistort
        with), every effect parameter, and the seed."""
        e = self.effects
        stages = [name for name, on in (("auto-exposure", e.auto_exposure), ("motion blur", e.motion_blur),
                                        ("vignetting", e.vignetting > 0), ("noise", e.noise), ("12-bit ADC", True),
                                        ("sRGB", True), ("JPEG", e.jpeg_quality > 0)) if on]
        return {"lens": lens_intrinsics(self.lens, self.width, self.height), "effects": asdict(e),
                "stages": stages, "seed": self.seed}


def camera_effects_from_dict(data: object, path: str | Path, where: str = "camera: effects") -> CameraEffects:
    """The `effects:` of a scene recipe's `camera:` section: a mapping of CameraEffects fields (unknown
    keys rejected; absent ones take the defaults), or `none` (also `off`, `false`, null) for no effect."""
    from topobench_sim.io.fields import Fields

    if data is None or data is False or (isinstance(data, str) and data.lower() in ("none", "off")):
        return CameraEffects.off()
    f = Fields(data, path, where)
    names = {fd.name for fd in fields(CameraEffects)}
    f.reject_unknown(names)
    base, values = CameraEffects(), {}
    for name in sorted(names & set(f.data)):
        default = getattr(base, name)
        lo, hi = EFFECT_BOUNDS.get(name, (None, None))
        if isinstance(default, bool):
            if not isinstance(f.data[name], bool):
                raise f.error(name, f"expected true or false, got {f.data[name]!r}")
            values[name] = f.data[name]
        elif isinstance(default, int):
            values[name] = f.int(name, minimum=lo)
            if hi is not None and values[name] > hi:
                raise f.error(name, f"must be at most {hi}, got {values[name]}")
        else:
            values[name] = f.float(name, minimum=lo, maximum=hi)
    try:
        return CameraEffects(**values)
    except ValueError as exc:
        raise f.error(None, str(exc)) from None


def lens_from_dict(data: object, path: str | Path, where: str = "camera: lens",
                   size: tuple[int, int] | None = None) -> Lens:
    """The `lens:` of a scene recipe's `camera:` section: `kind` (pinhole, radial, fisheye; default
    radial), `fov_deg`, and `k1`, `k2` (radial) or `circle` (fisheye). A radial lens that folds over
    before the image corner is refused, at `size` = (width, height) when given, else at a square image."""
    from topobench_sim.io.fields import Fields

    f = Fields(data, path, where)
    f.reject_unknown({"kind", "fov_deg", "k1", "k2", "circle"})
    kind = f.choice("kind", LENS_KINDS, "radial")
    only = {"k1": "radial", "k2": "radial", "circle": "fisheye"}
    for key, owner in only.items():
        if key in f.data and kind != owner:
            raise f.error(key, f"applies to the {owner} lens only", f"drop it or use kind: {owner}")
    lo, hi = FOV_RANGE[kind]
    lens = Lens(kind=kind, fov_deg=f.float("fov_deg", 75.0 if kind != "fisheye" else 180.0, minimum=lo, maximum=hi),
                k1=f.float("k1", EUROC_K1), k2=f.float("k2", EUROC_K2),
                circle=f.float("circle", 1.0, minimum=0.1, maximum=4.0))
    width, height = size or (100, 100)
    try:
        views(lens, width, height)
    except ValueError as exc:
        raise f.error("k1", str(exc)) from None
    return lens
