"""Lens projections, checked on analytic scenes drawn here: every view image is computed from the
direction of each of its pixels' rays, so where a direction must land in the output is known exactly
(r = f·θ for the fisheye; OpenCV's own projection for the radial lens)."""

import math
from pathlib import Path

import cv2
import numpy as np
import pytest

from topobench_sim.render.lens import (EUROC_K1, EUROC_K2, Lens, compose, coverage, lens_intrinsics, radial_focal,
                                       ray_angles, undistort_radius, views)

W, H = 320, 240


def _view_rays(view) -> np.ndarray:
    """(h, w, 3) unit rays of a view's pixels in the robot camera frame (forward, left, up)."""
    f = view.focal_px
    u = (np.arange(view.width) + 0.5 - view.width / 2) / f
    v = (np.arange(view.height) + 0.5 - view.height / 2) / f
    x, y = np.meshgrid(u, v)
    local = np.stack([np.ones_like(x), -x, -y], axis=-1)
    rays = local @ view.axes()
    return rays / np.linalg.norm(rays, axis=-1, keepdims=True)


def _draw(lens, scene) -> list[np.ndarray]:
    """Each view's image of `scene` (rays (..., 3) → RGB floats in [0, 255])."""
    return [np.clip(np.rint(scene(_view_rays(v))), 0, 255).astype(np.uint8) for v in views(lens, W, H)]


def _direction(theta_deg: float, phi_deg: float) -> np.ndarray:
    """A ray θ from the optical axis; φ measured in the image from its right (0°) towards its top (90°)."""
    t, p = math.radians(theta_deg), math.radians(phi_deg)
    return np.array([math.cos(t), -math.sin(t) * math.cos(p), math.sin(t) * math.sin(p)])


def _blobs(dirs, sigma_deg=1.5):
    def scene(rays):
        out = np.zeros(rays.shape[:-1])
        for d in dirs:
            ang = np.arccos(np.clip(rays @ d, -1, 1))
            out += 255 * np.exp(-0.5 * (ang / math.radians(sigma_deg)) ** 2)
        return np.repeat(out[..., None], 3, axis=-1)
    return scene


def _centroid(img: np.ndarray, near: tuple[float, float], half: int = 12) -> tuple[float, float]:
    """Intensity centroid (continuous pixel coordinates) of the blob around `near`."""
    x0, y0 = int(near[0]), int(near[1])
    g = img[max(0, y0 - half):y0 + half, max(0, x0 - half):x0 + half, 0].astype(float)
    ys, xs = np.mgrid[max(0, y0 - half):max(0, y0 - half) + g.shape[0], max(0, x0 - half):max(0, x0 - half) + g.shape[1]]
    return float((g * (xs + 0.5)).sum() / g.sum()), float((g * (ys + 0.5)).sum() / g.sum())


def test_a_pinhole_lens_is_one_view_equal_to_the_output_and_composes_to_itself():
    lens = Lens("pinhole", 75)
    (view,) = views(lens, W, H)
    assert (view.width, view.height, view.fov_deg, view.yaw_offset_rad, view.pitch_offset_rad) == (W, H, 75, 0, 0)
    img = np.random.default_rng(0).integers(0, 256, (H, W, 3), dtype=np.uint8)
    out = compose(lens, [img], W, H)
    assert np.array_equal(out, img) and out is not img


def test_radial_without_distortion_is_the_identity_through_the_remap():
    lens = Lens("radial", 75, k1=0.0, k2=0.0)
    (view,) = views(lens, W, H)
    assert (view.width, view.height) == (W + 2, H + 2)  # one pixel of border for the bilinear taps
    wide = np.random.default_rng(1).integers(0, 256, (H + 2, W + 2, 3), dtype=np.uint8)
    assert np.array_equal(compose(lens, [wide], W, H), wide[1:-1, 1:-1])


