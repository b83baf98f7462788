"""The generic ONNX backend: any exported model as an `.onnx` file plus a sidecar JSON that says
how to feed it (input size, layout, mean/std) and how to read it (output, pooling)."""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from topobench_sim.errors import InputError
from topobench_sim.io.atomic import write_json_atomic
from topobench_sim.io.fields import Fields, load_json
from topobench_sim.vpr.images import resize
from topobench_sim.vpr.model import batches, l2_normalise

SIDECAR_SCHEMA = 1
POOLINGS = ("none", "gem", "mean", "cls", "gem-tokens")
LAYOUTS = ("NCHW", "NHWC")
_KEYS = frozenset({"schema_version", "name", "input", "output", "layout", "size", "resize", "input_scale",
                   "mean", "std", "pooling", "gem_p", "dim", "licence", "source"})


@dataclass(frozen=True)
class Sidecar:
    """How to feed and read one ONNX model. Pixels are divided by `input_scale`, then (x − mean)/std."""

    name: str
    input: str
    output: str
    layout: str
    size: tuple[int, int]
    resize: str
    input_scale: float
    mean: tuple[float, float, float]
    std: tuple[float, float, float]
    pooling: str
    gem_p: float
    dim: int
    licence: str
    source: str

    def to_json(self) -> dict:
        """The sidecar document."""
        return {"schema_version": SIDECAR_SCHEMA, "name": self.name, "input": self.input, "output": self.output,
                "layout": self.layout, "size": list(self.size), "resize": self.resize,
                "input_scale": self.input_scale, "mean": list(self.mean), "std": list(self.std),
                "pooling": self.pooling, "gem_p": self.gem_p, "dim": self.dim, "licence": self.licence,
                "source": self.source}


def sidecar_path(onnx_path: Path) -> Path:
    """The sidecar lies beside the model: `model.onnx` → `model.json`."""
    return Path(onnx_path).with_suffix(".json")


def read_sidecar(path: Path) -> Sidecar:
    """Read and validate a sidecar JSON; unknown keys are errors."""
    f = Fields(load_json(path), path)
    f.reject_unknown(_KEYS)
    f.schema("schema_version", SIDECAR_SCHEMA)
    size = f.list("size")
    if len(size) != 2 or any(isinstance(s, bool) or not isinstance(s, int) or s < 1 for s in size):
        raise f.error("size", f"expected [height, width] in pixels, got {size!r}")

    def triple(key: str) -> tuple[float, float, float]:
        v = f.list(key)
        if len(v) != 3 or any(isinstance(x, bool) or not isinstance(x, (int, float)) for x in v):
            raise f.error(key, f"expected three numbers (R, G, B), got {v!r}")
        return tuple(float(x) for x in v)

    std = triple("std")
    if min(std) <= 0:
        raise f.error("std", "must be positive")
    return Sidecar(name=f.str("name"), input=f.str("input"), output=f.str("output"),
                   layout=f.choice("layout", LAYOUTS), size=(size[0], size[1]),
                   resize=f.choice("resize", ("area", "bilinear", "bicubic"), "area"),
                   input_scale=f.float("input_scale", 255.0, minimum=1e-9), mean=triple("mean"), std=std,
                   pooling=f.choice("pooling", POOLINGS), gem_p=f.float("gem_p", 3.0, minimum=1.0),
                   dim=f.int("dim", minimum=1), licence=f.str("licence"), source=f.str("source", "user export"))


def write_sidecar(sidecar: Sidecar, path: Path) -> None:
    """Write a sidecar JSON atomically."""
    write_json_atomic(path, sidecar.to_json())


