"""VPR models by name: the built-ins, any `.onnx` file with its sidecar, and plug-ins that join
through the entry-point group `topobench_sim.vpr_models` (a callable returning a VPRModel)."""

from __future__ import annotations

from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import Callable

from topobench_sim.errors import InputError
from topobench_sim.vpr.effnet_lite import VARIANTS, build_onnx, weights_path
from topobench_sim.vpr.classical import RatSLAMTemplate, SeqSLAMThumbnail
from topobench_sim.vpr.files import cache_dir, package_file
from topobench_sim.vpr.model import VPRModel
from topobench_sim.vpr.onnx_model import OnnxModel, Sidecar, file_digest8, write_sidecar
from topobench_sim.vpr.precomputed import PREFIX, PrecomputedModel
from topobench_sim.vpr.vlad import PatchModel

ENTRY_POINT_GROUP = "topobench_sim.vpr_models"


def _effnet_lite_gem(variant: str) -> Callable[[], VPRModel]:
    """EfficientNet-Lite0/1/2 + GeM, built once into the cache; all at 320×240 (a CNN takes any size,
    and the renders are 320×240), so the variants differ only in their weights."""
    def make() -> VPRModel:
        weights = weights_path(variant)
        digest = file_digest8(weights)
        name = f"effnet-{variant}-gem"
        onnx_path = cache_dir() / "models" / f"{name}-{digest}.onnx"
        requirement = VARIANTS[variant][2]
        sidecar = Sidecar(name=name, input="image", output="descriptor", layout="NCHW", size=(240, 320),
                          resize="area", input_scale=1.0, mean=(127.0, 127.0, 127.0), std=(128.0, 128.0, 128.0),
                          pooling="none", gem_p=3.0, dim=1280, licence="Apache-2.0",
                          source=f"{requirement} (ImageNet EfficientNet-{variant.title()}), GeM p=3 + L2")
        if not onnx_path.is_file():
            build_onnx(weights, onnx_path)
            write_sidecar(sidecar, onnx_path.with_suffix(".json"))
        return OnnxModel(onnx_path, sidecar, model_id=f"{name}-{digest}")
    return make


_effnet_lite0_gem = _effnet_lite_gem("lite0")


def _dinov2s(pooling: str) -> Callable[[], VPRModel]:
    def make() -> VPRModel:
        from topobench_sim.vpr.dinov2 import tokens_model

        return tokens_model(pooling)
    return make


def _dinov2s_vlad(name: str, block: int, size: tuple[int, int], k: int) -> Callable[[], PatchModel]:
    """AnyLoc on DINOv2-S: the value facets of `block` at `size`, VLAD over a vocabulary of k centres
    that each split fits on its own unevaluated traversals (docs/vpr.md says why these settings)."""
    def make() -> PatchModel:
        from topobench_sim.vpr.dinov2 import FacetModel

        return FacetModel(block, size, vocabulary_k=k, name=name)
    return make


@dataclass(frozen=True)
class ModelSpec:
    """A model that can be asked for by name."""

    name: str
    make: Callable[[], VPRModel]
    description: str
    licence: str


BUILTINS: dict[str, ModelSpec] = {s.name: s for s in (
    ModelSpec("effnet-lite0-gem", _effnet_lite0_gem,
              "ImageNet EfficientNet-Lite0, GeM + L2, 1280-D (default; weights from PyPI)", "Apache-2.0"),
    ModelSpec("effnet-lite1-gem", _effnet_lite_gem("lite1"),
              "ImageNet EfficientNet-Lite1, GeM + L2, 1280-D (weights from PyPI)", "Apache-2.0"),
    ModelSpec("effnet-lite2-gem", _effnet_lite_gem("lite2"),
              "ImageNet EfficientNet-Lite2, GeM + L2, 1280-D (weights from PyPI)", "Apache-2.0"),
    ModelSpec("dinov2s-b6-vlad", _dinov2s_vlad("dinov2s-b6-vlad", 6, (140, 182), 16),
              "AnyLoc on DINOv2 ViT-S/14: VLAD (k = 16) over block 6's value facets at 140×182, the vocabulary "
              "fitted per split (default typing model)", "MIT"),
    ModelSpec("dinov2s-b6-vlad-small", _dinov2s_vlad("dinov2s-b6-vlad-small", 6, (70, 98), 16),
              "the default typing model at 70×98, for frames as small as the tiny recipe's 96×72 (its typing "
              "model; a third of the cost)", "MIT"),
    ModelSpec("dinov2s-b7-vlad", _dinov2s_vlad("dinov2s-b7-vlad", 7, (126, 168), 32),
              "AnyLoc on DINOv2 ViT-S/14: VLAD (k = 32) over block 7's value facets at 126×168, the vocabulary "
              "fitted per split (default mapping model)", "MIT"),
    ModelSpec("dinov2s-cls", _dinov2s("cls"), "DINOv2 ViT-S/14 CLS token, 384-D", "MIT"),
    ModelSpec("dinov2s-gem", _dinov2s("gem-tokens"), "DINOv2 ViT-S/14 GeM over patch tokens, 384-D", "MIT"),
    ModelSpec("seqslam", SeqSLAMThumbnail, "SeqSLAM patch-normalised 64×32 thumbnail, no weights", "no weights"),
    ModelSpec("ratslam", RatSLAMTemplate, "RatSLAM 60×10 local-view template, no weights", "no weights"),
)}


def _plugins() -> dict[str, ModelSpec]:
    found = {}
    for ep in metadata.entry_points(group=ENTRY_POINT_GROUP):
        found[ep.name] = ModelSpec(ep.name, lambda ep=ep: ep.load()(), f"plug-in {ep.value}", "see plug-in")
    return found


def available() -> dict[str, ModelSpec]:
    """Every model name that `get_model` accepts, built-ins first."""
    return {**BUILTINS, **_plugins()}


def model_rows() -> list[tuple[str, str, str, str, str]]:
    """(name, id, dim, licence, description) of every model, with "not installed" and the fix where one
    cannot be built here: what `topobench vpr list` prints."""
    rows = []
    for name, spec in available().items():
        try:
            model = spec.make()
            dim = f"{model.vocabulary_k}×{model.dim}" if isinstance(model, PatchModel) else str(model.dim)
            rows.append((name, model.id, dim, spec.licence, spec.description))
        except InputError as exc:
            rows.append((name, "not installed", "—", spec.licence, f"{spec.description}: {exc.fix or exc.what}"))
    return rows


def name_of(base_id: str) -> str:
    """The registered name of the model whose id is `base_id` (ids are the name and a weights digest)."""
    names = sorted((n for n in available() if base_id == n or base_id.startswith(n + "-")), key=len, reverse=True)
    for name in names:
        if get_model(name).id == base_id:
            return name
    raise InputError(base_id, "no installed VPR model has this id", "install the model the split was typed with")


def get_model(name: str) -> VPRModel:
    """A model by name, by the path of an `.onnx` file with its sidecar JSON beside it, or `npy:FOLDER`
    for descriptors computed elsewhere (one .npy per traversal)."""
    if name.endswith(".onnx"):
        return OnnxModel(Path(name))
    if name.startswith(PREFIX):
        return PrecomputedModel(Path(name[len(PREFIX):]))
    specs = available()
    if name not in specs:
        raise InputError(name, "unknown VPR model", f"use one of {', '.join(specs)}, a path to an .onnx file, or "
                         "npy:FOLDER of precomputed descriptors")
    return specs[name].make()
