"""Oxford RobotCar, Rawseeds, RELLIS-3D and ROVER in their published layouts (shared/reference/datasets.md)."""

from __future__ import annotations

import csv
import math
import re
from pathlib import Path

import cv2
import numpy as np
from scipy.spatial.transform import Rotation

from topobench_sim.adapters.core import (MAX_GAP_S, TIME_OPTIONS, Format, ImportReport, Option, PoseTrack, associate,
                                         check_track, default_intrinsics, image_size, write_imported, yaw_from_travel)
from topobench_sim.adapters.interchange import _check_images, _images_list, _rows, read_tum
from topobench_sim.errors import InputError

INS_HEADER = ["timestamp", "ins_status", "latitude", "longitude", "altitude", "northing", "easting", "down",
              "utm_zone", "velocity_north", "velocity_east", "velocity_down", "roll", "pitch", "yaw"]
RTK_HEADER = [h for h in INS_HEADER if h != "ins_status"]


def demosaic_gbrg(src: Path, dst: Path) -> None:
    """RobotCar's raw Bayer images (pattern GBRG) to colour PNG."""
    raw = cv2.imread(str(src), cv2.IMREAD_UNCHANGED)
    if raw is None or raw.ndim != 2:
        raise InputError(src, "not a single-channel Bayer image", "RobotCar stereo images are raw GBRG")
    cv2.imwrite(str(dst), cv2.cvtColor(raw, cv2.COLOR_BayerGR2BGR))


def _read_ins(path: Path, header: list[str]) -> PoseTrack:
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    if not rows or [h.strip() for h in rows[0]] != header:
        raise InputError(path, f"header is {','.join(rows[0]) if rows else '(empty)'}", f"expected {','.join(header)}")
    col = {h: i for i, h in enumerate(header)}
    try:
        a = np.array([[float(r[col[k]]) for k in ("timestamp", "easting", "northing", "down", "yaw")] for r in rows[1:]])
    except (ValueError, IndexError):
        raise InputError(path, "a row is not numbers where numbers belong") from None
    t = a[:, 0] * 1e-6
    xyz = np.stack([a[:, 1], a[:, 2], -a[:, 3]], axis=1)  # NED → east, north, up
    check_track(t, xyz, path, a[:, 4:5])
    return PoseTrack(t, xyz, Rotation.from_euler("z", (math.pi / 2 - a[:, 4])[:, None]))


def import_robotcar(root: Path, out: Path, *, camera: str = "centre", force: bool = False,
                    stride_m: float | None = None, report: ImportReport | None = None, max_gap: float = MAX_GAP_S,
                    time_offset: float = 0.0, **_):
    """`<date>/stereo/<camera>/<t_us>.png` (Bayer), `stereo.timestamps`, `gps/rtk.csv` or `gps/ins.csv`."""
    root = Path(root)
    rtk, ins = root / "gps" / "rtk.csv", root / "gps" / "ins.csv"
    track = _read_ins(rtk, RTK_HEADER) if rtk.is_file() else _read_ins(ins, INS_HEADER)
    report = report or ImportReport()
    report.found = f"RobotCar {'rtk.csv' if rtk.is_file() else 'ins.csv'}, stereo/{camera}"
    stamps = root / "stereo.timestamps"
    t_us = _rows(stamps, 1)[:, 0].astype(np.int64)
    if np.any(np.diff(t_us) < 0):
        raise InputError(stamps, "timestamps out of order", "sort by time")
    files = [root / "stereo" / camera / f"{t}.png" for t in t_us]
    _check_images(files, stamps)
    keep, xyz, yaw = associate(t_us * 1e-6, track, max_gap, report, time_offset)
    files = [f for f, k in zip(files, keep) if k]
    w, h = image_size(files[0])
    return write_imported(out, root.name, "robotcar", root.name, f"Oxford RobotCar {root.name}",
                          "CC BY-NC-SA 4.0 (Oxford RobotCar)", t_us[keep] * 1e-6, files, xyz, yaw,
                          default_intrinsics(w, h, 66.0), force=force, convert=demosaic_gbrg, stride_m=stride_m,
                          report=report)


