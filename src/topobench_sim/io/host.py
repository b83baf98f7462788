"""What computed a split on this host: the processor, the kernel families it picked and the versions
of the numeric stack, recorded in a generation report (`built_with`, docs/formats.md) so that a
regeneration elsewhere that is not identical can be traced to what differs (docs/protocol.md,
"Reproducing a split")."""

from __future__ import annotations

import platform
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

import numpy as np

DISTRIBUTIONS = ("numpy", "scipy", "onnxruntime", "pyrender", "trimesh", "PyOpenGL", "embreex")


def numeric_stack() -> dict:
    """The processor, NumPy's SIMD dispatch and its OpenBLAS kernel family, and the versions of what
    computes pixels and numbers (None where a package is absent or a fact cannot be read). The GL
    driver (Mesa's llvmpipe) is not among them: reading it needs a GL context."""
    doc: dict = {"cpu": _cpu(), "machine": platform.machine(), "python": platform.python_version()}
    for dist in DISTRIBUTIONS:
        try:
            doc[dist] = version(dist)
        except PackageNotFoundError:
            doc[dist] = None
    try:
        import cv2

        doc["opencv"] = cv2.__version__
    except ImportError:
        doc["opencv"] = None
    doc["numpy_simd"] = _numpy_simd()
    doc["openblas_core"] = _openblas_core()
    return doc


def _cpu() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _numpy_simd() -> list[str] | None:
    """The SIMD targets NumPy dispatches to here (its sin, cos and reductions pick loops by them)."""
    try:
        from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__

        return sorted(f for f in __cpu_dispatch__ if __cpu_features__.get(f))
    except Exception:  # another NumPy's internals: the fact is optional
        return None


def _openblas_core() -> str | None:
    """The kernel family NumPy's bundled OpenBLAS picked for this processor (None where it cannot say:
    a NumPy built against another BLAS, or a platform whose libraries this does not find)."""
    import ctypes

    try:
        folder = Path(np.__file__).parent.parent / "numpy.libs"
        for lib in sorted(folder.glob("lib*openblas*.so*")):
            handle = ctypes.CDLL(str(lib))
            for symbol in ("scipy_openblas_get_corename64_", "scipy_openblas_get_corename", "openblas_get_corename"):
                fn = getattr(handle, symbol, None)
                if fn is not None:
                    fn.restype = ctypes.c_char_p
                    name = fn()
                    return name.decode("ascii", "replace") if name else None
    except Exception:  # a provenance fact must never stop a generation
        return None
    return None
