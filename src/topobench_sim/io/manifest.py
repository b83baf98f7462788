"""Split manifests: the sha256 of every file of a split, and the compact form pinned in the
repository (one digest per traversal) that a regenerated split is verified against."""

from __future__ import annotations

import hashlib
from pathlib import Path

from topobench_sim.errors import InputError
from topobench_sim.io.fields import Fields, load_json

MANIFEST_SCHEMA = 1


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


def verify(split_dir: Path, pinned_path: Path | None = None) -> list[str]:
    """Differences between a split on disk and a manifest (its own manifest.json by default): each
    changed, missing or extra traversal or file, one line each; empty when they agree."""
    split_dir = Path(split_dir)
    if not split_dir.is_dir():
        raise InputError(split_dir, "split folder not found", "check the path")
    pinned_path = Path(pinned_path) if pinned_path else split_dir / "manifest.json"
    f = Fields(load_json(pinned_path), pinned_path)
    f.schema("schema_version", MANIFEST_SCHEMA)
    if "groups" in f.data:
        want = f.obj("groups").data
    else:
        files = f.obj("files").data
        want = pinned_form({"files": files})["groups"]
    if not all(isinstance(v, str) for v in want.values()):
        raise f.error("groups", "expected a digest string per entry")
    have = pinned_form(manifest(split_dir))["groups"]
    out = [f"differs: {g}" for g in sorted(want) if g in have and have[g] != want[g]]
    out += [f"missing: {g}" for g in sorted(set(want) - set(have))]
    out += [f"extra:   {g}" for g in sorted(set(have) - set(want))]
    return out


def write_pinned(split_dir: Path, out: Path, force: bool = False) -> dict:
    """Write the compact (pinned) manifest of a split to `out`; returns it."""
    from topobench_sim.io.atomic import refuse_overwrite, write_json_atomic

    refuse_overwrite(out, force)
    pinned = pinned_form(manifest(split_dir))
    write_json_atomic(out, pinned)
    return pinned
