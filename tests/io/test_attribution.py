"""A split credits what its images show: ATTRIBUTION.md and attribution.json list every catalog
asset a rendered traversal used (library, model, creator, licence), and `verify` names an asset
library that is not installed as the split recorded it."""

import json

from topobench_sim.assets import load_assets
from topobench_sim.check import library_differences
from topobench_sim.io.attribution import write_attribution
from topobench_sim.io.traversal import read_meta

from tests.conftest import topobench as run

SCENE = """name: credits
layout: corridor
size: [16, 8]
seed: 4
rooms: 4
camera: {width: 48, height: 36, fov_deg: 75, height_m: 1.3, lens: {kind: pinhole, fov_deg: 75}, effects: off}
"""


def test_a_split_credits_every_asset_its_traversals_show(fixture_assets, tmp_path):
    scene = tmp_path / "credits.yaml"
    scene.write_text(SCENE)
    split = tmp_path / "split"
    r = run("world", "render", str(scene), "--route", "room-0,corridor-1,room-3", "--spacing", "2.0", "--quiet",
            "--out", str(split / "traversals" / "credits-day"))
    assert r.returncode == 0, r.stderr
    meta = read_meta(split / "traversals" / "credits-day" / "meta.json")
    assets = load_assets()
    assert meta.attribution and all(c["library"] in assets.libraries for c in meta.attribution)
    write_attribution(split, assets.digests())
    doc = json.loads((split / "attribution.json").read_text())
    assert doc["traversals"] == [{"traversal": "traversals/credits-day", "licence": meta.licence, "source": meta.source}]
    keys = {(c["library"], c["kind"], c["id"]) for c in doc["assets"]}
    assert keys == {(c["library"], c["kind"], c["id"]) for c in meta.attribution}  # each credit once
    for c in doc["assets"]:
        lib = assets.libraries[c["library"]]
        if c["kind"] == "model":
            assert c["creator"] == lib.models[c["id"]].creator
        assert c["licence"] == lib.licence and doc["libraries"][c["library"]]["sha256"] == lib.sha256
    text = (split / "ATTRIBUTION.md").read_text()
    some = next(c for c in doc["assets"] if c["kind"] == "model")
    assert some["creator"] in text and "Creative Commons Attribution 3.0" in text and "traversals/credits-day" in text


def test_verify_names_a_library_not_installed_as_recorded(fixture_assets):
    digests = load_assets().digests()
    assert library_differences({"asset_sha256": digests}) == []
    name = sorted(digests)[0]
    changed = dict(digests, **{name: "0" * 64})
    (line,) = library_differences({"asset_sha256": changed})
    assert line.startswith(f"asset library {name}: sha256 {digests[name][:12]}") and "000000000000" in line
    (line,) = library_differences({"asset_sha256": {"Elsewhere": "1" * 64}})
    assert line.startswith("asset library Elsewhere: not installed here")
