"""Split manifests and pins.

A split's own `manifest.json` (schema 1) holds the sha256 of every file. A pin — the compact form
kept in the repository, such as generators/topobench-sim.manifest.json — holds one digest per
traversal folder and per other file (enough to say "identical") and, from schema 2 on, what
`topobench verify --against` needs to say "equivalent" when the bytes differ: split.json with the
whitening digests taken out of model ids, every case's record (type, role, variant, environment,
digests of its frames, ground truth and routes, its scores), and every descriptor file's shape, image
digest and a sketch of each row — its projections on `SKETCH_DIM` fixed random directions, stored in
the .npz beside the pin — from which the cosine of a row to its pinned row is estimated. From schema 3
on, a case's record also holds its difficulty factors (null for a case of a schema-2 split)."""

from __future__ import annotations

import hashlib
import json
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from topobench_sim.errors import InputError
from topobench_sim.io.fields import Fields, load_json

MANIFEST_SCHEMA = 1   # a split's own manifest.json, and the first pins (digests only)
PIN_SCHEMA = 3        # pins with what equivalence needs, cases with their difficulty factors
PIN_SCHEMAS = (2, 3)  # what is read: a schema-2 pin is a schema-3 pin without factors
SKETCH_DIM = 4
_WHITENED = re.compile(r"^(.+\+(?:pw|lw|vlad)\d+)-[0-9a-f]{8}$")
_PIN_KEYS = frozenset({"schema_version", "groups", "files", "split", "cases", "descriptors", "whitening"})
_CASE_RECORD_2 = frozenset({"env", "type", "variant", "role", "frames", "gt", "route_to_gt", "s_plus", "s_minus", "ratio",
                            "distractor"})
_RECORD_KEYS = {"cases": _CASE_RECORD_2 | {"factors"},
                "descriptors": {"rows", "dim", "images"}, "whitening": {"kind", "dim", "base_id"}}


def manifest(split_dir: Path) -> dict:
    """sha256 of every file of a split (but the manifest and generation logs): equal manifests, equal splits."""
    split_dir = Path(split_dir)
    files = {}
    for p in sorted(split_dir.rglob("*")):
        rel = p.relative_to(split_dir).as_posix()
        if p.is_file() and rel != "manifest.json" and not rel.startswith("generation/"):
            files[rel] = hashlib.sha256(p.read_bytes()).hexdigest()
    return {"schema_version": MANIFEST_SCHEMA, "files": files}


def _group(rel: str) -> str:
    parts = rel.split("/")
    if parts[0] == "traversals" and len(parts) > 2:
        return "/".join(parts[:2])
    if parts[:2] == ["training", "traversals"] and len(parts) > 3:
        return "/".join(parts[:3])
    return rel


def pinned_form(full: dict) -> dict:
    """One digest per traversal folder (over its files' names and hashes) and one per other file."""
    groups: dict[str, list[str]] = {}
    for rel, digest in sorted(full["files"].items()):
        groups.setdefault(_group(rel), []).append(f"{rel} {digest}\n")
    return {"schema_version": MANIFEST_SCHEMA,
            "groups": {g: hashlib.sha256("".join(lines).encode()).hexdigest() for g, lines in sorted(groups.items())},
            "files": sum(len(v) for v in groups.values())}


def model_key(model_id: str) -> str:
    """A model id without its whitening's or vocabulary's digest (`…+pw64-aea510d7` → `…+pw64`,
    `…+vlad32-1c0ffee5` → `…+vlad32`): the digest hashes what was fitted on descriptors or patches, so
    a host whose last bits differ gives it another value."""
    m = _WHITENED.match(model_id)
    return m.group(1) if m else model_id


def model_family(model_id: str) -> str:
    """A model id with what it is fitted with, but not a whitening's size or any digest:
    'effnet-lite0-gem-57934424+pw', 'dinov2s-b6-vlad-140x182-198644e3+vlad16'.
    Splits typed by one family measure on one scale (DESIGN §3), each fitted on its own traversals that
    are not evaluated: a whitening to fewer dimensions where those have few frames (the same scale), a
    VLAD vocabulary of the same k (another k is another scale: more centres, lower scores): what
    `transfer` and `generate --match` require two splits to share."""
    key = model_key(model_id)
    base, plus, tag = key.partition("+")
    if not plus or tag.startswith("vlad"):
        return key
    return base + plus + tag.rstrip("0123456789")


def normal_path(rel: str) -> str:
    """A split file's path with the model folder of a descriptor file given by its `model_key`."""
    parts = rel.split("/")
    return "/".join(model_key(p) if i and parts[i - 1] == "descriptors" else p for i, p in enumerate(parts))


