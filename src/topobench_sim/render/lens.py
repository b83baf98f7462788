"""Lens projections of the robot camera: pinhole, Brown–Conrady radial distortion and the equidistant
fisheye, each as the pinhole views a renderer draws and one cv2.remap table that composes them into
the output frame (cached per lens and image size).

Conventions. The robot camera frame is (forward, left, up), z up in the world, the camera looking along
the robot's heading. A view is a pinhole camera turned from it by `yaw_offset_rad` about the up axis
(positive to the left), then by `pitch_offset_rad` about the view's left axis (positive up), never
rolled; its image has square pixels and the principal point at its centre. Continuous pixel
coordinates put pixel (row i, column j) at (j + 0.5, i + 0.5), so the centre of a W×H image is
(W/2, H/2); `lens_intrinsics` reports OpenCV's convention instead (pixel centres at integers).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

import topobench_sim.exact as exact

LENS_KINDS: tuple[str, ...] = ("pinhole", "radial", "fisheye")

# Brown–Conrady k1, k2 of cam0 of the EuRoC MAV dataset (a wide-angle MT9V034 robot camera, 752×480;
# Burri et al., "The EuRoC micro aerial vehicle datasets", IJRR 35(10), 2016: k1 −0.28340811,
# k2 0.07395907, p1 0.00019359, p2 1.76187114e-05 in its sensor.yaml). Tangential terms are dropped.
EUROC_K1 = -0.28340811
EUROC_K2 = 0.07395907
FOV_RANGE = {"pinhole": (20.0, 150.0), "radial": (20.0, 150.0), "fisheye": (20.0, 200.0)}
_FACES = (("front", 0.0, 0.0), ("left", math.pi / 2, 0.0), ("right", -math.pi / 2, 0.0),
          ("up", 0.0, math.pi / 2), ("down", 0.0, -math.pi / 2), ("back", math.pi, 0.0))
_OUTSIDE = -16.0  # a remap coordinate far outside every view: samples the black border


@dataclass(frozen=True)
class Lens:
    """A lens model. `fov_deg`: the output's horizontal field of view, edge to edge (pinhole, radial),
    or the full field of view of the fisheye's image circle (up to 200°). `k1`, `k2`: Brown–Conrady
    radial terms (radial only; default the EuRoC camera's). `circle`: the fisheye circle's diameter as
    a share of the image height (1.0 touches top and bottom). Parameters a kind does not use are reset
    (k1 = k2 = 0 unless radial, circle = 1 unless fisheye), so equal lenses compare equal."""

    kind: str = "radial"
    fov_deg: float = 75.0
    k1: float = EUROC_K1
    k2: float = EUROC_K2
    circle: float = 1.0

    def __post_init__(self) -> None:
        for name in ("fov_deg", "k1", "k2", "circle"):
            object.__setattr__(self, name, float(getattr(self, name)))
        if self.kind not in LENS_KINDS:
            raise ValueError(f"lens kind {self.kind!r} is not one of {', '.join(LENS_KINDS)}")
        lo, hi = FOV_RANGE[self.kind]
        if not lo <= self.fov_deg <= hi:
            raise ValueError(f"a {self.kind} lens's fov_deg must be in [{lo:g}, {hi:g}], got {self.fov_deg:g}")
        if not 0.1 <= self.circle <= 4.0:
            raise ValueError(f"circle must be in [0.1, 4], got {self.circle:g}")
        if self.kind != "radial":
            object.__setattr__(self, "k1", 0.0)
            object.__setattr__(self, "k2", 0.0)
        if self.kind != "fisheye":
            object.__setattr__(self, "circle", 1.0)


@dataclass(frozen=True)
class View:
    """One pinhole image the renderer draws for an output frame, relative to the robot camera."""

    name: str
    yaw_offset_rad: float
    pitch_offset_rad: float
    fov_deg: float
    width: int
    height: int

    @property
    def focal_px(self) -> float:
        """The focal length in pixels (square pixels): (width / 2) / tan(fov / 2)."""
        return (self.width / 2) / math.tan(math.radians(self.fov_deg) / 2)

    def axes(self) -> np.ndarray:
        """(3, 3): rows are the view's forward, left and up axes in the robot camera frame."""
        cy, sy, cp, sp = math.cos(self.yaw_offset_rad), math.sin(self.yaw_offset_rad), \
            math.cos(self.pitch_offset_rad), math.sin(self.pitch_offset_rad)
        return np.array([[cp * cy, cp * sy, sp], [-sy, cy, 0.0], [-sp * cy, -sp * sy, cp]])


def camera_axes(yaw: float, pitch: float = 0.0) -> np.ndarray:
    """(3, 3) whose columns are the robot camera's forward, left and up axes in the z-up world, for a
    camera heading `yaw` and pitched by `pitch` about its left axis (positive up; rad)."""
    c, s = math.cos(yaw), math.sin(yaw)
    turn = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    if not pitch:
        return turn
    cp, sp = math.cos(pitch), math.sin(pitch)
    return exact.matmul(turn, np.array([[cp, 0.0, -sp], [0.0, 1.0, 0.0], [sp, 0.0, cp]]))


def view_pose(view: View, x: float, y: float, z: float, yaw: float, pitch: float = 0.0) -> np.ndarray:
    """The 4×4 OpenGL camera-to-world pose (looking along −z, y up) of `view` for a robot camera at
    (x, y, z) heading `yaw` and pitched by `pitch` (rad, positive up; the whole camera, views and all,
    turns about its left axis) in the z-up world; the front view's is the robot camera's own."""
    forward, left, up = exact.matmul(camera_axes(yaw, pitch), view.axes().T).T  # each of the view's axes in the world
    pose = np.eye(4)
    pose[:3, 0], pose[:3, 1], pose[:3, 2], pose[:3, 3] = -left, up, -forward, (x, y, z)
    return pose


def view_rays(view: View) -> np.ndarray:
    """(height, width, 3) unit rays of a view's pixel centres in the robot camera frame (forward, left,
    up): what an analytic scene needs to be drawn into the view without a renderer."""
    f = view.focal_px
    x, y = np.meshgrid((np.arange(view.width) + 0.5 - view.width / 2) / f,
                       (np.arange(view.height) + 0.5 - view.height / 2) / f)
    rays = exact.matmul(np.stack([np.ones_like(x), -x, -y], axis=-1), view.axes())
    return rays / np.linalg.norm(rays, axis=-1, keepdims=True)


@dataclass(frozen=True)
class _Table:
    views: tuple[View, ...]
    map_x: np.ndarray | None  # float32 (H, W) into the views stacked top to bottom; None: the identity
    map_y: np.ndarray | None
    coverage: np.ndarray      # float32 (H, W): 1 inside the image circle, 0 outside, a partial edge pixel between
    angle: np.ndarray         # float64 (H, W): each output pixel's angle from the optical axis (rad)
    focal_px: float           # pixels per radian at the image centre


def _pixel_grid(width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    u = np.arange(width) + 0.5 - width / 2
    v = np.arange(height) + 0.5 - height / 2
    return np.meshgrid(u, v)


def radial_focal(lens: Lens, width: int) -> float:
    """fx of a radial (or pinhole) lens: the focal length whose distorted image edge is at fov / 2."""
    t = math.tan(math.radians(lens.fov_deg) / 2)
    return (width / 2) / (t * (1 + lens.k1 * t * t + lens.k2 * t ** 4))


def distort_radius(r: np.ndarray, k1: float, k2: float) -> np.ndarray:
    """Brown–Conrady: the distorted normalised radius of an undistorted one, r (1 + k1 r² + k2 r⁴)."""
    r2 = r * r
    return r * (1 + k1 * r2 + k2 * r2 * r2)


def undistort_radius(rd: np.ndarray, k1: float, k2: float) -> np.ndarray:
    """The undistorted normalised radius of distorted ones (the inverse of `distort_radius` on its
    monotonic part); ValueError where the model folds over before reaching `rd`."""
    grid = np.linspace(0.0, 12.0, 24001)
    slope = 1 + 3 * k1 * grid ** 2 + 5 * k2 * grid ** 4
    folds = np.nonzero(slope <= 0)[0]
    end = folds[0] if len(folds) else len(grid)
    grid, dist = grid[:end], distort_radius(grid[:end], k1, k2)
    if np.max(rd, initial=0.0) >= dist[-1]:
        raise ValueError(f"k1 {k1:g}, k2 {k2:g} fold the image over before its corner "
                         f"(distorted radius {np.max(rd):.3f} ≥ {dist[-1]:.3f}): use a milder distortion or a smaller fov")
    r = np.interp(rd, dist, grid)
    for _ in range(3):  # Newton polish of the piecewise-linear start
        r = r - (distort_radius(r, k1, k2) - rd) / (1 + 3 * k1 * r * r + 5 * k2 * r ** 4)
    return r


def _pinhole_table(lens: Lens, width: int, height: int) -> _Table:
    f = (width / 2) / math.tan(math.radians(lens.fov_deg) / 2)
    u, v = _pixel_grid(width, height)
    view = View("front", 0.0, 0.0, lens.fov_deg, width, height)
    return _Table((view,), None, None, np.ones((height, width), np.float32), np.arctan(np.hypot(u, v) / f), f)


def _radial_table(lens: Lens, width: int, height: int) -> _Table:
    fx = radial_focal(lens, width)
    u, v = _pixel_grid(width, height)
    xd, yd = u / fx, v / fx
    rd = np.hypot(xd, yd)
    ru = undistort_radius(rd, lens.k1, lens.k2)
    scale = np.divide(ru, rd, out=np.ones_like(rd), where=rd > 0)
    xu, yu = xd * scale, yd * scale
    # Just wide enough: every sample at least one pixel inside the view, so bilinear taps stay in it.
    w_s = 2 * math.ceil(fx * np.max(np.abs(xu)) + 1)
    h_s = 2 * math.ceil(fx * np.max(np.abs(yu)) + 1)
    view = View("front", 0.0, 0.0, math.degrees(2 * math.atan((w_s / 2) / fx)), w_s, h_s)
    map_x = (w_s / 2 + fx * xu - 0.5).astype(np.float32)
    map_y = (h_s / 2 + fx * yu - 0.5).astype(np.float32)
    return _Table((view,), map_x, map_y, np.ones((height, width), np.float32), np.arctan(ru), fx)


def fisheye_focal(lens: Lens, height: int) -> float:
    """f of the equidistant fisheye (r = f·θ, pixels per radian): the circle's radius over half its fov."""
    return (lens.circle * height / 2) / (math.radians(lens.fov_deg) / 2)


def _fisheye_table(lens: Lens, width: int, height: int) -> _Table:  # long: one projection, end to end
    f = fisheye_focal(lens, height)
    radius = lens.circle * height / 2
    u, v = _pixel_grid(width, height)
    r = np.hypot(u, v)
    coverage = np.clip(radius - r + 0.5, 0.0, 1.0).astype(np.float32)  # the circle's edge pixels partly lit
    theta = np.minimum(r / f, math.radians(lens.fov_deg) / 2)
    s = np.sin(theta) / np.where(r > 0, r, 1.0)
    dirs = np.stack([np.cos(theta), -u * s, -v * s], axis=-1)  # (forward, left, up) of each pixel's ray
    inside = coverage > 0
    # Each ray is drawn by the cube face it points at most (the major axis); faces nobody needs are left out.
    candidates = [View(n, y, p, 90.0, 1, 1) for n, y, p in _FACES]
    dots = np.stack([exact.matmul(dirs, c.axes()[0]) for c in candidates], axis=-1)
    face = np.argmax(dots, axis=-1)
    used = [k for k in range(len(candidates)) if np.any(inside & (face == k))]
    n = math.ceil(2 * f)  # face pixels per radian at its centre = n / 2 = the fisheye's f: no blur at the centre
    size = n + 2          # plus one pixel on each side, so bilinear taps at the seams stay on the face
    fov = math.degrees(2 * math.atan((n / 2 + 1) / (n / 2)))
    views = tuple(View(candidates[k].name, candidates[k].yaw_offset_rad, candidates[k].pitch_offset_rad, fov, size, size)
                  for k in used)
    map_x = np.full((height, width), _OUTSIDE, np.float32)
    map_y = np.full((height, width), _OUTSIDE, np.float32)
    for slot, k in enumerate(used):
        sel = inside & (face == k)
        fwd, left, up = exact.matmul(dirs[sel], candidates[k].axes().T).T
        map_x[sel] = size / 2 - (n / 2) * left / fwd - 0.5
        map_y[sel] = slot * size + size / 2 - (n / 2) * up / fwd - 0.5
    return _Table(views, map_x, map_y, coverage, theta, f)


@functools.lru_cache(maxsize=16)
def _table(lens: Lens, width: int, height: int) -> _Table:
    if width < 2 or height < 2:
        raise ValueError(f"image size {width}×{height} is too small")
    make = {"pinhole": _pinhole_table, "radial": _radial_table, "fisheye": _fisheye_table}[lens.kind]
    table = make(lens, width, height)
    for a in (table.map_x, table.map_y, table.coverage, table.angle):
        if a is not None:
            a.flags.writeable = False
    return table


def views(lens: Lens, width: int, height: int) -> tuple[View, ...]:
    """The pinhole views the renderer draws for one width×height output frame, in the order `compose`
    takes their images: pinhole, one view equal to the output; radial, one view just wide enough that
    the distorted output has no holes, at the output's sampling at the centre; fisheye, the cube faces
    its circle needs (front, left, right, up, down; the back face only for rays past 125° from the
    axis, which no fov up to 200° has), square, at 2f pixels across 90° (f: the fisheye's pixels per
    radian) plus a one-pixel border."""
    return _table(lens, width, height).views


def compose(lens: Lens, images, width: int, height: int) -> np.ndarray:
    """The width×height uint8 RGB output frame from the views' images (bilinear; black outside the
    fisheye circle, its edge pixels partly covered). The inputs are not changed."""
    import cv2

    table = _table(lens, width, height)
    images = list(images)
    if len(images) != len(table.views):
        raise ValueError(f"{len(images)} images for {len(table.views)} views")
    for img, view in zip(images, table.views):
        if img.shape != (view.height, view.width, 3) or img.dtype != np.uint8:
            raise ValueError(f"view {view.name} needs a uint8 ({view.height}, {view.width}, 3) image, "
                             f"got {img.dtype} {img.shape}")
    if table.map_x is None:
        return images[0].copy()
    atlas = images[0] if len(images) == 1 else np.concatenate(images, axis=0)
    out = cv2.remap(atlas, table.map_x, table.map_y, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=0)
    edge = (table.coverage > 0) & (table.coverage < 1)
    out[edge] = np.rint(out[edge] * table.coverage[edge][:, None]).astype(np.uint8)
    return out


def coverage(lens: Lens, width: int, height: int) -> np.ndarray:
    """(H, W) float32, read-only: the share of each output pixel inside the image (1 but at the fisheye circle)."""
    return _table(lens, width, height).coverage


def ray_angles(lens: Lens, width: int, height: int) -> np.ndarray:
    """(H, W) read-only: the angle (rad) between each output pixel's ray and the optical axis."""
    return _table(lens, width, height).angle


def centre_focal_px(lens: Lens, width: int, height: int) -> float:
    """Pixels per radian at the image centre (the scale of small motions there)."""
    return _table(lens, width, height).focal_px


def lens_intrinsics(lens: Lens, width: int, height: int) -> dict:
    """What meta.json records of the lens, enough to undistort: the model and its parameters, with the
    principal point in OpenCV's convention (pixel centres at integers) and the OpenCV call that inverts it."""
    _table(lens, width, height)  # refuses a lens that folds over at this size
    cx, cy = width / 2 - 0.5, height / 2 - 0.5
    out = {"model": lens.kind, "width": width, "height": height, "fov_deg": lens.fov_deg}
    if lens.kind == "fisheye":
        f = fisheye_focal(lens, height)
        return {**out, "projection": "equidistant, r = f·θ", "f": f, "cx": cx, "cy": cy, "circle": lens.circle,
                "circle_diameter_px": lens.circle * height,
                "opencv": "cv2.fisheye with K = [[f, 0, cx], [0, f, cy], [0, 0, 1]] and D = (0, 0, 0, 0)"}
    f = radial_focal(lens, width) if lens.kind == "radial" else (width / 2) / math.tan(math.radians(lens.fov_deg) / 2)
    out = {**out, "fx": f, "fy": f, "cx": cx, "cy": cy}
    if lens.kind == "radial":
        return {**out, "projection": "Brown–Conrady", "k1": lens.k1, "k2": lens.k2, "p1": 0.0, "p2": 0.0, "k3": 0.0,
                "opencv": "cv2.undistort(image, K, (k1, k2, 0, 0, 0))"}
    return {**out, "projection": "pinhole"}