def import_rawseeds(root: Path, out: Path, *, camera: str = "FRONTAL", force: bool = False,
                    stride_m: float | None = None, report: ImportReport | None = None, max_gap: float = MAX_GAP_S,
                    time_offset: float = 0.0, **_):
    """`<session>/FRONTAL/FRONTAL_<sec>.<usec>.png` and `<Session>-GT-extended.csv` (else `-GROUNDTRUTH.csv`):
    `ts,x,y,theta` then a 3×3 covariance."""
    root = Path(root)
    ext = sorted(root.glob("*-GT-extended.csv"))
    short = sorted(root.glob("*-GROUNDTRUTH.csv"))
    if not ext and not short:
        raise InputError(root, "no *-GT-extended.csv or *-GROUNDTRUTH.csv", "download the session's ground truth")
    gt = (ext or short)[0]
    report = report or ImportReport()
    report.found = f"Rawseeds {gt.name}, {camera}"
    a = _rows(gt, 13)
    xyz = np.c_[a[:, 1:3], np.zeros(len(a))]
    check_track(a[:, 0], xyz, gt, a[:, 3:4])
    track = PoseTrack(a[:, 0], xyz, Rotation.from_euler("z", a[:, 3:4]))
    pat = re.compile(rf"{camera}_(\d+)\.(\d+)\.png$")
    found = sorted((int(m.group(1)) + int(m.group(2)) * 1e-6, p) for p in (root / camera).glob("*.png")
                   if (m := pat.search(p.name)))
    if not found:
        raise InputError(root / camera, f"no {camera}_<sec>.<usec>.png images")
    t = np.array([f[0] for f in found])
    keep, xyz_i, yaw = associate(t, track, max_gap, report, time_offset)
    files = [f[1] for f, k in zip(found, keep) if k]
    w, h = image_size(files[0])
    return write_imported(out, root.name, "bicocca" if "bicocca" in root.name.lower() else root.name, root.name,
                          f"Rawseeds {root.name}", "CC BY-NC-SA 2.5 (Rawseeds)", t[keep], files, xyz_i, yaw,
                          default_intrinsics(w, h, 60.0), force=force, stride_m=stride_m, report=report)


_STAMP = re.compile(r"frame(\d+)-(\d+)_(\d+)\.\w+$")


def _stamped(folder: Path) -> list[tuple[float, int, Path]]:
    out = []
    for p in folder.iterdir():
        m = _STAMP.search(p.name)
        if m:
            out.append((int(m.group(2)) + int(m.group(3)) * 1e-3, int(m.group(1)), p))
    return sorted(out)


def import_rellis3d(root: Path, out: Path, *, force: bool = False, stride_m: float | None = None,
                    report: ImportReport | None = None, **_):
    """Sequence `0000N/`: `pylon_camera_node/frame<N>-<sec>_<msec>.jpg`, `poses.txt` (KITTI 3×4, one per lidar
    scan, lidar frame x forward z up), lidar scans `os1_cloud_node_color_ply/frame<N>-<sec>_<msec>.ply` give
    the poses' times; each image takes the pose of the lidar scan nearest in time."""
    root = Path(root)
    report = report or ImportReport(found="RELLIS-3D pylon_camera_node + poses.txt")
    lidar_dir = root / "os1_cloud_node_color_ply"
    if not lidar_dir.is_dir():
        raise InputError(lidar_dir, "folder not found", "the lidar scans carry the poses' time stamps")
    scans = _stamped(lidar_dir)
    p = _rows(root / "poses.txt", 12)
    if len(p) != len(scans):
        raise InputError(root / "poses.txt", f"{len(p)} poses for {len(scans)} lidar scans", "one pose per scan")
    t_scan = np.array([s[0] for s in scans])
    m = p.reshape(-1, 3, 4)
    xyz_scan = m[:, :, 3]
    check_track(t_scan, xyz_scan, root / "poses.txt")
    yaw_scan = np.arctan2(m[:, 1, 0], m[:, 0, 0])
    imgs = _stamped(root / "pylon_camera_node")
    if not imgs:
        raise InputError(root / "pylon_camera_node", "no frame<N>-<sec>_<msec>.jpg images")
    t_img = np.array([i[0] for i in imgs])
    near = np.clip(np.searchsorted(t_scan, t_img), 1, len(t_scan) - 1)
    near = np.where(np.abs(t_scan[near - 1] - t_img) <= np.abs(t_scan[near] - t_img), near - 1, near)
    keep = np.abs(t_scan[near] - t_img) <= 0.5
    report.dropped["no lidar scan within 0.5 s"] += int((~keep).sum())
    files = [i[2] for i, k in zip(imgs, keep) if k]
    w, h = image_size(files[0])
    return write_imported(out, f"rellis3d-{root.name}", "rellis3d", root.name, f"RELLIS-3D {root.name}",
                          "CC BY-NC-SA 3.0 (RELLIS-3D)", t_img[keep], files, xyz_scan[near[keep]], yaw_scan[near[keep]],
                          default_intrinsics(w, h, 70.0), force=force, stride_m=stride_m, report=report)