def sketch_directions(dim: int) -> np.ndarray:
    """(dim, SKETCH_DIM) fixed directions of ±1/√dim (seeded by dim): a row's sketch is its projections on them."""
    signs = np.random.default_rng([dim, 21]).integers(0, 2, size=(dim, SKETCH_DIM))
    return (2.0 * signs - 1.0) / np.sqrt(dim)


def sketch(rows: np.ndarray) -> np.ndarray:
    """The sketch of every descriptor row, (n, SKETCH_DIM), computed in float64."""
    rows = np.asarray(rows, dtype=np.float64)
    return rows @ sketch_directions(rows.shape[1])


def one_minus_cos(rows: np.ndarray, pinned_sketch: np.ndarray) -> np.ndarray:
    """Per unit-length row, 1 − cos to the pinned row whose sketch is given, estimated from the sketches:
    for unit vectors 1 − cos = |a − b|² / 2, and dim/SKETCH_DIM · |sketch(a − b)|² is an unbiased
    estimate of |a − b|²."""
    rows = np.asarray(rows, dtype=np.float64)
    diff = sketch(rows) - np.asarray(pinned_sketch, dtype=np.float64)
    return rows.shape[1] / SKETCH_DIM * np.sum(diff * diff, axis=1) / 2.0


def digest16(obj: object) -> str:
    """A short sha256 of a JSON value: equal digests, equal values."""
    return hashlib.sha256(json.dumps(obj, separators=(",", ":")).encode()).hexdigest()[:16]


def case_record(case) -> dict:
    """What a pin keeps of a case: its identity and labels, digests of its frames, ground truth and
    route distances (exact: they come from poses), its scores (compared within the tolerance) and its
    difficulty factors as cases.jsonl holds them (null where the split stores none)."""
    from topobench_sim.io.split import case_to_json

    refs = [[r.traversal, list(r.frames)] for r in (case.map, case.intermediate, case.test)]
    return {"env": case.env, "type": case.type, "variant": case.variant, "role": case.role,
            "frames": digest16(refs), "gt": digest16([list(g) for g in case.gt]),
            "route_to_gt": digest16(list(case.route_to_gt)), "s_plus": case.s_plus, "s_minus": case.s_minus,
            "ratio": case.ratio, "distractor": case.distractor, "factors": case_to_json(case).get("factors")}


def split_document(split_dir: Path) -> dict:
    """split.json with its model id given by `model_key`."""
    doc = load_json(Path(split_dir) / "split.json")
    if isinstance(doc, dict) and isinstance(doc.get("model"), str):
        return {**doc, "model": model_key(doc["model"])}
    return doc


def descriptor_files(split_dir: Path) -> dict[str, tuple[np.ndarray, list[str]]]:
    """Every descriptor file of a split (and of its training traversals) by normal path: (rows, image hashes)."""
    from topobench_sim.io.descriptors import read_descriptors

    split_dir = Path(split_dir)
    out = {}
    for root in (split_dir, split_dir / "training"):
        for index in sorted(root.glob("descriptors/*/*.index.json")):
            name = index.name[: -len(".index.json")]
            rows, hashes = read_descriptors(root, index.parent.name, name)
            out[normal_path(index.with_name(f"{name}.npy").relative_to(split_dir).as_posix())] = (rows, hashes)
    return out


def fitted_files(split_dir: Path) -> dict[str, dict]:
    """What a split's models are fitted with, by relative path: each whitening (`whitening/*.npz`: its kind,
    dimension and base model) and each VLAD vocabulary (`vocabulary/*.npz`: kind 'vlad', k as its
    dimension, base model). A pin keeps these records (under its `whitening` key) and equivalence compares them."""
    from topobench_sim.vpr.vlad import KIND, load_vocabulary
    from topobench_sim.vpr.whitening import load_whitening

    split_dir = Path(split_dir)
    out = {}
    for path in sorted((split_dir / "whitening").glob("*.npz")):
        w = load_whitening(path)
        out[path.relative_to(split_dir).as_posix()] = {"kind": w.kind, "dim": w.dim, "base_id": w.base_id}
    for path in sorted((split_dir / "vocabulary").glob("*.npz")):
        v = load_vocabulary(path)
        out[path.relative_to(split_dir).as_posix()] = {"kind": KIND, "dim": v.k, "base_id": v.base_id}
    return out


def pin_of(split_dir: Path) -> tuple[dict, dict[str, np.ndarray]]:
    """The pin of a split (schema 3) and the row sketches of its descriptor files, by normal path."""
    from topobench_sim.io.split import read_split

    split_dir = Path(split_dir)
    doc = {**pinned_form(manifest(split_dir)), "schema_version": PIN_SCHEMA, "split": split_document(split_dir),
           "cases": {c.id: case_record(c) for c in read_split(split_dir).cases}}
    files = descriptor_files(split_dir)
    doc["descriptors"] = {p: {"rows": int(rows.shape[0]), "dim": int(rows.shape[1]), "images": digest16(hashes)}
                          for p, (rows, hashes) in files.items()}
    doc["whitening"] = fitted_files(split_dir)
    return doc, {p: sketch(rows).astype(np.float32) for p, (rows, _) in files.items()}


