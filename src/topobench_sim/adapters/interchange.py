"""Interchange formats: TUM trajectories, KITTI odometry, EuRoC/ASL, and a folder of images with a
pose file in any of them. Also OpenLORIS-Scene, which keeps its sequences in TUM form."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from topobench_sim.adapters.core import (MAX_GAP_S, TIME_OPTIONS, Format, ImportReport, Option, PoseTrack, associate,
                                         check_track, default_intrinsics, image_size, write_imported, yaw_from_travel)
from topobench_sim.errors import InputError


def _rows(path: Path, min_cols: int, sep: str | None = None, comment: str = "#") -> np.ndarray:
    if not path.is_file():
        raise InputError(path, "file not found", "check the dataset layout (docs/datasets.md)")
    rows = []
    for line_no, line in enumerate(path.read_text(encoding="utf-8", errors="replace").splitlines(), start=1):
        line = line.strip()
        if not line or line.startswith(comment):
            continue
        parts = line.replace(",", " ").split() if sep is None else line.split(sep)
        if len(parts) < min_cols:
            raise InputError(path, f"line {line_no}: {len(parts)} columns", f"expected at least {min_cols}")
        try:
            rows.append([float(p) for p in parts[:min_cols]])
        except ValueError:
            raise InputError(path, f"line {line_no}: not numbers: {line[:60]!r}") from None
    if not rows:
        raise InputError(path, "no data rows")
    return np.array(rows)


def read_tum(path: Path) -> PoseTrack:
    """`timestamp tx ty tz qx qy qz qw` (seconds, metres, quaternion w last), body x forward, z up."""
    a = _rows(path, 8)
    check_track(a[:, 0], a[:, 1:4], path, a[:, 4:8])
    return PoseTrack(a[:, 0], a[:, 1:4], Rotation.from_quat(a[:, 4:8]))


def read_euroc_gt(path: Path) -> PoseTrack:
    """EuRoC `timestamp [ns], p_x, p_y, p_z, q_w, q_x, q_y, q_z, …` (quaternion w first)."""
    a = _rows(path, 8)
    t = a[:, 0] * 1e-9
    check_track(t, a[:, 1:4], path, a[:, 4:8])
    return PoseTrack(t, a[:, 1:4], Rotation.from_quat(a[:, [5, 6, 7, 4]]))


# KITTI's camera frame is x right, y down, z forward; ours is x forward, y left, z up.
_KITTI_TO_OURS = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


def read_kitti(poses: Path, times: Path) -> PoseTrack:
    """KITTI odometry: 3×4 row-major camera poses, one line per frame, and times.txt beside them."""
    p = _rows(poses, 12)
    t = _rows(times, 1)[:, 0]
    if len(t) != len(p):
        raise InputError(times, f"{len(t)} time stamps for {len(p)} poses in {poses.name}", "one stamp per pose")
    r_cam = p.reshape(-1, 3, 4)[:, :, :3]
    xyz = p.reshape(-1, 3, 4)[:, :, 3] @ _KITTI_TO_OURS.T
    check_track(t, xyz, poses)
    # Our body frame (x forward) expressed in KITTI's camera frame is the transpose of the axis map.
    r_ours = _KITTI_TO_OURS @ r_cam @ _KITTI_TO_OURS.T
    return PoseTrack(t, xyz, Rotation.from_matrix(r_ours))


def _images_list(path: Path, root: Path) -> tuple[np.ndarray, list[Path]]:
    """TUM-style list `<t> <relative path>`."""
    if not path.is_file():
        raise InputError(path, "file not found", "the image list of the sequence")
    t, files = [], []
    for line_no, line in enumerate(path.read_text().splitlines(), start=1):
        if not line.strip() or line.startswith("#"):
            continue
        parts = line.split()
        if len(parts) < 2:
            raise InputError(path, f"line {line_no}: expected '<time> <image path>'")
        t.append(float(parts[0]))
        files.append(root / parts[1])
    order = np.argsort(t, kind="stable")
    if np.any(np.diff(np.array(t)) < 0):
        raise InputError(path, "timestamps out of order", "sort the image list by time")
    return np.array(t)[order], [files[i] for i in order]


def _check_images(files: list[Path], listing: Path) -> None:
    for f in files:
        if not f.is_file():
            raise InputError(listing, f"image {f.name} is listed but absent", "re-download the sequence")


def _finish(out, name, env, condition, source, licence, t, files, track, force, stride_m, report, fov=69.0,
            max_gap=MAX_GAP_S, time_offset=0.0):
    keep, xyz, yaw = associate(t, track, max_gap, report, time_offset)
    files = [f for f, k in zip(files, keep) if k]
    if np.isnan(yaw).all():
        yaw = yaw_from_travel(xyz)
    w, h = image_size(files[0]) if files else (0, 0)
    return write_imported(out, name, env, condition, source, licence, t[keep], files, xyz, yaw,
                          default_intrinsics(w, h, fov), force=force, stride_m=stride_m, report=report)


def import_tum(root: Path, out: Path, *, force: bool = False, stride_m: float | None = None, env: str | None = None,
               condition: str = "unknown", licence: str = "see dataset", report: ImportReport | None = None,
               max_gap: float = MAX_GAP_S, time_offset: float = 0.0):
    """A TUM RGB-D-style sequence: `rgb.txt` (`<t> rgb/<t>.png`) and `groundtruth.txt` (TUM)."""
    root = Path(root)
    report = report or ImportReport(found="TUM: rgb.txt + groundtruth.txt")
    t, files = _images_list(root / "rgb.txt", root)
    _check_images(files, root / "rgb.txt")
    return _finish(out, root.name, env or root.name, condition, f"TUM {root}", licence, t, files,
                   read_tum(root / "groundtruth.txt"), force, stride_m, report,
                   max_gap=max_gap, time_offset=time_offset)


def import_openloris(root: Path, out: Path, *, force: bool = False, stride_m: float | None = None,
                     report: ImportReport | None = None, max_gap: float = MAX_GAP_S, time_offset: float = 0.0,
                     **_):
    """OpenLORIS-Scene sequence folder (e.g. office1-1/): `color.txt`, `color/<t>.png`, `groundtruth.txt`."""
    root = Path(root)
    report = report or ImportReport(found="OpenLORIS: color.txt + groundtruth.txt")
    t, files = _images_list(root / "color.txt", root)
    _check_images(files, root / "color.txt")
    env = root.name.split("-")[0].rstrip("0123456789") or root.name
    return _finish(out, root.name, env, root.name, f"OpenLORIS-Scene {root.name}", "CC BY-NC-SA 4.0 (OpenLORIS-Scene)",
                   t, files, read_tum(root / "groundtruth.txt"), force, stride_m, report, fov=69.4,
                   max_gap=max_gap, time_offset=time_offset)


def import_kitti(root: Path, out: Path, *, sequence: str = "00", camera: str = "image_0", force: bool = False,
                 stride_m: float | None = None, report: ImportReport | None = None, max_gap: float = MAX_GAP_S,
                 time_offset: float = 0.0, **_):
    """KITTI odometry: `poses/XX.txt`, `sequences/XX/times.txt`, `sequences/XX/image_0/000000.png`."""
    root = Path(root)
    report = report or ImportReport(found=f"KITTI odometry sequence {sequence}, {camera}")
    seq = root / "sequences" / sequence
    track = read_kitti(root / "poses" / f"{sequence}.txt", seq / "times.txt")
    files = [seq / camera / f"{i:06d}.png" for i in range(len(track.t))]
    _check_images(files, seq / camera)
    return _finish(out, f"kitti-{sequence}", f"kitti-{sequence}", "unknown", f"KITTI odometry {sequence}",
                   "CC BY-NC-SA 3.0 (KITTI)", track.t, files, track, force, stride_m, report, fov=81.0,
                   max_gap=max_gap, time_offset=time_offset)


def import_euroc(root: Path, out: Path, *, camera: str = "cam0", force: bool = False, stride_m: float | None = None,
                 report: ImportReport | None = None, max_gap: float = MAX_GAP_S,
                 time_offset: float = 0.0, **_):
    """EuRoC/ASL: `mav0/<cam>/data.csv` (`#timestamp [ns],filename`), `mav0/<cam>/data/`, and
    `mav0/state_groundtruth_estimate0/data.csv`."""
    root = Path(root)
    report = report or ImportReport(found=f"EuRoC/ASL mav0/{camera}")
    listing = root / "mav0" / camera / "data.csv"
    if not listing.is_file():
        raise InputError(listing, "file not found", "point at the folder holding mav0/")
    t, files = [], []
    for line_no, line in enumerate(listing.read_text().splitlines(), start=1):
        if not line.strip() or line.startswith("#"):
            continue
        parts = [p.strip() for p in line.split(",")]
        if len(parts) != 2:
            raise InputError(listing, f"line {line_no}: expected 'timestamp,filename'")
        t.append(int(parts[0]) * 1e-9)
        files.append(listing.parent / "data" / parts[1])
    if np.any(np.diff(t) < 0):
        raise InputError(listing, "timestamps out of order", "sort by time")
    _check_images(files, listing)
    track = read_euroc_gt(root / "mav0" / "state_groundtruth_estimate0" / "data.csv")
    return _finish(out, root.name, root.name, "unknown", f"EuRoC {root.name}", "see dataset", np.array(t), files,
                   track, force, stride_m, report,
                   max_gap=max_gap, time_offset=time_offset)


def import_folder(root: Path, out: Path, *, poses: Path | None = None, pose_format: str = "tum", force: bool = False,
                  stride_m: float | None = None, report: ImportReport | None = None, max_gap: float = MAX_GAP_S,
                  time_offset: float = 0.0, **_):
    """A folder of images named by their time stamp in seconds (`<t>.png`/`.jpg`) and a pose file
    (TUM or EuRoC; default `poses.txt` beside the images)."""
    root = Path(root)
    files = sorted([p for p in root.iterdir() if p.suffix.lower() in (".png", ".jpg", ".jpeg")],
                   key=lambda p: float(p.stem) if p.stem.replace(".", "", 1).isdigit() else -1)
    bad = [p for p in files if not p.stem.replace(".", "", 1).isdigit()]
    if bad:
        raise InputError(bad[0], "image name is not a time stamp", "name images <seconds>.png")
    pose_path = Path(poses) if poses else root / "poses.txt"
    track = read_tum(pose_path) if pose_format == "tum" else read_euroc_gt(pose_path)
    report = report or ImportReport(found=f"folder of images + {pose_format} poses {pose_path.name}")
    return _finish(out, root.name, root.name, "unknown", f"folder {root}", "see dataset",
                   np.array([float(p.stem) for p in files]), files, track, force, stride_m, report,
                   max_gap=max_gap, time_offset=time_offset)


FORMATS = (
    Format("openloris", import_openloris, "OpenLORIS-Scene sequence folder: color.txt, color/, groundtruth.txt",
           TIME_OPTIONS),
    Format("tum", import_tum, "TUM RGB-D: rgb.txt, groundtruth.txt", TIME_OPTIONS),
    Format("kitti", import_kitti, "KITTI odometry: poses/XX.txt, sequences/XX/{times.txt,image_0/}",
           (Option("sequence", "KITTI sequence (default 00)"), Option("camera", "KITTI camera folder (default image_0)"))
           + TIME_OPTIONS),
    Format("euroc", import_euroc, "EuRoC/ASL: mav0/cam0/data.csv, mav0/state_groundtruth_estimate0/data.csv",
           (Option("camera", "EuRoC camera (default cam0)"),) + TIME_OPTIONS),
    Format("folder", import_folder, "images named <seconds>.png and a TUM (or EuRoC) pose file",
           (Option("poses", "pose file (default poses.txt beside the images)", Path),
            Option("pose_format", "pose file format (default tum)", str, ("tum", "euroc"))) + TIME_OPTIONS),
)