def import_rover(root: Path, out: Path, *, camera: str | None = None, force: bool = False,
                 stride_m: float | None = None, report: ImportReport | None = None, max_gap: float = MAX_GAP_S,
                 time_offset: float = 0.0, **_):
    """A ROVER recording in any published variant: `pi_cam/` or `picam/`, `realsense_D435i/` or `d435i/`,
    each with `rgb.txt`; ground truth `groundtruth.txt`, `ground_truth.txt` (TUM columns) or
    `groundtruth/groundtruth.csv` (`t,x,y,z`); position only, so yaw comes from travel."""
    root = Path(root)
    names = [camera] if camera else ["pi_cam", "picam", "realsense_D435i", "d435i"]
    cam = next((root / n for n in names if (root / n / "rgb.txt").is_file()), None)
    if cam is None:
        raise InputError(root, f"no {'/'.join(names)}/rgb.txt", "point at one ROVER recording")
    gts = [root / "groundtruth.txt", root / "ground_truth.txt", root / "groundtruth" / "groundtruth.csv"]
    gt = next((g for g in gts if g.is_file()), None)
    if gt is None:
        raise InputError(root, "no groundtruth.txt, ground_truth.txt or groundtruth/groundtruth.csv")
    if gt.suffix == ".csv":
        a = _rows(gt, 4)
        check_track(a[:, 0], a[:, 1:4], gt)
        track = PoseTrack(a[:, 0], a[:, 1:4], None)
    else:
        tum = read_tum(gt)
        track = PoseTrack(tum.t, tum.xyz, None)  # the prism has no orientation: yaw from travel
    report = report or ImportReport()
    report.found = f"ROVER {cam.name}/rgb.txt + {gt.relative_to(root)}"
    t, files = _images_list(cam / "rgb.txt", cam)
    _check_images(files, cam / "rgb.txt")
    keep, xyz, _ = associate(t, track, max_gap, report, time_offset)
    files = [f for f, k in zip(files, keep) if k]
    yaw = yaw_from_travel(xyz)
    w, h = image_size(files[0])
    return write_imported(out, root.name, root.parent.name or "rover", root.name, f"ROVER {root.name}",
                          "see dataset (ROVER)", t[keep], files, xyz, yaw, default_intrinsics(w, h, 69.0), force=force,
                          stride_m=stride_m, report=report)


FORMATS = (
    Format("robotcar", import_robotcar, "Oxford RobotCar: <date>/stereo/<camera>/, stereo.timestamps, gps/rtk.csv or gps/ins.csv",
           (Option("camera", "RobotCar camera (default centre)"),) + TIME_OPTIONS),
    Format("rawseeds", import_rawseeds, "Rawseeds: <session>/FRONTAL/ and <Session>-GT-extended.csv (or -GROUNDTRUTH.csv)",
           (Option("camera", "Rawseeds camera (default FRONTAL)"),) + TIME_OPTIONS),
    Format("rellis3d", import_rellis3d, "RELLIS-3D sequence: pylon_camera_node/ and poses.txt"),
    Format("rover", import_rover, "ROVER recording: pi_cam/ or d435i/ images and groundtruth/groundtruth.csv",
           (Option("camera", "ROVER camera folder (default: the first)"),) + TIME_OPTIONS),
)