def sketch_path(pin_path: Path) -> Path:
    """The .npz of row sketches beside a pin: `x.manifest.json` → `x.manifest.npz`."""
    return Path(pin_path).with_suffix(".npz")


def write_pinned(split_dir: Path, out: Path, force: bool = False) -> dict:
    """Write the pin of a split to `out` (and its sketches beside it); returns the pin."""
    import io

    from topobench_sim.io.atomic import refuse_overwrite, write_bytes_atomic, write_json_atomic

    refuse_overwrite(out, force)
    doc, sketches = pin_of(split_dir)
    buf = io.BytesIO()
    np.savez(buf, **sketches)
    write_bytes_atomic(sketch_path(out), buf.getvalue())
    write_json_atomic(out, doc)
    return doc


@dataclass(frozen=True)
class Pin:
    """A pin as read: its digests, and (schema 2 and 3) what equivalence needs; `equivalence` is None for a
    schema-1 pin or a split's own manifest, which support byte comparison only. `version`: the pin's
    schema (a schema-2 pin's case records have no `factors`)."""

    path: Path
    groups: dict[str, str]
    files: int
    equivalence: dict | None
    sketches: dict[str, np.ndarray] | None
    version: int = PIN_SCHEMA


def read_pin(path: Path) -> Pin:
    """Read a pin (schema 1, 2 or 3) or a full manifest; one line naming the file when it is not one."""
    path = Path(path)
    f = Fields(load_json(path), path)
    version = f.int("schema_version")
    if version not in (MANIFEST_SCHEMA, *PIN_SCHEMAS):
        raise f.error("schema_version", f"schema version {version} is not supported",
                      f"this topobench reads versions {', '.join(map(str, (MANIFEST_SCHEMA, *PIN_SCHEMAS)))}; "
                      "upgrade or re-pin")
    if "groups" in f.data:  # a pin
        groups, files = f.obj("groups").data, f.int("files", 0)
    else:  # a full manifest: every file's sha256
        full = f.obj("files").data
        groups, files = pinned_form({"files": full})["groups"], len(full)
    if not all(isinstance(v, str) for v in groups.values()):
        raise f.error("groups", "expected a digest string per entry")
    if version == MANIFEST_SCHEMA:
        return Pin(path, groups, files, None, None, version)
    f.reject_unknown(_PIN_KEYS)
    eq = {k: f.obj(k).data for k in ("split", "cases", "descriptors", "whitening")}
    records = {**_RECORD_KEYS, "cases": _CASE_RECORD_2} if version == 2 else _RECORD_KEYS
    for key, fields in records.items():
        bad = next((k for k, v in eq[key].items() if not isinstance(v, dict) or set(v) != fields), None)
        if bad is not None:
            raise f.error(key, f"entry {bad!r} is not a record of {', '.join(sorted(fields))}", "re-pin")
    npz = sketch_path(path)
    if not npz.is_file():
        raise InputError(npz, "the pin's row sketches are missing", f"keep it beside {path.name}, or re-pin")
    try:
        with np.load(npz, allow_pickle=False) as z:
            sketches = {k: z[k] for k in z.files}
    except (ValueError, OSError) as exc:
        raise InputError(npz, f"not a readable .npz: {exc}", "re-pin") from None
    for rel, want in eq["descriptors"].items():
        if rel not in sketches or sketches[rel].shape != (want["rows"], SKETCH_DIM):
            raise InputError(npz, f"no sketch of {want['rows']} rows for {rel}",
                             "re-pin: the .npz and .json belong together")
    return Pin(path, groups, files, eq, sketches, version)


def byte_differences(have: dict[str, str], want: dict[str, str]) -> list[str]:
    """Each changed, missing or extra entry between two digest maps, one line each."""
    out = [f"differs: {g}" for g in sorted(want) if g in have and have[g] != want[g]]
    out += [f"missing: {g}" for g in sorted(set(want) - set(have))]
    out += [f"extra:   {g}" for g in sorted(set(have) - set(want))]
    return out


def verify(split_dir: Path, pinned_path: Path | None = None) -> list[str]:
    """Byte differences between a split on disk and a manifest or pin (its own manifest.json by
    default): each changed, missing or extra traversal or file, one line each; empty when they agree."""
    split_dir = Path(split_dir)
    if not split_dir.is_dir():
        raise InputError(split_dir, "split folder not found", "check the path")
    pin = read_pin(Path(pinned_path) if pinned_path else split_dir / "manifest.json")
    return byte_differences(pinned_form(manifest(split_dir))["groups"], pin.groups)
