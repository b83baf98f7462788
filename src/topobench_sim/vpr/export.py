"""Export recipes for the paper's reference models (MegaLoc, BoQ) to ONNX plus sidecar.

They need torch and internet access to torch.hub, so they run on the user's machine, not
here; the benchmark then needs only onnxruntime and the exported files.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from topobench_sim.errors import InputError
from topobench_sim.vpr.onnx_model import Sidecar, write_sidecar
from topobench_sim.vpr.dinov2 import IMAGENET_MEAN, IMAGENET_STD


@dataclass(frozen=True)
class ExportRecipe:
    """Where a model comes from on torch.hub and how it is fed."""

    name: str
    repo: str
    entry: str
    kwargs: dict
    size: tuple[int, int]
    dim: int
    returns_tuple: bool
    licence: str


RECIPES = {
    "megaloc": ExportRecipe("megaloc", "gmberton/MegaLoc", "get_trained_model", {}, (322, 322), 8448, False, "MIT"),
    "boq": ExportRecipe("boq", "amaralibey/bag-of-queries", "get_trained_boq",
                        {"backbone_name": "dinov2", "output_dim": 12288}, (322, 322), 12288, True, "MIT"),
}


def export(name: str, out_dir: Path) -> Path:
    """Download the model through torch.hub, trace it to `out_dir/<name>.onnx` and write its sidecar."""
    recipe = RECIPES[name]
    try:
        import torch
    except ImportError:
        raise InputError(name, "exporting needs torch, which is not installed",
                         "run this on a machine with torch and internet: pip install torch; see docs/vpr.md") from None
    try:
        model = torch.hub.load(recipe.repo, recipe.entry, trust_repo=True, **recipe.kwargs)
    except Exception as exc:  # network errors come in many types
        raise InputError(recipe.repo, f"torch.hub could not load the model: {str(exc).splitlines()[0][:160]}",
                         "this needs internet access to github.com and the weights host") from None
    model.eval()

    class _Descriptor(torch.nn.Module):
        def __init__(self, inner):
            super().__init__()
            self.inner = inner

        def forward(self, x):
            y = self.inner(x)
            return y[0] if recipe.returns_tuple else y

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    onnx_path = out_dir / f"{name}.onnx"
    dummy = torch.zeros(1, 3, *recipe.size)
    torch.onnx.export(_Descriptor(model), dummy, str(onnx_path), input_names=["image"], output_names=["descriptor"],
                      dynamic_axes={"image": {0: "N"}, "descriptor": {0: "N"}}, opset_version=17)
    write_sidecar(Sidecar(name=name, input="image", output="descriptor", layout="NCHW", size=recipe.size,
                          resize="bicubic", input_scale=255.0, mean=IMAGENET_MEAN, std=IMAGENET_STD, pooling="none",
                          gem_p=3.0, dim=recipe.dim, licence=recipe.licence, source=f"torch.hub {recipe.repo}"),
                  onnx_path.with_suffix(".json"))
    return onnx_path
