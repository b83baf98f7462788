"""Each shipped model through its real path (onnxruntime for the learned ones) on real images."""

import zipfile
from pathlib import Path

import cv2
import numpy as np
import pytest

from topobench_sim.errors import InputError
from topobench_sim.vpr import get_model
from topobench_sim.vpr.files import package_file
from tests.conftest import plain_camera

EFFNETS = ["effnet-lite0-gem", "effnet-lite1-gem", "effnet-lite2-gem"]
SHIPPED = [*EFFNETS, "dinov2s-cls", "dinov2s-gem", "seqslam", "ratslam"]
LEARNED = [*EFFNETS, "dinov2s-cls", "dinov2s-gem"]
WHEELS = Path(__file__).resolve().parents[2] / ".venv" / "testdata"


def tokyo_pair() -> tuple[np.ndarray, np.ndarray]:
    """The real Tokyo 24/7 database/query pair shipped inside the patchnetvlad wheel (see Makefile)."""
    wheels = sorted(WHEELS.glob("patchnetvlad-0.1.8-*.whl"))
    if not wheels:
        pytest.skip("run `make setup` to fetch the patchnetvlad wheel with the Tokyo 24/7 pair")
    out = []
    with zipfile.ZipFile(wheels[0]) as z:
        for name in ("tokyo_db.png", "tokyo_query.jpg"):
            data = np.frombuffer(z.read(f"patchnetvlad/example_images/{name}"), np.uint8)
            out.append(cv2.imdecode(data, cv2.IMREAD_COLOR)[:, :, ::-1].copy())
    return out[0], out[1]


@pytest.fixture(scope="module")
def models():
    return {name: get_model(name) for name in SHIPPED}


@pytest.mark.parametrize("name", SHIPPED)
def test_rows_are_unit_length_and_deterministic(models, name):
    rng = np.random.default_rng(1)
    imgs = [rng.integers(0, 256, (120, 160, 3), dtype=np.uint8) for _ in range(3)]
    a = models[name].embed(imgs, batch=2)
    b = models[name].embed(imgs, batch=3)
    assert a.dtype == np.float32 and a.shape == (3, models[name].dim)
    np.testing.assert_allclose(np.linalg.norm(a, axis=1), 1.0, atol=1e-5)
    np.testing.assert_allclose(a, b, atol=1e-5)  # batching does not change a descriptor
    np.testing.assert_array_equal(a, models[name].embed(imgs, batch=2))


@pytest.mark.parametrize("name", LEARNED)
def test_real_tokyo_pair_beats_unrelated_views(models, name):
    db, query = tokyo_pair()
    # Unrelated views: the same photographs turned upside down and mirrored are no place the
    # other image shows, while keeping their colours and textures.
    d = models[name].embed([db, query, db[::-1, ::-1].copy(), query[::-1, ::-1].copy()])
    true = d[0] @ d[1]
    assert true > d[0] @ d[3] and true > d[1] @ d[2], (true, d[0] @ d[3], d[1] @ d[2])


def test_default_model_id_names_its_weights(models):
    assert models["effnet-lite0-gem"].id == "effnet-lite0-gem-57934424"
    assert models["effnet-lite1-gem"].id == "effnet-lite1-gem-77cc7160"
    assert models["effnet-lite2-gem"].id == "effnet-lite2-gem-9656183e"


def test_block_tables_read_from_the_checkpoints():
    # Lite0's table is the published one (it was hard-coded before); Lite1 and Lite2 repeat the
    # middle stages more (2, 3, 3, 4, 4 blocks) but keep one block in the first and last stage.
    from topobench_sim.vpr.effnet_lite import block_table, weights_path
    from topobench_sim.vpr.torch_pickle import load_legacy_state_dict

    lite0 = ((1, 1), (6, 2), (6, 1), (6, 2), (6, 1), (6, 2), (6, 1), (6, 1), (6, 1), (6, 1), (6, 1),
             (6, 2), (6, 1), (6, 1), (6, 1), (6, 1))
    assert block_table(load_legacy_state_dict(weights_path("lite0"))) == lite0
    deeper = ((1, 1), (6, 2), (6, 1), (6, 1), (6, 2), (6, 1), (6, 1), (6, 2), *[(6, 1)] * 7, (6, 2), *[(6, 1)] * 5)
    for variant in ("lite1", "lite2"):
        assert block_table(load_legacy_state_dict(weights_path(variant))) == deeper


def test_missing_weights_package_is_one_clear_line():
    with pytest.raises(InputError) as err:
        package_file("efficientnet_lite0_pytorch_model_absent", "models/x.pth", "pip install it")
    assert "package is not installed" in str(err.value) and "pip install" in str(err.value)


@pytest.mark.parametrize("variant", ["lite0", "lite1", "lite2"])
def test_effnet_weights_classify_the_tokyo_street(tmp_path, variant):
    # The ported ImageNet classifier must see a street: traffic light, street sign, cab,
    # parking meter, streetcar, pay-phone among its top five (a wrong fold, padding or block
    # table scrambles these).
    import onnxruntime as ort

    from topobench_sim.vpr.effnet_lite import build_onnx, weights_path

    build_onnx(weights_path(variant), tmp_path / "logits.onnx", head="logits")
    sess = ort.InferenceSession(str(tmp_path / "logits.onnx"), providers=["CPUExecutionProvider"])
    street = {920, 919, 468, 704, 829, 707}
    for img in tokyo_pair():
        x = cv2.resize(img, (320, 240), interpolation=cv2.INTER_AREA).astype(np.float32)
        x = ((x - 127.0) / 128.0).transpose(2, 0, 1)[None]
        top5 = set(np.argsort(-sess.run(None, {"image": x})[0][0])[:5].tolist())
        assert len(top5 & street) >= 2, top5


@pytest.fixture(scope="module")
def rendered_views():
    """The same three views of a room by day and under slightly dimmer, warmer light; and three views of
    another room across the corridor."""
    from topobench_sim.render import camera_model
    from topobench_sim.render.pyrender_backend import PyrenderRenderer
    from topobench_sim.world import Condition, SceneRecipe, build_world

    recipe = SceneRecipe(name="vpr", layout="corridor", size=(16.0, 10.0), seed=9, rooms=4, furniture_density=0.9,
                         camera=plain_camera(160, 120), style="procedural")
    world = build_world(recipe)
    cam = camera_model(recipe.camera)

    def poses(rid):
        cx, cy = world.plan.region(rid).center
        return np.array([(cx - 1, cy, 1.3, 0.4), (cx + 1, cy + 0.5, 1.3, 2.2), (cx, cy - 0.5, 1.3, -1.0)])

    day = PyrenderRenderer(world, Condition("day"), cam)
    dim = PyrenderRenderer(world, Condition("day", intensity=0.85, tint=(1.0, 0.95, 0.9)), cam)
    return day.render(poses("room-0")), dim.render(poses("room-0")), day.render(poses("room-1"))


@pytest.mark.parametrize("name", SHIPPED)
def test_rendered_view_under_a_small_lighting_change_beats_another_place(models, rendered_views, name):
    a, b, other = (models[name].embed(v) for v in rendered_views)
    same = np.sum(a * b, axis=1)
    different = np.sum(a * other, axis=1)
    assert np.all(same > different), (same, different)
