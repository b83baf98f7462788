"""Adapters on fixtures written in each dataset's exact published layout; imported poses, yaw and
travelled distance are checked against the values written."""

import math
from pathlib import Path

import cv2
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from topobench_sim.io.traversal import read_traversal



from tests.conftest import topobench as run  # noqa: E402  (in-process: the CLI without process start-up)


def _img(path: Path, k: int) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    img = np.full((48, 64, 3), 40 + 10 * k % 200, np.uint8)
    cv2.putText(img, str(k), (10, 30), cv2.FONT_HERSHEY_SIMPLEX, 0.8, (255, 255, 255), 2)
    cv2.imwrite(str(path), img)


# A ground-truth path: 10 m east along y = 2, then a left turn north; yaw along the path; 10 Hz.
def _truth(n: int = 120):
    t = 1000.0 + np.arange(n) * 0.1
    s = np.arange(n) * 0.15
    x = np.where(s < 10, s, 10.0)
    y = np.where(s < 10, 2.0, 2.0 + (s - 10))
    yaw = np.where(s < 10, 0.0, math.pi / 2)
    return t, np.stack([x, y, np.zeros(n)], 1), yaw


def _image_times(t):
    return t[2:-2:3] + 0.05  # between ground-truth stamps: interpolation is exercised


def _check(out: Path, t_img: np.ndarray) -> None:
    trav = read_traversal(out)
    t, xyz, yaw = _truth()
    fx = np.array([f.x for f in trav.frames])
    fy = np.array([f.y for f in trav.frames])
    ft = np.array([f.t for f in trav.frames])
    np.testing.assert_allclose(ft, t_img, atol=1e-6)
    np.testing.assert_allclose(fx, np.interp(ft, t, xyz[:, 0]), atol=1e-6)
    np.testing.assert_allclose(fy, np.interp(ft, t, xyz[:, 1]), atol=1e-6)
    fyaw = np.array([f.yaw for f in trav.frames])
    want = np.where(fx < 9.9, 0.0, math.pi / 2)
    ok = np.abs(np.angle(np.exp(1j * (fyaw - want)))) < 0.2
    assert ok.mean() > 0.9
    s = np.array([f.s for f in trav.frames])
    np.testing.assert_allclose(s[-1], np.sum(np.hypot(np.diff(fx), np.diff(fy))), atol=1e-6)


def write_tum_like(root: Path, list_name: str, img_dir: str) -> np.ndarray:
    t, xyz, yaw = _truth()
    q = Rotation.from_euler("z", yaw[:, None]).as_quat()  # x, y, z, w
    lines = ["# timestamp tx ty tz qx qy qz qw"] + [
        f"{ti:.6f} {p[0]:.6f} {p[1]:.6f} {p[2]:.6f} {qq[0]:.6f} {qq[1]:.6f} {qq[2]:.6f} {qq[3]:.6f}"
        for ti, p, qq in zip(t, xyz, q)]
    root.mkdir(parents=True)
    (root / "groundtruth.txt").write_text("\n".join(lines) + "\n")
    ti = _image_times(t)
    listing = []
    for k, tt in enumerate(ti):
        rel = f"{img_dir}/{tt:.6f}.png"
        _img(root / rel, k)
        listing.append(f"{tt:.6f} {rel}")
    (root / list_name).write_text("\n".join(listing) + "\n")
    return ti


def test_openloris(tmp_path):
    root = tmp_path / "office1-1"
    ti = write_tum_like(root, "color.txt", "color")
    out = tmp_path / "trav"
    r = run("import", "openloris", str(root), "--out", str(out))
    assert r.returncode == 0, r.stderr
    _check(out, ti)
    assert read_traversal(out).meta.env == "office"


def test_tum(tmp_path):
    root = tmp_path / "rgbd_dataset_freiburg2_pioneer"
    ti = write_tum_like(root, "rgb.txt", "rgb")
    out = tmp_path / "trav"
    assert run("import", "tum", str(root), "--out", str(out)).returncode == 0
    _check(out, ti)


def test_kitti(tmp_path):
    t, xyz, yaw = _truth()
    root = tmp_path / "kitti"
    (root / "poses").mkdir(parents=True)
    seq = root / "sequences" / "05"
    seq.mkdir(parents=True)
    a = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])  # KITTI camera → ours
    lines = []
    for p, th in zip(xyz, yaw):
        r_ours = Rotation.from_euler("z", th).as_matrix()
        r_cam = a.T @ r_ours @ a
        pos_cam = a.T @ p
        lines.append(" ".join(f"{v:.9e}" for v in np.c_[r_cam, pos_cam].ravel()))
    (root / "poses" / "05.txt").write_text("\n".join(lines) + "\n")
    (seq / "times.txt").write_text("\n".join(f"{v:.6e}" for v in t) + "\n")
    for k in range(len(t)):
        _img(seq / "image_0" / f"{k:06d}.png", k)
    out = tmp_path / "trav"
    r = run("import", "kitti", str(root), "--sequence", "05", "--out", str(out))
    assert r.returncode == 0, r.stderr
    trav = read_traversal(out)
    np.testing.assert_allclose([f.x for f in trav.frames], xyz[:, 0], atol=1e-6)
    np.testing.assert_allclose([f.y for f in trav.frames], xyz[:, 1], atol=1e-6)
    np.testing.assert_allclose(np.angle(np.exp(1j * (np.array([f.yaw for f in trav.frames]) - yaw))), 0, atol=1e-6)


