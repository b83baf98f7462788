"""A habitat-style .glb (our own world exported y-up) rendered along a trajectory in habitat's frame."""

import math

import cv2
import numpy as np
from scipy.spatial.transform import Rotation

from topobench_sim.adapters.habitat import habitat_to_ours
from topobench_sim.io.traversal import read_traversal
from topobench_sim.world import SceneRecipe, build_world
from topobench_sim.world.export import export_glb

from tests.conftest import topobench as run  # in-process: the CLI without process start-up
from tests.conftest import plain_camera



def test_frame_conversion_matches_the_reference_rule():
    # An agent at habitat (1, 1.5, −2), rotated by θ about +y, faces habitat (−sin θ, 0, −cos θ).
    theta = 0.4
    q = Rotation.from_euler("y", [[theta]]).as_quat()
    xyz, yaw = habitat_to_ours(np.array([[1.0, 1.5, -2.0]]), q)
    np.testing.assert_allclose(xyz, [[1.0, 2.0, 1.5]])
    assert math.isclose(yaw[0], theta + math.pi / 2, abs_tol=1e-9)


def test_render_a_trajectory_through_a_glb(tmp_path):
    world = build_world(SceneRecipe(name="h", layout="corridor", size=(12.0, 8.0), seed=1, rooms=4,
                                    camera=plain_camera(64, 48), style="procedural"))
    glb = export_glb(world, tmp_path / "scene.glb")
    c = world.plan.region("corridor-0").center
    lines = []
    for k in range(6):  # walk east along the corridor: our yaw 0 = habitat θ = −π/2
        q = Rotation.from_euler("y", [[-math.pi / 2]]).as_quat()[0]
        x, y = c[0] - 1 + 0.5 * k, c[1]
        lines.append(f"{k * 0.5} {x} 1.3 {-y} {q[0]} {q[1]} {q[2]} {q[3]}")
    (tmp_path / "scene.traj.txt").write_text("\n".join(lines) + "\n")
    out = tmp_path / "trav"
    r = run("import", "habitat", str(glb), "--out", str(out))
    assert r.returncode == 0, r.stderr
    trav = read_traversal(out)
    assert len(trav.frames) == 6
    np.testing.assert_allclose([f.y for f in trav.frames], c[1], atol=1e-9)
    np.testing.assert_allclose([f.yaw for f in trav.frames], 0.0, atol=1e-9)
    img = cv2.imread(str(out / trav.frames[2].image))
    assert img.std() > 5  # the corridor, not an empty frame

    # habitat-sim itself renders the same trajectory where it is installed; here it is not (conda only),
    # and asking for it is one line, exit 2, nothing written.
    try:
        import habitat_sim  # noqa: F401
    except ImportError:
        r = run("import", "habitat", str(glb), "--out", str(tmp_path / "hs"), "--renderer", "habitat")
        assert r.returncode == 2 and r.stderr.count("\n") == 1 and "habitat-sim is not installed" in r.stderr
        assert not (tmp_path / "hs").exists()
    else:
        r = run("import", "habitat", str(glb), "--out", str(tmp_path / "hs"), "--renderer", "habitat")
        assert r.returncode == 0, r.stderr
        assert len(read_traversal(tmp_path / "hs").frames) == 6
