"""Traversal folders: `frames.csv` (index,t,image,x,y,z,yaw,s), `images/`, `meta.json` (DESIGN §2)."""

from __future__ import annotations

import csv
import io
import math
from dataclasses import asdict
from pathlib import Path

from topobench_sim.errors import InputError
from topobench_sim.io.atomic import write_json_atomic, write_text_atomic
from topobench_sim.io.fields import Fields, load_json, read_csv_rows
from topobench_sim.records import TRAVERSAL_SCHEMA, Frame, Intrinsics, Traversal, TraversalMeta

FRAMES_HEADER = ("index", "t", "image", "x", "y", "z", "yaw", "s")
_META_KEYS = frozenset({"schema_version", "name", "env", "condition", "intrinsics", "source", "licence", "camera",
                        "attribution"})
_CREDIT_KEYS = ("library", "id", "name", "creator", "licence", "kind")
_INTRINSICS_KEYS = frozenset({"width", "height", "fx", "fy", "cx", "cy"})


def read_meta(path: Path) -> TraversalMeta:
    """Read and validate a traversal's meta.json."""
    f = Fields(load_json(path), path)
    f.reject_unknown(_META_KEYS)
    f.schema("schema_version", TRAVERSAL_SCHEMA)
    k = f.obj("intrinsics")
    k.reject_unknown(_INTRINSICS_KEYS)
    intr = Intrinsics(width=k.int("width", minimum=1), height=k.int("height", minimum=1),
                      fx=k.float("fx", minimum=0.0), fy=k.float("fy", minimum=0.0),
                      cx=k.float("cx"), cy=k.float("cy"))
    camera = f.raw("camera", None)
    if camera is not None:
        f.obj("camera")  # an object (the camera model's description), or absent
    credits = []
    for i, c in enumerate(f.list("attribution", [])):
        cf = Fields(c, path, f"attribution[{i}]")
        cf.reject_unknown(set(_CREDIT_KEYS))
        credits.append({k: cf.str(k, "") for k in _CREDIT_KEYS})
    return TraversalMeta(env=f.str("env"), condition=f.str("condition"), intrinsics=intr,
                         source=f.str("source"), licence=f.str("licence"), camera=camera, attribution=tuple(credits))


def read_frames(path: Path, check_images: bool = True) -> tuple[Frame, ...]:
    """Read and validate frames.csv: exact header, consecutive indices, finite poses, monotone t and s."""
    path = Path(path)
    if not path.is_file():
        raise InputError(path, "file not found", "a traversal folder needs frames.csv")
    rows = read_csv_rows(path)
    if not rows:
        raise InputError(path, "empty file", f"the first line must be the header {','.join(FRAMES_HEADER)}")
    if tuple(rows[0]) != FRAMES_HEADER:
        raise InputError(path, f"header is {','.join(rows[0])!r}", f"it must be {','.join(FRAMES_HEADER)}")
    frames: list[Frame] = []
    for line_no, row in enumerate(rows[1:], start=2):
        where = f"line {line_no}"
        if len(row) != len(FRAMES_HEADER):
            raise InputError(path, f"{where}: {len(row)} columns", f"expected {len(FRAMES_HEADER)}")
        values: dict[str, float] = {}
        for name, text in zip(FRAMES_HEADER, row):
            if name == "image":
                continue
            try:
                values[name] = float(text)
            except ValueError:
                raise InputError(path, f"{where}, column '{name}': not a number: {text!r}") from None
            if not math.isfinite(values[name]):
                raise InputError(path, f"{where}, column '{name}': {text} is not finite",
                                 "drop the frame or fix its pose")
        index = int(values["index"])
        if index != values["index"] or index != len(frames):
            raise InputError(path, f"{where}, column 'index': {row[0]}", f"expected {len(frames)}: rows are numbered from 0")
        if frames and values["t"] < frames[-1].t:
            raise InputError(path, f"{where}, column 't': timestamps out of order", "sort frames by time")
        if values["s"] < 0 or (frames and values["s"] < frames[-1].s):
            raise InputError(path, f"{where}, column 's': travelled distance decreases or is negative",
                             "s is the cumulative distance along the traversal")
        image = row[2]
        if not image:
            raise InputError(path, f"{where}, column 'image': empty")
        if check_images and not (path.parent / image).is_file():
            raise InputError(path, f"{where}, column 'image': {image} does not exist",
                             "paths are relative to the traversal folder")
        frames.append(Frame(index=index, t=values["t"], image=image, x=values["x"], y=values["y"],
                            z=values["z"], yaw=values["yaw"], s=values["s"]))
    if not frames:
        raise InputError(path, "no frames", "a traversal needs at least one frame")
    return tuple(frames)


def read_traversal(folder: Path, check_images: bool = True) -> Traversal:
    """Read a traversal folder; its name is the folder name."""
    folder = Path(folder)
    if not folder.is_dir():
        raise InputError(folder, "traversal folder not found", "check the path")
    meta = read_meta(folder / "meta.json")
    frames = read_frames(folder / "frames.csv", check_images=check_images)
    return Traversal(name=folder.name, meta=meta, frames=frames)


def frames_csv_text(frames: tuple[Frame, ...] | list[Frame]) -> str:
    """Render frames as frames.csv text with full float precision (same records, same bytes)."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(FRAMES_HEADER)
    for fr in frames:
        writer.writerow([fr.index, repr(float(fr.t)), fr.image, repr(float(fr.x)), repr(float(fr.y)),
                         repr(float(fr.z)), repr(float(fr.yaw)), repr(float(fr.s))])
    return buf.getvalue()


def write_traversal(traversal: Traversal, folder: Path) -> None:
    """Write frames.csv and meta.json into `folder` (images are written by whoever made them)."""
    folder = Path(folder)
    meta = asdict(traversal.meta)
    meta = {"schema_version": meta.pop("schema_version"), "name": traversal.name, **meta}
    if meta["camera"] is None:  # traversals without a camera model keep their meta.json as it was
        del meta["camera"]
    if not meta["attribution"]:
        del meta["attribution"]  # a traversal of no third-party assets (a procedural world, a dataset)
    else:
        meta["attribution"] = list(meta["attribution"])
    write_json_atomic(folder / "meta.json", meta)
    write_text_atomic(folder / "frames.csv", frames_csv_text(traversal.frames))
