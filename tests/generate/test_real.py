"""Rebuilding a real split from a dataset root: rendered traversals written in OpenLORIS's layout."""

import json
from pathlib import Path

import cv2
import pytest
from scipy.spatial.transform import Rotation

from topobench_sim.check import check_split
from topobench_sim.io.split import read_split
from topobench_sim.render.traversal import render_route
from topobench_sim.routes import RouteSpec, plan_route
from topobench_sim.world import Condition, GeodesicOracle, SceneRecipe, TwinSpec, build_world

from tests.conftest import topobench as run  # in-process: the CLI without process start-up
from tests.conftest import plain_camera



def write_openloris(root: Path, world, route, condition) -> None:
    """A sequence folder exactly as OpenLORIS-Scene ships it: color/<t>.png, color.txt, groundtruth.txt."""
    imgs, _ = render_route(world, route, condition)
    (root / "color").mkdir(parents=True)
    t = 1560000000.0 + route.s / 2.0  # 0.25 s between frames: within the 0.5 s gap limit
    listing = []
    for ti, img in zip(t, imgs):
        rel = f"color/{ti:.6f}.png"
        cv2.imwrite(str(root / rel), img[:, :, ::-1])
        listing.append(f"{ti:.6f} {rel}")
    (root / "color.txt").write_text("\n".join(listing) + "\n")
    q = Rotation.from_euler("z", route.yaw[:, None]).as_quat()
    gt = ["#Time px py pz qx qy qz qw"]
    gt += [f"{ti - 0.02:.6f} {x:.6f} {y:.6f} 0 {a:.6f} {b:.6f} {c:.6f} {d:.6f}" for ti, (x, y), (a, b, c, d)
           in zip(t, route.xy, q)]
    gt.append(f"{t[-1] + 0.02:.6f} {route.xy[-1, 0]:.6f} {route.xy[-1, 1]:.6f} 0 {q[-1][0]} {q[-1][1]} {q[-1][2]} {q[-1][3]}")
    (root / "groundtruth.txt").write_text("\n".join(gt) + "\n")


@pytest.mark.slow
def test_generate_rebuilds_a_real_split_from_the_data_root(tmp_path):
    world = build_world(SceneRecipe(name="office", layout="corridor", size=(32.0, 10.0), seed=3, rooms=8,
                                    furniture_density=0.8, camera=plain_camera(160, 120), style="procedural",
                                    twins=(TwinSpec("room-0", "room-6", 1.0),)))
    oracle = GeodesicOracle(world.free)
    data = tmp_path / "openloris"
    # The map stays west of x = 16 m; the test walks on into room 6 (a twin of room 0) where it never went.
    m = plan_route(world, oracle, RouteSpec(("corridor-0", "room-0", "corridor-0", "room-1", "corridor-1", "room-2",
                                             "corridor-1", "room-3"), 0.5, seed=1))
    write_openloris(data / "office1-1", world, m, Condition("day"))
    t = plan_route(world, oracle, RouteSpec(("corridor-1", "corridor-0", "room-0", "corridor-0", "corridor-3", "room-6"),
                                            0.5, seed=2))
    write_openloris(data / "office1-2", world, t, Condition("dusk"))
    recipe = tmp_path / "real-tiny.yaml"
    recipe.write_text("name: real-tiny\nsource: openloris\nsetting: indoor\nt2: 0.35\nmodel: dinov2s-b6-vlad-small\n"
                      "pairs:\n  - {map: office1-1, tests: [office1-2]}\n")
    out = tmp_path / "split"
    r = run("generate", str(recipe), "--data", str(data), "--out", str(out), "--quiet")
    assert r.returncode == 0, r.stderr
    split = read_split(out)
    assert "P.O." in {c.type for c in split.cases}
    assert check_split(out) == []
    windows = json.loads((out / "generation" / "report.json").read_text())["windows"]
    assert windows.get("A.O.", 0) + windows.get("novel below τ_a", 0) > 0  # the walk into room 6 is novel
    assert split.recipe["source"] == "openloris" and split.recipe["setting"] == "indoor"
    s = run("stats", str(out))
    assert s.returncode == 0 and "| real-tiny | office | indoor |" in s.stdout


def test_missing_traversal_or_data_root_is_one_line(tmp_path):
    recipe = tmp_path / "r.yaml"
    recipe.write_text("name: r\nsource: openloris\nsetting: indoor\npairs:\n  - {map: office1-1, tests: [office1-2]}\n")
    r = run("generate", str(recipe), "--out", str(tmp_path / "s"))
    assert r.returncode == 2 and "needs the downloaded data" in r.stderr
    r = run("generate", str(recipe), "--data", str(tmp_path), "--out", str(tmp_path / "s"))
    assert r.returncode == 2 and "traversal 'office1-1'" in r.stderr and not (tmp_path / "s").exists()


@pytest.mark.parametrize("path", sorted((Path(__file__).resolve().parents[2] / "generators").glob("real-*.yaml")),
                         ids=lambda p: p.stem)
def test_every_shipped_real_recipe_loads(path):
    from topobench_sim.generate.real import is_real_recipe, load_real

    assert is_real_recipe(path)
    recipe = load_real(path)
    names = [n for m, tests in recipe.pairs for n in (m, *tests)]
    assert len(names) == len(set(names)), "a traversal appears twice"
