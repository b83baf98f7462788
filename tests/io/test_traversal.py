"""Traversal folders: round trip and one-line errors naming file and field."""

from pathlib import Path

import pytest

from topobench_sim.errors import InputError
from topobench_sim.io.traversal import read_traversal, write_traversal
from topobench_sim.records import Frame, Intrinsics, Traversal, TraversalMeta


def _make(tmp_path: Path) -> Path:
    folder = tmp_path / "office-day"
    (folder / "images").mkdir(parents=True)
    frames = []
    for i in range(3):
        (folder / "images" / f"{i}.png").write_bytes(b"png")
        frames.append(Frame(i, 0.5 * i, f"images/{i}.png", float(i), 0.0, 1.2, 0.1, float(i)))
    meta = TraversalMeta("office", "day", Intrinsics(64, 48, 40.0, 40.0, 32.0, 24.0), "test", "CC0-1.0")
    write_traversal(Traversal("office-day", meta, tuple(frames)), folder)
    return folder


def test_round_trip_keeps_every_value(tmp_path):
    folder = _make(tmp_path)
    trav = read_traversal(folder)
    assert trav.name == "office-day"
    assert trav.frames[2] == Frame(2, 1.0, "images/2.png", 2.0, 0.0, 1.2, 0.1, 2.0)
    assert trav.meta.intrinsics.width == 64
    again = tmp_path / "copy" / "office-day"
    write_traversal(trav, again)
    assert (again / "frames.csv").read_bytes() == (folder / "frames.csv").read_bytes()


def _edit(folder: Path, old: str, new: str, name: str = "frames.csv") -> None:
    p = folder / name
    p.write_text(p.read_text().replace(old, new, 1))


@pytest.mark.parametrize("old,new,expected", [
    ("index,t,image", "idx,t,image", "header"),
    ("0.0,images/1.png,1.0", "nan,images/1.png,1.0", "column 't': nan is not finite"),
    ("1.0,images/2.png", "0.1,images/2.png", "timestamps out of order"),
    ("images/2.png", "images/missing.png", "images/missing.png does not exist"),
])
def test_bad_frames_name_file_line_and_column(tmp_path, old, new, expected):
    folder = _make(tmp_path)
    text = (folder / "frames.csv").read_text()
    if old not in text:  # pose columns: replace within the second data row instead
        lines = text.splitlines()
        cols = lines[2].split(",")
        cols[1] = "nan"
        lines[2] = ",".join(cols)
        (folder / "frames.csv").write_text("\n".join(lines) + "\n")
    else:
        _edit(folder, old, new)
    with pytest.raises(InputError) as err:
        read_traversal(folder)
    assert str(folder / "frames.csv") in str(err.value)
    assert expected in str(err.value)


def test_newer_schema_is_refused(tmp_path):
    folder = _make(tmp_path)
    _edit(folder, '"schema_version": 1', '"schema_version": 9', "meta.json")
    with pytest.raises(InputError, match="schema version 9 is not supported"):
        read_traversal(folder)


def test_unknown_meta_field_is_an_error(tmp_path):
    folder = _make(tmp_path)
    _edit(folder, '"env"', '"enviroment"', "meta.json")
    with pytest.raises(InputError, match="field 'enviroment': unknown field"):
        read_traversal(folder)


def test_missing_folder(tmp_path):
    with pytest.raises(InputError, match="traversal folder not found"):
        read_traversal(tmp_path / "nope")


def test_a_camera_record_round_trips_and_old_meta_json_reads_without_one(tmp_path):
    from dataclasses import replace

    from topobench_sim.render.camera import CameraEffects, CameraPipeline
    from topobench_sim.render.lens import Lens

    folder = _make(tmp_path)
    before = (folder / "meta.json").read_bytes()
    old = read_traversal(folder)
    assert old.meta.camera is None and b'"camera"' not in before
    write_traversal(old, tmp_path / "again")
    assert (tmp_path / "again" / "meta.json").read_bytes() == before  # unchanged without a camera model
    camera = CameraPipeline(CameraEffects(), Lens("fisheye", 180), 64, 48, seed=4).describe()
    with_cam = replace(old, meta=replace(old.meta, camera=camera))
    write_traversal(with_cam, tmp_path / "cam")
    back = read_traversal(tmp_path / "cam", check_images=False)
    assert back.meta.camera == camera and back.meta == with_cam.meta


def test_a_camera_record_must_be_an_object(tmp_path):
    folder = _make(tmp_path)
    _edit(folder, '"licence"', '"camera": [1, 2], "licence"', "meta.json")
    with pytest.raises(InputError, match="field 'camera': expected a JSON object"):
        read_traversal(folder)
