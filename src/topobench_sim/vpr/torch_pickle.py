"""Read a legacy (pre-zip) PyTorch checkpoint into numpy arrays without importing torch.

The legacy format is five pickles in a row — magic number, protocol version, system info,
the object (tensors refer to storages by persistent id), the list of storage keys — then,
per key, an int64 element count and the raw little-endian data.
"""

from __future__ import annotations

import pickle
import struct
from collections import OrderedDict
from pathlib import Path
from typing import BinaryIO

import numpy as np

from topobench_sim.errors import InputError

LEGACY_MAGIC = 0x1950A86A20F9469CFC6C
_DTYPES = {"FloatStorage": np.float32, "DoubleStorage": np.float64, "HalfStorage": np.float16,
           "LongStorage": np.int64, "IntStorage": np.int32, "ShortStorage": np.int16,
           "CharStorage": np.int8, "ByteStorage": np.uint8, "BoolStorage": np.bool_}


class _Tensor:
    def __init__(self, storage: tuple, offset: int, size: tuple, stride: tuple) -> None:
        self.storage, self.offset, self.size, self.stride = storage, offset, tuple(size), tuple(stride)


class _Unpickler(pickle.Unpickler):
    """Only the names a state dict of tensors needs; anything else is refused (no code runs)."""

    def find_class(self, module: str, name: str):  # noqa: D102
        if (module, name) == ("collections", "OrderedDict"):
            return OrderedDict
        if (module, name) == ("torch._utils", "_rebuild_tensor_v2"):
            return lambda storage, offset, size, stride, *rest: _Tensor(storage, offset, size, stride)
        if module == "torch" and name in _DTYPES:
            return name
        raise pickle.UnpicklingError(f"refusing to load {module}.{name}")

    def persistent_load(self, pid):  # noqa: D102
        # ('storage', storage type, key, location, element count[, view metadata])
        return tuple(pid)


def _read_storage(fh: BinaryIO, dtype: np.dtype) -> np.ndarray:
    (count,) = struct.unpack("<q", fh.read(8))
    data = fh.read(count * np.dtype(dtype).itemsize)
    return np.frombuffer(data, dtype=dtype, count=count)


def load_legacy_state_dict(path: Path) -> dict[str, np.ndarray]:
    """Tensors of a legacy checkpoint as float/int numpy arrays, keyed as in the state dict."""
    path = Path(path)
    try:
        with open(path, "rb") as fh:
            if pickle.load(fh) != LEGACY_MAGIC:
                raise InputError(path, "not a legacy PyTorch checkpoint (bad magic number)")
            pickle.load(fh)  # protocol version
            sys_info = pickle.load(fh)
            if not sys_info.get("little_endian", True):
                raise InputError(path, "big-endian checkpoints are not supported")
            obj = _Unpickler(fh).load()
            keys = pickle.load(fh)
            storages: dict[str, np.ndarray] = {}
            kinds = {}
            for t in obj.values():
                if isinstance(t, _Tensor):
                    kinds[t.storage[2]] = t.storage[1]
            for key in keys:
                storages[key] = _read_storage(fh, _DTYPES[kinds.get(key, "FloatStorage")])
    except (pickle.UnpicklingError, EOFError, struct.error, KeyError, AttributeError) as exc:
        raise InputError(path, f"unreadable checkpoint: {exc}", "reinstall the weights package") from None
    out: dict[str, np.ndarray] = {}
    for name, t in obj.items():
        if not isinstance(t, _Tensor):
            continue
        flat = storages[t.storage[2]]
        itemsize = flat.dtype.itemsize
        arr = np.lib.stride_tricks.as_strided(flat[t.offset:], shape=t.size,
                                              strides=tuple(s * itemsize for s in t.stride))
        out[name] = np.array(arr)
    return out
