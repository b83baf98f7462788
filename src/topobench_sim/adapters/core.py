"""What every adapter shares: pose tracks, timestamp association (interpolation and slerp, a gap
limit), yaw from orientation or from travel, travelled distance, a report of every dropped frame,
and writing the traversal (images linked or copied) with nothing half-written."""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from topobench_sim.version import __version__
from topobench_sim.errors import InputError
from topobench_sim.io.atomic import link_or_copy, staged_dir
from topobench_sim.io.traversal import write_traversal
from topobench_sim.records import Frame, Intrinsics, Traversal, TraversalMeta

MAX_GAP_S = 0.5
YAW_FROM_TRAVEL_M = 1.0


@dataclass(frozen=True)
class PoseTrack:
    """Ground truth in our z-up frame: times (s, ascending), positions (n, 3), rotations or None
    (position-only ground truth, yaw then comes from the direction of travel)."""

    t: np.ndarray
    xyz: np.ndarray
    rot: Rotation | None

    def __post_init__(self) -> None:
        if len(self.t) != len(self.xyz):
            raise ValueError("one position per time")


@dataclass
class ImportReport:
    """Which frames were kept and why the others were dropped."""

    found: str = ""
    kept: int = 0
    dropped: Counter = field(default_factory=Counter)
    notes: list[str] = field(default_factory=list)  # what the import options changed

    def lines(self) -> list[str]:
        """Human-readable summary."""
        out = [f"layout: {self.found}"] if self.found else []
        out += self.notes
        out.append(f"kept {self.kept} frames")
        out += [f"dropped {n}: {why}" for why, n in sorted(self.dropped.items()) if n]
        return out


def check_track(t: np.ndarray, xyz: np.ndarray, path: Path, quat: np.ndarray | None = None) -> None:
    """Ground truth must be finite and in time order; one line naming the file otherwise."""
    if len(t) < 2:
        raise InputError(path, f"{len(t)} ground-truth poses", "need at least two to interpolate")
    bad = ~np.isfinite(np.c_[t, xyz] if quat is None else np.c_[t, xyz, quat]).all(axis=1)
    if bad.any():
        raise InputError(path, f"row {int(np.flatnonzero(bad)[0]) + 1}: NaN or infinite pose", "drop or fix that row")
    if np.any(np.diff(t) <= 0):
        raise InputError(path, f"row {int(np.flatnonzero(np.diff(t) <= 0)[0]) + 2}: timestamps out of order",
                         "ground truth must be sorted by time")