def file_digest8(path: Path) -> str:
    """Short sha256 of a model file, part of the model id."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()[:8]


def pool(out: np.ndarray, pooling: str, p: float = 3.0) -> np.ndarray:
    """Turn a model output into one vector per image: (N, D), feature maps (N, C, H, W) or tokens (N, T, D)."""
    if pooling == "none":
        return out.reshape(out.shape[0], -1)
    if pooling == "cls":
        return out[:, 0, :]
    if pooling == "gem-tokens":
        return np.mean(np.clip(out[:, 1:, :], 1e-6, None) ** p, axis=1) ** (1.0 / p)
    axes = (2, 3) if out.ndim == 4 else (1,)
    if pooling == "mean":
        return out.mean(axis=axes)
    return np.mean(np.clip(out, 1e-6, None) ** p, axis=axes) ** (1.0 / p)


class OnnxModel:
    """A VPR model run by onnxruntime on the CPU (or a GPU provider where installed).

    Its id is the name plus a hash of the model file, unless a built-in passes its own
    (a hash of the weights it was built from, which does not depend on the onnx version).
    `options` (an `onnxruntime.SessionOptions`) sets threads or graph optimisation; by default
    onnxruntime's own (benchmarks/numeric_drift.py measures what they change in the descriptors).
    """

    def __init__(self, onnx_path: Path, sidecar: Sidecar | None = None, name: str | None = None,
                 model_id: str | None = None, options=None) -> None:
        import onnxruntime as ort

        self.path = Path(onnx_path)
        if not self.path.is_file():
            raise InputError(self.path, "ONNX model file not found", "check the path or export it first")
        side_path = sidecar_path(self.path)
        if sidecar is None:
            if not side_path.is_file():
                raise InputError(side_path, "sidecar JSON not found", "write one beside the .onnx (docs/vpr.md)")
            sidecar = read_sidecar(side_path)
        self.sidecar = sidecar
        opts = options if options is not None else ort.SessionOptions()
        opts.log_severity_level = 3
        try:
            self.session = ort.InferenceSession(str(self.path), opts, providers=ort.get_available_providers())
        except Exception as exc:  # onnxruntime raises its own types for corrupt graphs
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise InputError(self.path, f"not a loadable ONNX model: {first[:200]}", "re-export the model") from None
        self._check_graph(side_path)
        self.name = name or sidecar.name
        self.dim = sidecar.dim
        self.licence = sidecar.licence
        self.id = model_id or f"{self.name}-{file_digest8(self.path)}"

    def _check_graph(self, side_path: Path) -> None:
        s = self.sidecar
        inputs = {i.name: i for i in self.session.get_inputs()}
        outputs = [o.name for o in self.session.get_outputs()]
        if s.input not in inputs:
            raise InputError(side_path, f"field 'input': the graph has no input {s.input!r}",
                             f"its inputs are {', '.join(inputs)}")
        if s.output not in outputs:
            raise InputError(side_path, f"field 'output': the graph has no output {s.output!r}",
                             f"its outputs are {', '.join(outputs)}")
        shape = inputs[s.input].shape
        if len(shape) != 4:
            raise InputError(side_path, f"field 'input': {s.input!r} has rank {len(shape)}", "an image input has rank 4")
        c_axis, hw = (1, (2, 3)) if s.layout == "NCHW" else (3, (1, 2))
        if isinstance(shape[c_axis], int) and shape[c_axis] != 3:
            raise InputError(side_path, f"field 'layout': {s.layout} puts {shape[c_axis]} channels where RGB needs 3",
                             "use the other layout")
        for axis, want in zip(hw, s.size):
            if isinstance(shape[axis], int) and shape[axis] != want:
                raise InputError(side_path, f"field 'size': the graph takes {shape[hw[0]]}×{shape[hw[1]]}, "
                                 f"the sidecar says {s.size[0]}×{s.size[1]}", "set size to the graph's input")
        probe = self._run(np.zeros((1, *s.size, 3), np.uint8))
        if probe.shape[1] != s.dim:
            raise InputError(side_path, f"field 'dim': the graph gives {probe.shape[1]}-D descriptors, "
                             f"the sidecar says {s.dim}", f"set dim to {probe.shape[1]}")

    def preprocess(self, images: Sequence[np.ndarray]) -> np.ndarray:
        """Resize, scale and normalise RGB uint8 images into the graph's input tensor: (x / scale −
        mean) / std per channel, written straight into the tensor's layout (one pass per channel, no
        stacked or transposed copies: a fifth of the time the array expressions took, same bits)."""
        s = self.sidecar
        h, w = s.size
        mean, std, scale = np.array(s.mean, np.float32), np.array(s.std, np.float32), np.float32(s.input_scale)
        out = np.empty((len(images), 3, h, w) if s.layout == "NCHW" else (len(images), h, w, 3), np.float32)
        for i, im in enumerate(images):
            if np.ndim(im) != 3 or np.shape(im)[2] != 3:
                raise ValueError(f"image {i} has shape {np.shape(im)}; the model takes RGB images (H, W, 3)")
            im = resize(im, h, w, s.resize)
            for c in range(3):
                ch = out[i, c] if s.layout == "NCHW" else out[i, :, :, c]
                np.divide(im[:, :, c], scale, out=ch, dtype=np.float32)
                np.subtract(ch, mean[c], out=ch)
                np.divide(ch, std[c], out=ch)
        return out

    def _run(self, images: np.ndarray | Sequence[np.ndarray]) -> np.ndarray:
        out = self.session.run([self.sidecar.output], {self.sidecar.input: self.preprocess(images)})[0]
        return pool(np.asarray(out, dtype=np.float32), self.sidecar.pooling, self.sidecar.gem_p)

    def embed(self, images: Sequence[np.ndarray], batch: int = 16, progress: bool = False) -> np.ndarray:
        """Descriptors (n, dim), float32, rows L2-normalised."""
        if len(images) == 0:
            return np.zeros((0, self.dim), np.float32)
        parts = [self._run(images[a:b]) for a, b in batches(len(images), batch, progress, self.name)]
        return l2_normalise(np.concatenate(parts))