def test_radial_lens_lands_where_opencv_projects_and_has_no_holes():
    lens = Lens()  # radial, 75°, the EuRoC camera's k1, k2
    assert (lens.k1, lens.k2) == (EUROC_K1, EUROC_K2)
    fx = radial_focal(lens, W)
    # The field of view is the output's, edge to edge: the image edge's ray is fov / 2 off the axis.
    assert math.isclose(math.atan(undistort_radius(np.array([W / 2 / fx]), lens.k1, lens.k2)[0]),
                        math.radians(37.5), rel_tol=1e-9)
    dirs = [_direction(t, p) for t, p in [(0, 0), (20, 30), (35, 180), (22, 250), (33, 150)]]
    out = compose(lens, _draw(lens, _blobs(dirs, sigma_deg=0.8)), W, H)
    k = np.array([[fx, 0, W / 2 - 0.5], [0, fx, H / 2 - 0.5], [0, 0, 1]])
    cam = np.array([[-d[1] / d[0], -d[2] / d[0], 1.0] for d in dirs])  # OpenCV camera frame: x right, y down
    px, _ = cv2.projectPoints(cam, np.zeros(3), np.zeros(3), k, np.array([lens.k1, lens.k2, 0, 0, 0]))
    for (x, y) in px[:, 0]:
        cx, cy = _centroid(out, (x + 0.5, y + 0.5))
        assert math.hypot(cx - (x + 0.5), cy - (y + 0.5)) < 0.15, (x, y, cx, cy)
    # Every pixel, not only the blobs: colour encodes the ray, decoded against OpenCV's undistortion.
    enc = compose(lens, _draw(lens, lambda r: 127.5 * (1 + r)), W, H).astype(float) / 127.5 - 1
    grid = np.stack(np.meshgrid(np.arange(W, dtype=float), np.arange(H, dtype=float)), -1).reshape(-1, 1, 2)
    und = cv2.undistortPoints(grid, k, np.array([lens.k1, lens.k2, 0, 0])).reshape(H, W, 2)
    rays = np.stack([np.ones((H, W)), -und[..., 0], -und[..., 1]], -1)
    cos = (enc * rays).sum(-1) / np.linalg.norm(enc, axis=-1) / np.linalg.norm(rays, axis=-1)
    assert np.degrees(np.arccos(np.clip(cos, -1, 1))).max() < 1.0
    # No holes: a white scene stays white to the corners (every output pixel samples inside the view).
    white = compose(lens, _draw(lens, lambda r: np.full(r.shape, 255.0)), W, H)
    assert white.min() == 255
    # The metadata undistorts with OpenCV: the output's corner pixel goes back to its ray.
    meta = lens_intrinsics(lens, W, H)
    km = np.array([[meta["fx"], 0, meta["cx"]], [0, meta["fy"], meta["cy"]], [0, 0, 1]])
    und = cv2.undistortPoints(np.array([[[0.0, 0.0]]]), km, np.array([meta["k1"], meta["k2"], 0, 0]))[0, 0]
    assert math.isclose(math.atan(math.hypot(*und)), ray_angles(lens, W, H)[0, 0], abs_tol=2e-3)


@pytest.mark.parametrize("fov,expected", [(90, ["front"]), (180, ["front", "left", "right", "up", "down"]),
                                          (200, ["front", "left", "right", "up", "down"])])
def test_fisheye_draws_the_cube_faces_its_circle_needs_at_the_centre_sampling(fov, expected):
    lens = Lens("fisheye", fov)
    vs = views(lens, W, H)
    assert [v.name for v in vs] == expected
    f = (H / 2) / math.radians(fov / 2)  # circle = 1: the circle's radius is half the height
    n = math.ceil(2 * f)  # a face's centre samples n / 2 pixels per radian ≥ f: no blur at the centre
    assert all(v.width == v.height == n + 2 for v in vs)
    assert all(math.isclose(v.focal_px, n / 2) for v in vs)


