"""The generic ONNX backend on a tiny graph the test builds itself, and its one-line errors."""

import json
from pathlib import Path

import cv2
import numpy as np
import onnx
import pytest
from onnx import TensorProto, helper, numpy_helper

from topobench_sim.errors import InputError
from topobench_sim.vpr import get_model
from topobench_sim.vpr.onnx_model import OnnxModel

from tests.conftest import topobench as run  # in-process: the CLI without process start-up

W = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, -1.0, 0.5]], np.float32)


def tiny_model(folder: Path, nhwc: bool = False, **sidecar_overrides) -> Path:
    """A 1×1 convolution from RGB to 4 channels on 8×8 inputs (NCHW, or NHWC with `nhwc`),
    with a sidecar for mean pooling."""
    x = helper.make_tensor_value_info("pixels", TensorProto.FLOAT, ["N", 8, 8, 3] if nhwc else ["N", 3, 8, 8])
    y = helper.make_tensor_value_info("features", TensorProto.FLOAT, ["N", 4, 8, 8])
    nodes = [helper.make_node("Transpose", ["pixels"], ["nchw"], perm=[0, 3, 1, 2])] if nhwc else []
    nodes.append(helper.make_node("Conv", ["nchw" if nhwc else "pixels", "w"], ["features"], kernel_shape=[1, 1]))
    graph = helper.make_graph(nodes, "tiny", [x], [y], [numpy_helper.from_array(W[:, :, None, None], "w")])
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 17)])
    model.ir_version = 8
    path = folder / "tiny.onnx"
    onnx.save(model, str(path))
    sidecar = {"schema_version": 1, "name": "tiny", "input": "pixels", "output": "features", "layout": "NCHW",
               "size": [8, 8], "input_scale": 255.0, "mean": [0.5, 0.5, 0.5], "std": [0.25, 0.25, 0.25],
               "pooling": "mean", "dim": 4, "licence": "CC0-1.0"}
    sidecar.update(sidecar_overrides)
    path.with_suffix(".json").write_text(json.dumps(sidecar))
    return path


def test_tiny_graph_matches_numpy(tmp_path):
    model = get_model(str(tiny_model(tmp_path)))
    rng = np.random.default_rng(0)
    imgs = [rng.integers(0, 256, (8, 8, 3), dtype=np.uint8) for _ in range(5)]
    got = model.embed(imgs, batch=2)
    want = []
    for im in imgs:
        x = (im.astype(np.float32) / 255.0 - 0.5) / 0.25
        v = (x.reshape(-1, 3) @ W.T).mean(axis=0)
        want.append(v / np.linalg.norm(v))
    assert got.dtype == np.float32 and got.shape == (5, 4)
    np.testing.assert_allclose(got, np.array(want), rtol=1e-5, atol=1e-6)
    assert model.id.startswith("tiny-") and model.dim == 4


@pytest.mark.parametrize("layout", ["NCHW", "NHWC"])
def test_preprocessing_gives_the_bits_of_the_plain_array_expression(tmp_path, layout):
    # The tensor is filled channel by channel in place; the bits must be those of (x / scale − mean) / std
    # on the stacked float32 images, or every stored descriptor (and the pinned manifest) would move.
    model = get_model(str(tiny_model(tmp_path, nhwc=layout == "NHWC", layout=layout, mean=[0.485, 0.456, 0.406], std=[0.229, 0.224, 0.225])))
    rng = np.random.default_rng(1)
    imgs = [rng.integers(0, 256, (8, 8, 3), dtype=np.uint8) for _ in range(3)] + [rng.integers(0, 256, (16, 12, 3), dtype=np.uint8)]
    x = np.stack([im if im.shape[:2] == (8, 8) else cv2.resize(im, (8, 8), interpolation=cv2.INTER_AREA)
                  for im in imgs]).astype(np.float32)
    want = (x / 255.0 - np.array([0.485, 0.456, 0.406], np.float32)) / np.array([0.229, 0.224, 0.225], np.float32)
    got = model.preprocess(imgs)
    assert got.dtype == np.float32 and got.flags.c_contiguous
    assert np.array_equal(got, want.transpose(0, 3, 1, 2) if layout == "NCHW" else want)


def test_an_image_that_is_not_rgb_is_refused_by_name(tmp_path):
    model = get_model(str(tiny_model(tmp_path)))
    for bad in (np.zeros((8, 8), np.uint8), np.zeros((8, 8, 1), np.uint8), np.zeros((8, 8, 4), np.uint8)):
        with pytest.raises(ValueError, match=r"image 1 has shape .* RGB images \(H, W, 3\)"):
            model.preprocess([np.zeros((8, 8, 3), np.uint8), bad])


def test_images_of_another_size_are_resized(tmp_path):
    model = get_model(str(tiny_model(tmp_path)))
    flat = np.full((32, 48, 3), 200, np.uint8)
    np.testing.assert_allclose(model.embed([flat]), model.embed([np.full((8, 8, 3), 200, np.uint8)]), atol=1e-6)


@pytest.mark.parametrize("override,expected", [
    ({"dim": 7}, "field 'dim': the graph gives 4-D descriptors, the sidecar says 7"),
    ({"output": "logits"}, "field 'output': the graph has no output 'logits'"),
    ({"input": "image"}, "field 'input': the graph has no input 'image'"),
    ({"size": [16, 16]}, "field 'size': the graph takes 8×8"),
    ({"layout": "NHWC"}, "field 'layout'"),
    ({"pooling": "max"}, "field 'pooling': unknown value 'max'"),
    ({"colour": "rgb"}, "field 'colour': unknown field"),
])
def test_sidecar_that_does_not_match_the_graph(tmp_path, override, expected):
    path = tiny_model(tmp_path, **override)
    with pytest.raises(InputError) as err:
        OnnxModel(path)
    assert str(path.with_suffix(".json")) in str(err.value)
    assert expected in str(err.value)


def test_corrupt_onnx_file(tmp_path):
    path = tiny_model(tmp_path)
    path.write_bytes(path.read_bytes()[:40])
    with pytest.raises(InputError, match="not a loadable ONNX model"):
        OnnxModel(path)


def test_missing_sidecar(tmp_path):
    path = tiny_model(tmp_path)
    path.with_suffix(".json").unlink()
    with pytest.raises(InputError, match="sidecar JSON not found"):
        OnnxModel(path)


def test_cli_reports_a_corrupt_model_in_one_line(tmp_path):
    path = tiny_model(tmp_path)
    path.write_bytes(b"not an onnx graph")
    trav = tmp_path / "t"
    (trav / "images").mkdir(parents=True)
    out = run("embed", str(trav), "--model", str(path))
    assert out.returncode == 2
    assert len(out.stderr.strip().splitlines()) == 1


def test_unknown_model_name():
    with pytest.raises(InputError, match="unknown VPR model.*effnet-lite0-gem"):
        get_model("netvlad-9000")
