"""RobotCar, Rawseeds, RELLIS-3D and ROVER fixtures in their exact layouts."""

import math

import cv2
import numpy as np
import pytest

from topobench_sim.io.traversal import read_traversal
from topobench_sim.vpr.images import load_rgb

from .test_interchange import _img, _truth



from tests.conftest import topobench as run  # noqa: E402  (in-process: the CLI without process start-up)


def test_robotcar_demosaics_and_converts_ned(tmp_path):
    t, xyz, yaw = _truth()
    root = tmp_path / "2014-12-09-13-21-02"
    (root / "gps").mkdir(parents=True)
    cam = root / "stereo" / "centre"
    cam.mkdir(parents=True)
    e0, n0 = 620000.0, 5735000.0
    rows = [",".join(["timestamp", "latitude", "longitude", "altitude", "northing", "easting", "down", "utm_zone",
                      "velocity_north", "velocity_east", "velocity_down", "roll", "pitch", "yaw"])]
    for ti, p, th in zip(t, xyz, yaw):
        rows.append(f"{int(ti * 1e6)},51.7,-1.2,100,{n0 + p[1]},{e0 + p[0]},{-p[2]},30U,0,0,0,0,0,{math.pi / 2 - th}")
    (root / "gps" / "rtk.csv").write_text("\n".join(rows) + "\n")
    stamps = [int((ti + 0.05) * 1e6) for ti in t[2:-2:4]]
    rgb = np.zeros((48, 64, 3), np.uint8)
    rgb[..., 0], rgb[..., 1], rgb[..., 2] = 200, 100, 30
    bayer = np.zeros((48, 64), np.uint8)  # GBRG: row 0 G B, row 1 R G
    bayer[0::2, 0::2], bayer[0::2, 1::2] = rgb[0::2, 0::2, 1], rgb[0::2, 1::2, 2]
    bayer[1::2, 0::2], bayer[1::2, 1::2] = rgb[1::2, 0::2, 0], rgb[1::2, 1::2, 1]
    for s in stamps:
        cv2.imwrite(str(cam / f"{s}.png"), bayer)
    (root / "stereo.timestamps").write_text("\n".join(f"{s} 1" for s in stamps) + "\n")
    out = tmp_path / "trav"
    r = run("import", "robotcar", str(root), "--out", str(out))
    assert r.returncode == 0, r.stderr
    assert "rtk.csv" in r.stdout
    trav = read_traversal(out)
    ft = np.array([f.t for f in trav.frames])
    np.testing.assert_allclose([f.x for f in trav.frames], e0 + np.interp(ft, t, xyz[:, 0]), atol=1e-4)
    np.testing.assert_allclose([f.y for f in trav.frames], n0 + np.interp(ft, t, xyz[:, 1]), atol=1e-4)
    assert abs(trav.frames[0].yaw) < 1e-6
    colour = load_rgb(out / trav.frames[0].image)[24, 32]
    np.testing.assert_allclose(colour, [200, 100, 30], atol=2)


def test_robotcar_header_that_does_not_match(tmp_path):
    root = tmp_path / "2014-12-09-13-21-02"
    (root / "gps").mkdir(parents=True)
    (root / "gps" / "rtk.csv").write_text("time,northing,easting\n1,2,3\n")
    r = run("import", "robotcar", str(root), "--out", str(tmp_path / "trav"))
    assert r.returncode == 2 and "rtk.csv: header is time,northing,easting" in r.stderr


def test_rawseeds_prefers_the_extended_ground_truth(tmp_path):
    t, xyz, yaw = _truth()
    root = tmp_path / "Bicocca_2009-02-25b"
    cam = root / "FRONTAL"
    cam.mkdir(parents=True)
    cov = ",".join(["0"] * 9)
    (root / "Bicocca_2009-02-25b-GT-extended.csv").write_text(
        "\n".join(f"{ti:.6f},{p[0]},{p[1]},{th},{cov}" for ti, p, th in zip(t, xyz, yaw)) + "\n")
    (root / "Bicocca_2009-02-25b-GROUNDTRUTH.csv").write_text(f"{t[0]},0,0,0,{cov}\n{t[1]},0,0,0,{cov}\n")
    for k, ti in enumerate(t[2:-2:3] + 0.05):
        sec, usec = int(ti), int(round((ti - int(ti)) * 1e6))
        _img(cam / f"FRONTAL_{sec}.{usec:06d}.png", k)
    out = tmp_path / "trav"
    r = run("import", "rawseeds", str(root), "--out", str(out))
    assert r.returncode == 0, r.stderr
    assert "GT-extended" in r.stdout
    trav = read_traversal(out)
    assert trav.meta.env == "bicocca"
    ft = np.array([f.t for f in trav.frames])
    np.testing.assert_allclose([f.x for f in trav.frames], np.interp(ft, t, xyz[:, 0]), atol=1e-5)


