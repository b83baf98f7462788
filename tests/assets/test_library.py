"""The Sweet Home 3D libraries read in their own format: properties files, catalogs, the default
material table inside the application's jar, OBJ/MTL (concave faces, window panes), the models
normalised to their catalog size and facing, the installer and `topobench assets`."""

import io
import tarfile
from pathlib import Path

import numpy as np
import pytest

from topobench_sim.assets import load_assets
from topobench_sim.assets.install import ar_members, deb_files, install
from topobench_sim.assets.library import default_materials_mtl, read_library
from topobench_sim.assets.models import build_model_mesh, face_budget
from topobench_sim.assets.obj import ear_clip, parse_mtl, read_obj
from topobench_sim.assets.properties import indexed, parse_properties
from tests.assets.sh3d_fixture import class_file, zip_bytes
from tests.conftest import topobench as run


def test_properties_read_as_java_does():
    text = ("# comment\n! also a comment\na = 1\nb: two \\\n    lines\nc\\ d=\\u00e9t\\u00e9\nlicence=\xa9 x\n"
            "name#3=Chair\nwidth#3=45.5\nname#12=Desk\n").encode("latin-1")
    p = parse_properties(text)
    assert p["a"] == "1" and p["b"] == "two lines" and p["c d"] == "été" and p["licence"] == "© x"
    assert indexed(p) == {3: {"name": "Chair", "width": "45.5"}, 12: {"name": "Desk"}}


def test_a_library_is_read_from_its_catalog(fixture_assets):
    lib = load_assets().libraries["Scopia"]
    door = lib.models["Scopia#door"]
    assert door.category == "Doors and windows" and door.door_or_window
    assert (door.width, door.depth, door.height) == pytest.approx((0.90, 0.04, 2.05))  # cm → m
    assert door.key == "Scopia:Scopia#door" and door.creator.startswith("Creator")
    assert lib.licence == "Creative Commons Attribution 3.0 © Fixture" and "test fixture" in lib.licence_text
    assert len(lib.sha256) == 64 and lib.sha256 == load_assets().digests()["Scopia"]


def test_the_default_materials_come_from_the_jars_obj_loader(tmp_path):
    mtl = "".join(f"newmtl m{i}\nKd 0.{i} 0.5 0.5\n" for i in range(12))
    jar = tmp_path / "app.jar"
    jar.write_bytes(zip_bytes({"com/eteks/sweethome3d/io/DefaultTexturesCatalog.properties":
                               b"id=x\nid#1=t\nimage#1=/t.jpg\nwidth#1=10\nheight#1=10\n",
                               "com/eteks/sweethome3d/j3d/OBJLoader.class": class_file(["newmtl", mtl, "other"])}))
    text = default_materials_mtl(read_library(jar))
    assert text == mtl and parse_mtl(text)["m3"].colour == (0.3, 0.5, 0.5)