def test_fisheye_maps_known_directions_to_r_equals_f_theta_across_faces():
    lens = Lens("fisheye", 180)
    f = (H / 2) / (math.pi / 2)
    # On the axis, inside the front face, on the front/left seam (45° on the horizon), on the
    # front/up/left corner, deep in the up and down faces and near the circle's edge.
    cases = [(0, 0), (30, 20), (45, 180), (54.7356, 135), (70, 90), (80, 300), (86, 10)]
    dirs = [_direction(t, p) for t, p in cases]
    out = compose(lens, _draw(lens, _blobs(dirs)), W, H)
    for theta, phi in cases:
        r = f * math.radians(theta)
        x, y = W / 2 + r * math.cos(math.radians(phi)), H / 2 - r * math.sin(math.radians(phi))
        cx, cy = _centroid(out, (x, y))
        assert math.hypot(cx - x, cy - y) < 0.25, (theta, phi, cx - x, cy - y)


def test_fisheye_faces_join_without_seams_and_black_outside_the_circle():
    lens = Lens("fisheye", 180)
    out = compose(lens, _draw(lens, lambda r: 127.5 * (1 + r)), W, H).astype(float)
    u, v = np.meshgrid(np.arange(W) + 0.5 - W / 2, np.arange(H) + 0.5 - H / 2)
    rays = np.stack([np.cos(ray_angles(lens, W, H)), -u, -v], axis=-1)
    s = np.sin(ray_angles(lens, W, H)) / np.maximum(np.hypot(u, v), 1e-9)
    rays[..., 1] *= s
    rays[..., 2] *= s
    inside = coverage(lens, W, H) == 1
    decoded = out / 127.5 - 1
    err = np.degrees(np.arccos(np.clip((decoded * rays).sum(-1) / np.linalg.norm(decoded, axis=-1), -1, 1)))
    assert err[inside].max() < 1.0  # 8-bit colour: a direction is known to about half a degree
    # The same bound holds right at the seams: where the face drawing a pixel changes from one column to the next.
    axes = [vw.axes()[0] for vw in views(lens, W, H)]
    face = np.argmax(np.stack([rays @ a for a in axes], -1), -1)
    seam = inside & (np.diff(face, axis=1, append=face[:, -1:]) != 0)
    assert seam.sum() > 100 and err[seam].max() < 1.0
    steps = np.abs(np.diff(out, axis=1))[inside[:, 1:] & inside[:, :-1]]
    assert steps.max() <= 4  # no jump between neighbours anywhere, seams included
    # Black outside the circle; the circle touches the top and the bottom of the image.
    white = compose(lens, _draw(lens, lambda r: np.full(r.shape, 255.0)), W, H)
    cov = coverage(lens, W, H)
    assert white[cov == 0].max() == 0 and white[cov == 1].min() == 255
    assert cov[0, W // 2] > 0.99 and cov[-1, W // 2] > 0.99 and cov[0, 0] == 0 and cov[H // 2, 0] == 0


def test_fisheye_intrinsics_project_like_opencv_fisheye():
    lens = Lens("fisheye", 160, circle=1.2)
    meta = lens_intrinsics(lens, W, H)
    k = np.array([[meta["f"], 0, meta["cx"]], [0, meta["f"], meta["cy"]], [0, 0, 1]])
    cases = [(10, 0), (40, 120), (75, 260)]
    cam = np.array([[[-d[1], -d[2], d[0]] for d in (_direction(t, p) for t, p in cases)]])
    px, _ = cv2.fisheye.projectPoints(cam, np.zeros(3), np.zeros(3), k, np.zeros(4))
    for (t, p), (x, y) in zip(cases, px[0]):
        r = meta["f"] * math.radians(t)
        assert math.isclose(x + 0.5, W / 2 + r * math.cos(math.radians(p)), abs_tol=1e-6)
        assert math.isclose(y + 0.5, H / 2 - r * math.sin(math.radians(p)), abs_tol=1e-6)


def test_bad_lenses_are_refused_with_the_reason():
    with pytest.raises(ValueError, match="kind"):
        Lens("orthographic")
    with pytest.raises(ValueError, match="fov_deg"):
        Lens("pinhole", 170)
    with pytest.raises(ValueError, match="fold"):
        views(Lens("radial", 120, k1=-0.5, k2=0.0), W, H)
    assert Lens("pinhole", 75, k1=-0.3) == Lens("pinhole", 75)  # parameters a kind does not use are reset
    with pytest.raises(ValueError, match="2 images for 1 views"):
        compose(Lens(), [np.zeros((2, 2, 3), np.uint8)] * 2, W, H)


def test_tables_are_cached_and_read_only():
    lens = Lens("fisheye", 180)
    assert views(lens, W, H) is views(Lens("fisheye", 180.0), W, H)
    with pytest.raises(ValueError):
        coverage(lens, W, H)[0, 0] = 1


def test_the_real_renderer_s_cube_faces_posed_by_view_pose_join_without_seams():
    # pyrender draws the five faces of a fisheye in the tiny corridor; composed, the image changes no
    # faster across the faces' seams than elsewhere. A face turned the wrong way (the up face rolled
    # a quarter turn) makes the seams jump.
    from topobench_sim.records import Intrinsics
    from topobench_sim.render.base import CameraModel
    from topobench_sim.render.lens import view_pose
    from topobench_sim.render.pyrender_backend import PyrenderRenderer, _offscreen, camera_pose
    from topobench_sim.world import Condition, build_world, load_recipe

    w, h, lens = 160, 120, Lens("fisheye", 180)
    vs = views(lens, w, h)
    assert np.allclose(view_pose(vs[0], 1.0, 2.0, 1.3, 0.7), camera_pose(1.0, 2.0, 1.3, 0.7))
    world = build_world(load_recipe(Path(__file__).parents[2] / "scenes" / "tiny-corridor.yaml"))
    x, y = world.plan.region("corridor-0").center
    f, size = vs[0].focal_px, vs[0].width
    renderer = PyrenderRenderer(world, Condition(), CameraModel(Intrinsics(size, size, f, f, size / 2, size / 2), 1.3))
    ctx = _offscreen(size, size, atlas_shader=True)
    faces = []
    for v in vs:
        renderer.scene.set_pose(renderer.cam_node, view_pose(v, x, y, 1.3, 0.3))
        faces.append(np.ascontiguousarray(ctx.render(renderer.scene, 1 << 20)[0][:, :, :3]))

    def seam_over_rest(images) -> float:
        out = compose(lens, images, w, h).astype(float).mean(-1)
        rays = np.stack([np.cos(ray_angles(lens, w, h)), np.zeros((h, w)), np.zeros((h, w))], -1)
        u, v = np.meshgrid(np.arange(w) + 0.5 - w / 2, np.arange(h) + 0.5 - h / 2)
        s = np.sin(ray_angles(lens, w, h)) / np.maximum(np.hypot(u, v), 1e-9)
        rays[..., 1], rays[..., 2] = -u * s, -v * s
        face = np.argmax(np.stack([rays @ vw.axes()[0] for vw in vs], -1), -1)
        inside = coverage(lens, w, h) == 1
        seam, rest = [], []
        for axis in (0, 1):
            grad = np.abs(np.diff(out, axis=axis))
            both = np.diff(inside.astype(int), axis=axis) == 0
            both &= inside[1:] if axis == 0 else inside[:, 1:]
            cross = np.diff(face, axis=axis) != 0
            seam.append(grad[both & cross])
            rest.append(grad[both & ~cross])
        return float(np.concatenate(seam).mean() / np.concatenate(rest).mean())

    assert seam_over_rest(faces) < 2.0  # 1.5 here
    rolled = [np.ascontiguousarray(np.rot90(img)) if v.name == "up" else img for img, v in zip(faces, vs)]
    assert seam_over_rest(rolled) > 3.0  # 4.9 here