def test_rellis3d_pairs_images_with_the_nearest_lidar_scan(tmp_path):
    t, xyz, yaw = _truth(60)
    root = tmp_path / "00000"
    lidar = root / "os1_cloud_node_color_ply"
    cam = root / "pylon_camera_node"
    lidar.mkdir(parents=True)
    cam.mkdir(parents=True)
    lines = []
    for k, (ti, p, th) in enumerate(zip(t, xyz, yaw)):
        sec, ms = int(ti), int(round((ti - int(ti)) * 1000))
        (lidar / f"frame{k:06d}-{sec}_{ms:03d}.ply").write_bytes(b"ply\n")
        c, s = math.cos(th), math.sin(th)
        lines.append(" ".join(str(v) for v in [c, -s, 0, p[0], s, c, 0, p[1], 0, 0, 1, p[2]]))
    (root / "poses.txt").write_text("\n".join(lines) + "\n")
    for k, ti in enumerate(t[1:-1:2] + 0.03):
        sec, ms = int(ti), int(round((ti - int(ti)) * 1000))
        _img(cam / f"frame{k:06d}-{sec}_{ms:03d}.jpg", k)
    out = tmp_path / "trav"
    r = run("import", "rellis3d", str(root), "--out", str(out))
    assert r.returncode == 0, r.stderr
    trav = read_traversal(out)
    np.testing.assert_allclose([f.x for f in trav.frames], xyz[1:-1:2, 0], atol=1e-6)  # nearest scan
    np.testing.assert_allclose([f.yaw for f in trav.frames], yaw[1:-1:2], atol=1e-6)


@pytest.mark.parametrize("cam_dir,gt_name", [("pi_cam", "groundtruth.txt"), ("d435i", "ground_truth.txt"),
                                             ("realsense_D435i", "groundtruth/groundtruth.csv")])
def test_rover_layout_variants_are_detected_and_named(tmp_path, cam_dir, gt_name):
    t, xyz, yaw = _truth()
    root = tmp_path / "campus_large" / "2023-08-18"
    cam = root / cam_dir
    cam.mkdir(parents=True)
    gt = root / gt_name
    gt.parent.mkdir(parents=True, exist_ok=True)
    if gt.suffix == ".csv":
        gt.write_text("\n".join(f"{ti},{p[0]},{p[1]},{p[2]}" for ti, p in zip(t, xyz)) + "\n")
    else:
        gt.write_text("\n".join(f"{ti} {p[0]} {p[1]} {p[2]} 0 0 0 1" for ti, p in zip(t, xyz)) + "\n")
    lines = []
    for k, ti in enumerate(t[2:-2:3] + 0.05):
        _img(cam / "rgb" / f"{ti:.6f}.png", k)
        lines.append(f"{ti:.6f} rgb/{ti:.6f}.png")
    (cam / "rgb.txt").write_text("\n".join(lines) + "\n")
    out = tmp_path / "trav"
    r = run("import", "rover", str(root), "--out", str(out))
    assert r.returncode == 0, r.stderr
    assert f"layout: ROVER {cam_dir}/rgb.txt + {gt_name}" in r.stdout
    trav = read_traversal(out)
    fx = np.array([f.x for f in trav.frames])
    fyaw = np.array([f.yaw for f in trav.frames])
    # Yaw from travel: east on the first leg, north on the second (away from the corner).
    assert np.all(np.abs(fyaw[fx < 8]) < 0.05) and np.all(np.abs(fyaw[-3:] - math.pi / 2) < 0.05)