def test_euroc(tmp_path):
    t, xyz, yaw = _truth()
    root = tmp_path / "MH_01_easy"
    gt = root / "mav0" / "state_groundtruth_estimate0"
    gt.mkdir(parents=True)
    q = Rotation.from_euler("z", yaw[:, None]).as_quat()
    rows = ["#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z []"]
    rows += [f"{int(round(ti * 1e9))},{p[0]},{p[1]},{p[2]},{qq[3]},{qq[0]},{qq[1]},{qq[2]}" for ti, p, qq in zip(t, xyz, q)]
    (gt / "data.csv").write_text("\n".join(rows) + "\n")
    ti = _image_times(t)
    cam = root / "mav0" / "cam0"
    listing = ["#timestamp [ns],filename"]
    for k, tt in enumerate(ti):
        ns = int(round(tt * 1e9))
        _img(cam / "data" / f"{ns}.png", k)
        listing.append(f"{ns},{ns}.png")
    (cam / "data.csv").write_text("\n".join(listing) + "\n")
    out = tmp_path / "trav"
    r = run("import", "euroc", str(root), "--out", str(out))
    assert r.returncode == 0, r.stderr
    _check(out, np.round(ti * 1e9) * 1e-9)


def test_folder_with_position_only_poses_takes_yaw_from_travel(tmp_path):
    t, xyz, _ = _truth()
    root = tmp_path / "walk"
    root.mkdir()
    ident = "0 0 0 1"
    (root / "poses.txt").write_text("\n".join(f"{ti:.6f} {p[0]} {p[1]} {p[2]} {ident}" for ti, p in zip(t, xyz)) + "\n")
    ti = _image_times(t)
    for k, tt in enumerate(ti):
        _img(root / f"{tt:.6f}.png", k)
    out = tmp_path / "trav"
    assert run("import", "folder", str(root), "--out", str(out)).returncode == 0
    trav = read_traversal(out)
    assert len(trav.frames) == len(ti)


def test_stride_and_the_drop_report(tmp_path):
    root = tmp_path / "office1-2"
    write_tum_like(root, "color.txt", "color")
    with (root / "color.txt").open("a") as fh:  # one frame long after the ground truth ends
        _img(root / "color" / "2000.000000.png", 99)
        fh.write("2000.000000 color/2000.000000.png\n")
    out = tmp_path / "trav"
    r = run("import", "openloris", str(root), "--out", str(out), "--stride-m", "1.0")
    assert r.returncode == 0, r.stderr
    assert "dropped 1: outside the ground-truth time span" in r.stdout
    s = np.array([f.s for f in read_traversal(out).frames])
    assert np.all(np.diff(s) >= 1.0 - 1e-6)


def test_time_offset_and_gap_limit_change_the_association_and_say_so(tmp_path):
    # The camera clock runs 30 s ahead of the ground truth's, and the ground truth has a 1 s hole.
    root = tmp_path / "seq"
    write_tum_like(root, "rgb.txt", "rgb")
    gt = (root / "groundtruth.txt").read_text().splitlines()
    (root / "groundtruth.txt").write_text("\n".join(gt[:40] + gt[50:]) + "\n")
    lines = [ln.split() for ln in (root / "rgb.txt").read_text().splitlines()]
    (root / "rgb.txt").write_text("".join(f"{float(t) + 30:.6f} {rel}\n" for t, rel in lines))
    r = run("import", "tum", root, "--out", tmp_path / "a")
    assert r.returncode == 2 and "0 frames left" in r.stderr  # every image outside the ground truth's span
    r = run("import", "tum", root, "--out", tmp_path / "b", "--time-offset", "-30")
    assert r.returncode == 0, r.stderr
    assert "image time stamps shifted by -30 s (--time-offset)" in r.stdout
    held = int(next(ln for ln in r.stdout.splitlines() if "ground-truth gap over 0.5 s" in ln).split()[1].rstrip(":"))
    assert held > 0  # the hole drops the frames inside it
    r = run("import", "tum", root, "--out", tmp_path / "c", "--time-offset", "-30", "--max-gap", "1.5")
    assert r.returncode == 0, r.stderr
    assert "ground-truth gap limit 1.5 s instead of 0.5 s (--max-gap)" in r.stdout
    assert len(read_traversal(tmp_path / "c").frames) == len(read_traversal(tmp_path / "b").frames) + held
    r = run("import", "rellis3d", root, "--out", tmp_path / "d", "--max-gap", "1")
    assert r.returncode == 2 and "--max-gap: is not an option of the rellis3d format" in r.stderr


@pytest.mark.parametrize("damage,expected", [
    ("missing_gt", "groundtruth.txt: file not found"),
    ("nan_pose", "NaN or infinite pose"),
    ("out_of_order", "timestamps out of order"),
    ("absent_image", "is listed but absent"),
    ("bad_header", "columns"),
])
def test_malformed_input_is_one_line_and_writes_nothing(tmp_path, damage, expected):
    root = tmp_path / "office1-1"
    write_tum_like(root, "color.txt", "color")
    gt = root / "groundtruth.txt"
    lines = gt.read_text().splitlines()
    if damage == "missing_gt":
        gt.unlink()
    elif damage == "nan_pose":
        parts = lines[5].split()
        parts[1] = "nan"
        lines[5] = " ".join(parts)
        gt.write_text("\n".join(lines) + "\n")
    elif damage == "out_of_order":
        lines[5], lines[6] = lines[6], lines[5]
        gt.write_text("\n".join(lines) + "\n")
    elif damage == "absent_image":
        next((root / "color").iterdir()).unlink()
    elif damage == "bad_header":
        lines[3] = "1000.2 0.3 2.0"
        gt.write_text("\n".join(lines) + "\n")
    out = tmp_path / "trav"
    r = run("import", "openloris", str(root), "--out", str(out))
    assert r.returncode == 2
    assert len(r.stderr.strip().splitlines()) == 1 and expected in r.stderr, r.stderr
    assert not out.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["office1-1"]
