"""Rendering a tiny world end to end, as a user runs it: build, render, preview; same seed, same bytes."""

from pathlib import Path

import cv2
import numpy as np
import pytest
import trimesh

from topobench_sim.io.traversal import read_traversal

from tests.conftest import topobench as run  # in-process: the CLI without process start-up
from tests.conftest import topobench_process

TINY = """name: tiny
layout: corridor
size: [12, 8]
seed: 2
rooms: 4
camera: {width: 64, height: 48, fov_deg: 75, height_m: 1.3}
twins: [{source: room-0, target: room-2, fidelity: 1.0}]
"""


@pytest.fixture
def tiny(tmp_path) -> Path:
    p = tmp_path / "tiny.yaml"
    p.write_text(TINY)
    return p


def test_build_writes_a_loadable_glb_summary_and_map(tiny, tmp_path):
    r = run("world", "build", str(tiny), "--out", str(tmp_path / "w"))
    assert r.returncode == 0, r.stderr
    scene = trimesh.load(tmp_path / "w" / "world.glb")
    assert len(scene.geometry) > 10
    lo, hi = scene.bounds
    assert hi[1] - lo[1] == pytest.approx(2.65, abs=0.1)  # exported y-up: walls 2.6 m tall plus the ceiling slab
    assert (tmp_path / "w" / "map.png").read_bytes()[:4] == b"\x89PNG"


def test_render_a_traversal_end_to_end_and_reproducibly(tiny, tmp_path):
    args = ["world", "render", str(tiny), "--route", "room-0,corridor-1,room-3", "--condition", "dusk",
            "--spacing", "1.0", "--quiet"]
    a, b = tmp_path / "a" / "corridor-dusk", tmp_path / "b" / "corridor-dusk"
    r = run(*args, "--out", str(a))
    assert r.returncode == 0, r.stderr
    trav = read_traversal(a)
    assert trav.meta.condition == "dusk" and trav.meta.intrinsics.width == 64
    assert len(trav.frames) >= 8
    s = np.array([f.s for f in trav.frames])
    np.testing.assert_allclose(np.diff(s), 1.0, atol=1e-6)
    img = cv2.imread(str(a / trav.frames[3].image))
    assert img.shape == (48, 64, 3) and img.std() > 5  # a picture, not a blank
    assert not (a / "odometry.csv").exists()  # every split derives odometry from poses with its own noise model
    assert topobench_process(*args, "--out", str(b)).returncode == 0  # another process: the same bytes
    for rel in ["frames.csv", "meta.json"] + [f.image for f in trav.frames]:
        assert (a / rel).read_bytes() == (b / rel).read_bytes(), rel
    again = run(*args, "--out", str(a))
    assert again.returncode == 2 and "already exists" in again.stderr


def test_unknown_waypoint_is_one_line(tiny, tmp_path):
    r = run("world", "render", str(tiny), "--route", "room-0,lobby", "--out", str(tmp_path / "x"), "--quiet")
    assert r.returncode == 2 and "'lobby'" not in r.stdout
    assert "lobby: not a region id" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "x").exists()


def test_preview_draws_the_route(tiny, tmp_path):
    r = run("world", "preview", str(tiny), "--route", "room-0,room-3", "--out", str(tmp_path / "m.png"))
    assert r.returncode == 0, r.stderr
    assert cv2.imread(str(tmp_path / "m.png")).shape[0] > 100


def test_habitat_backend_without_habitat_sim_is_one_line(tiny, tmp_path):
    pytest.importorskip("pyrender")
    try:
        import habitat_sim  # noqa: F401
        pytest.skip("habitat-sim is installed here")
    except ImportError:
        pass
    r = run("world", "render", str(tiny), "--route", "room-0,room-3", "--renderer", "habitat",
            "--out", str(tmp_path / "h"), "--quiet")
    assert r.returncode == 2 and "habitat-sim is not installed" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def test_render_a_test_tour_driven_as_a_second_robot_would(tiny, tmp_path):
    args = ["world", "render", str(tiny), "--route", "room-0,corridor-1,room-3", "--seed", "2", "--quiet"]
    r = run(*args, "--test-motion", "--out", str(tmp_path / "t"))
    assert r.returncode == 0, r.stderr
    assert " s → " in r.stdout  # it says how long the drive took
    frames = read_traversal(tmp_path / "t").frames
    np.testing.assert_allclose([f.t for f in frames], np.arange(len(frames)))  # one keyframe a second
    ds = np.diff([f.s for f in frames])
    assert np.all(ds >= 0.3 - 1e-6) and np.all(ds <= 1.2 + 1e-6) and ds.std() > 0.02  # 0.3–1.2 m apart, varying
    (tmp_path / "g.yaml").write_text("name: g\ntest_motion: {spacing: [0.5, 0.5], camera_height: 0.5, pitch: -10}\n")
    r = run(*args, "--test-motion", str(tmp_path / "g.yaml"), "--out", str(tmp_path / "u"))
    assert r.returncode == 0, r.stderr
    frames = read_traversal(tmp_path / "u").frames
    np.testing.assert_allclose(np.diff([f.s for f in frames]), 0.5, atol=1e-6)
    assert {f.z for f in frames} == {0.5}
    assert read_traversal(tmp_path / "u").meta.camera["pitch_deg"] == -10.0
    (tmp_path / "h.yaml").write_text("name: h\n")
    r = run(*args, "--test-motion", str(tmp_path / "h.yaml"), "--out", str(tmp_path / "v"))
    assert r.returncode == 2 and "h.yaml: has no test_motion block" in r.stderr and not (tmp_path / "v").exists()
    r = run("world", "preview", str(tiny), "--route", "room-0,corridor-1,room-3", "--test-motion",
            "--out", str(tmp_path / "m.png"))
    assert r.returncode == 0, r.stderr
    assert cv2.imread(str(tmp_path / "m.png")).shape[0] > 100