def associate(image_t: np.ndarray, track: PoseTrack, max_gap: float = MAX_GAP_S,
              report: ImportReport | None = None, time_offset: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pose at each image time (plus `time_offset`, the camera clock's lag behind the ground truth's):
    linear interpolation of position and slerp of rotation between the bracketing ground-truth poses,
    none where they are more than `max_gap` apart. Returns (kept mask, xyz (k, 3), yaw (k,) or NaN)."""
    report = report or ImportReport()
    if not (math.isfinite(max_gap) and max_gap > 0) or not math.isfinite(time_offset):
        raise InputError("--max-gap" if not max_gap > 0 else "--time-offset", "must be a finite number (gap > 0)")
    if time_offset:
        report.notes.append(f"image time stamps shifted by {time_offset:+g} s (--time-offset)")
    if max_gap != MAX_GAP_S:
        report.notes.append(f"ground-truth gap limit {max_gap:g} s instead of {MAX_GAP_S:g} s (--max-gap)")
    t = np.asarray(image_t, float) + time_offset
    outside = (t < track.t[0]) | (t > track.t[-1])
    idx = np.clip(np.searchsorted(track.t, t, side="right"), 1, len(track.t) - 1)
    gap = track.t[idx] - track.t[idx - 1]
    too_far = ~outside & (gap > max_gap)
    keep = ~outside & ~too_far
    report.dropped["outside the ground-truth time span"] += int(outside.sum())
    report.dropped[f"ground-truth gap over {max_gap:g} s"] += int(too_far.sum())
    tk = t[keep]
    xyz = np.stack([np.interp(tk, track.t, track.xyz[:, k]) for k in range(3)], axis=1)
    if track.rot is not None:
        rot = Slerp(track.t, track.rot)(tk)
        fwd = rot.apply([1.0, 0.0, 0.0])
        yaw = np.arctan2(fwd[:, 1], fwd[:, 0])
    else:
        yaw = np.full(len(tk), np.nan)
    return keep, xyz, yaw


def yaw_from_travel(xyz: np.ndarray, span: float = YAW_FROM_TRAVEL_M) -> np.ndarray:
    """Heading of each frame from its motion over about `span` metres (centred where it can be)."""
    s = travelled(xyz)
    yaw = np.zeros(len(xyz))
    for i in range(len(xyz)):
        a = int(np.searchsorted(s, s[i] - span / 2))
        b = min(len(xyz) - 1, int(np.searchsorted(s, s[i] + span / 2)))
        if b == a:
            b = min(len(xyz) - 1, a + 1)
            a = max(0, b - 1)
        d = xyz[b, :2] - xyz[a, :2]
        yaw[i] = math.atan2(d[1], d[0]) if np.hypot(*d) > 1e-9 else (yaw[i - 1] if i else 0.0)
    return yaw


def travelled(xyz: np.ndarray) -> np.ndarray:
    """Cumulative distance along a path (metres), starting at 0."""
    return np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(np.asarray(xyz), axis=0), axis=1))]


def thin_by_distance(s: np.ndarray, stride_m: float | None) -> np.ndarray:
    """Indices keeping one frame every `stride_m` metres of travel (all frames when None)."""
    if not stride_m:
        return np.arange(len(s))
    keep, last = [0], s[0]
    for i in range(1, len(s)):
        if s[i] - last >= stride_m:
            keep.append(i)
            last = s[i]
    return np.array(keep)


def write_imported(out: Path, name: str, env: str, condition: str, source: str, licence: str,
                   times: np.ndarray, images: Sequence[Path], xyz: np.ndarray, yaw: np.ndarray,
                   intrinsics: Intrinsics, force: bool = False,
                   convert: Callable[[Path, Path], None] | None = None, stride_m: float | None = None,
                   report: ImportReport | None = None) -> Traversal:
    """Write a traversal folder: images (linked, copied, or converted by `convert`), frames.csv, meta.json."""
    report = report or ImportReport()
    if len(images) < 2:
        raise InputError(source, f"only {len(images)} frames left after association", "check the time stamps")
    s_all = travelled(xyz)
    sel = thin_by_distance(s_all, stride_m)
    if stride_m:
        report.dropped[f"closer than {stride_m:g} m to the previous kept frame"] += len(s_all) - len(sel)
    report.kept = len(sel)
    s = travelled(xyz[sel])
    frames = []
    with staged_dir(out, force) as tmp:
        (tmp / "images").mkdir()
        for k, i in enumerate(sel):
            src = Path(images[i])
            rel = f"images/{k:06d}{'.png' if convert else src.suffix.lower()}"
            (convert or link_or_copy)(src, tmp / rel)
            frames.append(Frame(index=k, t=float(times[i]), image=rel, x=float(xyz[i, 0]), y=float(xyz[i, 1]),
                                z=float(xyz[i, 2]), yaw=float(yaw[i]), s=round(float(s[k]), 6)))
        meta = TraversalMeta(env=env, condition=condition, intrinsics=intrinsics,
                             source=f"{source} (imported by topobench-sim {__version__})", licence=licence)
        trav = Traversal(name, meta, tuple(frames))
        write_traversal(trav, tmp)
    return trav


def image_size(path: Path) -> tuple[int, int]:
    """(width, height) of an image file."""
    import cv2

    img = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if img is None:
        raise InputError(path, "not a readable image")
    return img.shape[1], img.shape[0]


def default_intrinsics(width: int, height: int, fov_deg: float = 69.0) -> Intrinsics:
    """Pinhole intrinsics from a field of view, for datasets whose calibration is not read."""
    fx = (width / 2) / math.tan(math.radians(fov_deg) / 2)
    return Intrinsics(width, height, fx, fx, width / 2, height / 2)


@dataclass(frozen=True)
class Option:
    """A keyword argument of an importer that the command line may set (`--name-with-dashes`)."""

    name: str
    help: str
    type: Callable[[str], Any] = str
    choices: tuple[str, ...] | None = None

    @property
    def flag(self) -> str:
        """The command-line flag."""
        return "--" + self.name.replace("_", "-")


@dataclass(frozen=True)
class Format:
    """One dataset layout: its name, importer and the options it takes besides root, out, force, stride_m."""

    name: str
    importer: Callable
    summary: str
    options: tuple[Option, ...] = ()


TIME_OPTIONS = (Option("max_gap", f"drop frames whose bracketing ground-truth poses are farther apart than this "
                       f"(s; default {MAX_GAP_S:g})", float),
                Option("time_offset", "add this to every image time stamp before association (s; default 0)", float))