def test_a_concave_face_is_clipped_into_ears_not_fanned():
    u = np.array([[0, 0, 0], [0.1, 0, 0], [0.1, 0.9, 0], [0.9, 0.9, 0], [0.9, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    tris = ear_clip(u)
    area = sum(0.5 * abs(np.cross(u[b] - u[a], u[c] - u[a])[2]) for a, b, c in tris)
    assert len(tris) == 6 and area == pytest.approx(0.28)  # a fan from vertex 0 would cover 1.0 − …


def test_obj_parts_per_material_with_negative_indices_and_made_normals():
    obj = b"""mtllib m.mtl
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
usemtl red
f -4 -3 -2 -1
g sweethome3d_window_pane_1
usemtl red
f 1 3 4
"""
    parts = read_obj(obj, lambda libs: {"red": parse_mtl("newmtl red\nKd 1 0 0\n")["red"]} if libs == ["m.mtl"] else {})
    red = next(p for p in parts if p.material.name == "red")
    pane = next(p for p in parts if p.material.name.startswith("sweethome3d_window_pane"))
    assert len(red.faces) == 2 and red.material.colour == (1.0, 0.0, 0.0)
    np.testing.assert_allclose(np.abs(red.normals), [[0, 0, 1]] * len(red.normals))  # from the faces
    assert pane.material.opacity < 0.5  # glass: the model reader leaves it out


def test_a_model_is_stretched_to_its_catalog_size_and_faces_plus_y(fixture_assets):
    a = load_assets()
    m = a.model("sweethome3d:eTeks#bed140x190")
    mesh = build_model_mesh(a.libraries[m.library], m, a.default_mtl)
    pos = np.concatenate([p.positions for p in mesh.parts])
    assert pos.min(axis=0) == pytest.approx([-m.width / 2, 0.0, 0.0], abs=1e-6)
    assert pos.max(axis=0) == pytest.approx([m.width / 2, m.depth, m.height], abs=1e-6)
    frame = a.model("sweethome3d:eTeks#doorFrame")
    fm = build_model_mesh(a.libraries[frame.library], frame, a.default_mtl)
    tri = fm.parts[0].positions[fm.parts[0].faces]
    front = [t for t in tri if np.allclose(t[:, 1], frame.depth)]  # the U face, at the front (model +z → +y)
    area = sum(0.5 * np.linalg.norm(np.cross(t[1] - t[0], t[2] - t[0])) for t in front)
    assert area == pytest.approx(0.28 * frame.width * frame.height, rel=1e-6)
    window = a.model("sweethome3d:eTeks#window85x163")
    wm = build_model_mesh(a.libraries[window.library], window, a.default_mtl)
    assert [p.material.name for p in wm.parts] == ["body"]  # the pane left out


def test_a_model_faces_its_front_and_is_not_mirrored(tmp_path):
    # A wedge in Sweet Home 3D's frame (x right, y up, front towards +z): tall at the front, with a
    # knob on the front at +x, on the right of someone facing it. In the item frame the front faces
    # +y, so someone facing it looks along −y and has −x on their right: the knob must land at −x.
    obj = b"""mtllib w.mtl
v 0 0 0
v 1 0 0
v 1 0.2 0
v 0 0.2 0
v 0 0 1
v 1 0 1
v 1 1 1
v 0 1 1
usemtl body
f 1 2 3 4
f 5 6 7 8
f 1 2 6 5
f 4 3 7 8
f 1 4 8 5
f 2 3 7 6
v 0.9 0.5 1.0
v 1.0 0.5 1.0
v 1.0 0.6 1.0
usemtl knob
f 9 10 11
"""
    props = ("id=W\nname=Wedges\nlicense=CC0\nid#1=wedge\nname#1=Wedge\ncategory#1=Office\nmodel#1=/w/w.obj\n"
             "width#1=100\ndepth#1=50\nheight#1=80\n").encode()
    lib_path = tmp_path / "Wedges.sh3f"
    lib_path.write_bytes(zip_bytes({"PluginFurnitureCatalog.properties": props, "w/w.obj": obj,
                                    "w/w.mtl": b"newmtl body\nKd 0.5 0.5 0.5\nnewmtl knob\nKd 1 0 0\n"}))
    lib = read_library(lib_path)
    mesh = build_model_mesh(lib, lib.models["wedge"])
    body = next(p for p in mesh.parts if p.material.name == "body")
    knob = next(p for p in mesh.parts if p.material.name == "knob")
    assert mesh.size == pytest.approx((1.0, 0.5, 0.8))
    tall = body.positions[body.positions[:, 2] > 0.7]
    assert tall[:, 1].min() == pytest.approx(0.5)  # the tall edge is the front: depth 0.5, item +y
    assert (knob.positions[:, 0] < -0.35).all() and (knob.positions[:, 1] > 0.45).all()
    tri = knob.positions[knob.faces[0]]
    normal = np.cross(tri[1] - tri[0], tri[2] - tri[0])
    assert normal[1] > 0  # a proper rotation: the knob's face, wound towards the front, still faces it


def test_heavy_models_are_simplified_to_their_budget():
    from topobench_sim.assets.library import CatalogModel
    from topobench_sim.assets.models import _budget
    from topobench_sim.assets.obj import MeshPart, ObjMaterial
    import trimesh

    sphere = trimesh.creation.icosphere(subdivisions=5)  # 20480 faces, one closed surface
    part = MeshPart(ObjMaterial("m"), sphere.vertices.astype(np.float32), sphere.vertex_normals.astype(np.float32),
                    np.zeros((len(sphere.vertices), 2), np.float32), sphere.faces.astype(np.int32))
    budget = face_budget(CatalogModel("l", "i", "n", "c", 1.0, 1.0, 1.0, 0.0, "m.obj"))
    (small,) = _budget([part], budget)
    assert len(small.faces) <= budget * 1.05 and np.linalg.norm(small.positions, axis=1) == pytest.approx(1.0, abs=0.05)


def test_a_budget_never_costs_a_model_its_thin_parts():
    from topobench_sim.assets.models import MIN_AREA_KEPT, _budget, _simplify, surface_area
    from topobench_sim.assets.obj import MeshPart, ObjMaterial
    import trimesh

    # a thin ring (a lamp's rim, a shelf's edge): decimated to its budget it folds into slivers
    ring = trimesh.creation.annulus(r_min=0.49, r_max=0.5, height=0.01, sections=200)
    part = MeshPart(ObjMaterial("m"), ring.vertices.astype(np.float32), ring.vertex_normals.astype(np.float32),
                    np.zeros((len(ring.vertices), 2), np.float32), ring.faces.astype(np.int32))
    assert surface_area(_simplify(part, 60)) < MIN_AREA_KEPT * surface_area(part)  # what the guard is for
    (kept,) = _budget([part], 60)
    assert surface_area(kept) >= MIN_AREA_KEPT * surface_area(part) and len(kept.faces) < len(part.faces)


def test_a_damaged_mesh_cache_entry_is_rebuilt(fixture_assets, tmp_path):
    from topobench_sim.assets.models import _cache_path, model_mesh

    a = load_assets()
    m = a.model("sweethome3d:eTeks#bed140x190")
    lib = a.libraries[m.library]
    first = model_mesh(lib, m, tmp_path, a.default_mtl)
    path = _cache_path(tmp_path, lib, m, None, a.default_mtl)
    path.write_bytes(b"PK\x03\x04 not a zip")
    again = model_mesh(lib, m, tmp_path, a.default_mtl)
    assert again.faces == first.faces and np.array_equal(again.parts[0].positions, first.parts[0].positions)
    assert _cache_path(tmp_path, lib, m, None, "") != path  # another default material table, another entry


def _deb(files: dict[str, bytes]) -> bytes:
    buf = io.BytesIO()
    with tarfile.open(fileobj=buf, mode="w:xz") as tar:
        for name, data in files.items():
            info = tarfile.TarInfo("./" + name)
            info.size = len(data)
            tar.addfile(info, io.BytesIO(data))
    members = {"debian-binary": b"2.0\n", "control.tar.xz": b"", "data.tar.xz": buf.getvalue()}
    out = b"!<arch>\n"
    for name, data in members.items():
        out += f"{name + '/':<16}{0:<12}{0:<6}{0:<6}{100644:<8}{len(data):<10}`\n".encode() + data + b"\n" * (len(data) % 2)
    return out


def test_a_deb_is_unpacked_in_python():
    data = _deb({"usr/share/sweethome3d/furniture/A.sh3f": b"one", "usr/share/doc/x": b"doc"})
    assert set(ar_members(data)) == {"debian-binary", "control.tar.xz", "data.tar.xz"}
    assert deb_files(data, ("usr/share/sweethome3d/furniture/*.sh3f",)) == {"A.sh3f": b"one"}


def test_install_refuses_an_unknown_deb_in_one_line(tmp_path):
    (tmp_path / "src").mkdir()
    (tmp_path / "src" / "other.deb").write_bytes(_deb({"usr/share/x": b"1"}))
    r = run("assets", "install", "--from", tmp_path / "src")
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "not one of the pinned packages" in r.stderr


def test_assets_list_shows_libraries_categories_licences_and_digests(fixture_assets):
    r = run("assets", "list")
    assert r.returncode == 0, r.stderr
    assert "Scopia: 12 models" in r.stdout and "licence: Creative Commons" in r.stdout and "sha256 " in r.stdout
    r = run("assets", "list", "--category", "Doors and windows", "--library", "sweethome3d")
    assert r.returncode == 0 and "sweethome3d:eTeks#doorFrame" in r.stdout


def test_a_missing_library_is_one_line_naming_the_install_command(tmp_path, monkeypatch):
    monkeypatch.setenv("TOPOBENCH_ASSETS", str(tmp_path / "none"))
    r = run("world", "build", "corridor-rooms", "--out", tmp_path / "w")
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "topobench assets install" in r.stderr
    assert not (tmp_path / "w").exists()


def test_a_library_changed_after_install_is_refused(fixture_libraries, tmp_path, monkeypatch):
    import shutil

    copy = tmp_path / "installed"
    shutil.copytree(fixture_libraries, copy)
    monkeypatch.setenv("TOPOBENCH_ASSETS", str(copy))
    lib = next(copy.rglob("Scopia.sh3f"))
    lib.write_bytes(lib.read_bytes() + b"tampered")
    r = run("assets", "list")
    assert r.returncode == 2 and "changed since it was installed" in r.stderr


def test_install_from_a_folder_of_libraries_records_each_with_its_digest(tmp_path, fixture_libraries, monkeypatch):
    from topobench_sim.assets.install import record_entries

    src = next(fixture_libraries.rglob("KatorLegaz.sh3f"))
    (tmp_path / "src").mkdir()
    Path(tmp_path / "src" / "KatorLegaz.sh3f").write_bytes(src.read_bytes())
    install(tmp_path / "src", progress=False, root=tmp_path / "assets")
    monkeypatch.setenv("TOPOBENCH_ASSETS", str(tmp_path / "assets"))
    (entry,) = record_entries()
    assert entry["name"] == "KatorLegaz" and entry["package"] == "local" and len(entry["sha256"]) == 64
