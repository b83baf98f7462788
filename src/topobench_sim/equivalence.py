"""Is a split on disk the pinned benchmark? Three levels (docs/protocol.md, "Reproducing a split"):

- **identical**: every traversal and file has the pinned sha256;
- **equivalent**: the traversals are identical, and so are the cases — ids, types, roles, variants,
  environments, frames, ground truth, route distances, aliased extents and condition pairs — while the
  numbers computed from descriptors lie within the tolerance (`ambiguity.drift.TOLERANCE`): every
  descriptor row's 1 − cos to its pinned row (estimated from the pin's sketches), every S⁺ and S⁻,
  every ratio; the factors measured from poses (viewpoint gap, spacing ratio) within their last
  stored digit. A pin made before the factors existed (schema 2, or of a schema-2 split) has none to
  compare: a split that has them is compared on the rest, and a note says so;
- **different**: anything else, each difference named ("different: <case id> type A+P → P.O.").

`topobench verify --against` prints the lines of `compare_to_pin`."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from topobench_sim.ambiguity.drift import TOLERANCE, Tolerance
from topobench_sim.ambiguity.factors import FACTOR_TOL
from topobench_sim.io.manifest import (Pin, byte_differences, case_record, descriptor_files, digest16, manifest,
                                       one_minus_cos, pinned_form, split_document)
from topobench_sim.records import REVISIT_TYPES

IDENTICAL, EQUIVALENT, DIFFERENT = "identical", "equivalent", "different"
_NUMERIC = ("cases.jsonl", "split.json", "whitening/", "vocabulary/", "descriptors/", "training/descriptors/")


@dataclass(frozen=True)
class Comparison:
    """The level reached, one line per difference (or note), and the closing line."""

    level: str
    lines: tuple[str, ...]
    summary: str


@dataclass
class _Drift:
    """The largest numeric differences seen on the way, for the closing line."""

    cos: float = 0.0
    rows: int = 0
    score: float = 0.0
    ratio: float = 0.0
    notes: list[str] = field(default_factory=list)


def _exact_part(have: dict[str, str], want: dict[str, str]) -> list[str]:
    """Byte differences of everything that must be identical: traversals, and any file no number is in."""
    out = []
    for line in byte_differences(have, want):
        kind, group = line.split(":", 1)
        group = group.strip()
        if not group.startswith(_NUMERIC):
            out.append(f"different: {group} ({'its bytes differ' if kind == 'differs' else kind})")
    return out


def _split_part(split_dir: Path, pinned: dict, drift: _Drift) -> list[str]:
    doc = split_document(split_dir)
    keys = sorted(k for k in set(doc) | set(pinned) if doc.get(k) != pinned.get(k))
    if "schema_version" in keys and pinned.get("schema_version") == 2 and doc.get("schema_version") == 3:
        keys.remove("schema_version")  # schema 3 is schema 2 with the factors, which the pin cannot hold
        drift.notes.append(f"note: the pin is of a split of schema 2, which stores no difficulty factors: this split's "
                           "(schema 3) are not compared (re-pin to compare them)")
    elif "schema_version" in keys:
        why = " (the split stores no difficulty factors)" if doc.get("schema_version") == 2 else ""
        keys[keys.index("schema_version")] = (f"schema_version {pinned.get('schema_version')} → "
                                              f"{doc.get('schema_version')}{why}")
    return [f"different: split.json: {', '.join(keys)}"] if keys else []


def _factor_lines(cid: str, want: dict | None, got: dict | None) -> list[str]:
    """Differences of a case's factors from its pinned ones (none where the pin holds none, or the split:
    a schema-2 split, which split.json's schema version names once)."""
    if want is None or got is None:
        return []
    out = [f"different: {cid} {k} {want[k]} → {got[k]}" for k in ("aliased_extent", "condition_pair")
           if want[k] != got[k]]
    wg, gg = want["viewpoint_gap"] or {}, got["viewpoint_gap"] or {}
    for key, a, b in (("viewpoint_gap", want["viewpoint_gap"], got["viewpoint_gap"]),
                      ("spacing_ratio", want["spacing_ratio"], got["spacing_ratio"])):
        if (a is None) != (b is None):
            out.append(f"different: {cid} {key} {a} → {b}")
    pairs = [(f"viewpoint_gap.{k}", wg.get(k), gg.get(k)) for k in ("lateral_m", "yaw_deg")]
    pairs.append(("spacing_ratio", want["spacing_ratio"], got["spacing_ratio"]))
    out += [f"different: {cid} {k} {a} → {b}" for k, a, b in pairs
            if a is not None and b is not None and abs(a - b) > FACTOR_TOL]
    return out


def _type_why(want: dict, got: dict, alpha: float) -> str:
    if want["type"] in REVISIT_TYPES and got["type"] in REVISIT_TYPES:
        moved = f"{want['ratio']} → {got['ratio']}" if want["ratio"] != got["ratio"] else f"{got['ratio']} in both"
        return f" (r {moved}, α = {alpha:g})"
    return ""


def _score_lines(cid: str, want: dict, got: dict, tol: Tolerance, drift: _Drift) -> list[str]:
    out = []
    for key, limit in (("s_plus", tol.score), ("s_minus", tol.score), ("ratio", tol.ratio)):
        a, b = want[key], got[key]
        if (a is None) != (b is None):
            out.append(f"different: {cid} {key} {a} → {b}")
        elif a is not None:
            d = abs(a - b)
            if d > limit:
                out.append(f"different: {cid} {key} {a} → {b} (|Δ| {d:.1e} > {limit:g})")
            elif key == "ratio":
                drift.ratio = max(drift.ratio, d)
            else:
                drift.score = max(drift.score, d)
    if not out and want["distractor"] != got["distractor"]:
        drift.notes.append(f"note: {cid} distractor {want['distractor']} → {got['distractor']} "
                           "(a tie of S⁻ within the tolerance)")
    return out


def _cases_part(split, pinned: dict, tol: Tolerance, drift: _Drift) -> list[str]:
    have = {c.id: c for c in split.cases}
    out = []
    for cid, want in pinned.items():
        if cid not in have:
            out.append(f"different: {cid} missing (pinned {want['type']})")
            continue
        got = case_record(have[cid])
        for key, label in (("type", "type"), ("role", "role"), ("variant", "variant"), ("env", "environment")):
            if got[key] != want[key]:
                why = _type_why(want, got, split.params.measure.alpha) if key == "type" else ""
                out.append(f"different: {cid} {label} {want[key]} → {got[key]}{why}")
        for key, label in (("frames", "frames"), ("gt", "ground truth"), ("route_to_gt", "route distances")):
            if got[key] != want[key]:
                out.append(f"different: {cid} {label} differ")
        out += _score_lines(cid, want, got, tol, drift)
        out += _factor_lines(cid, want.get("factors"), got["factors"])
    out += [f"different: {cid} extra (typed {have[cid].type})" for cid in have if cid not in pinned]
    return out


def _descriptor_part(split_dir: Path, pinned: dict, sketches: dict, tol: Tolerance, drift: _Drift) -> list[str]:
    have = descriptor_files(split_dir)
    out = []
    for path, want in pinned.items():
        if path not in have:
            out.append(f"different: {path} missing")
            continue
        rows, hashes = have[path]
        if rows.shape != (want["rows"], want["dim"]):
            out.append(f"different: {path}: {rows.shape[0]} rows of {rows.shape[1]}, "
                       f"pinned {want['rows']} of {want['dim']}")
            continue
        if digest16(hashes) != want["images"]:
            out.append(f"different: {path}: computed from other images than the pinned rows")
        est = one_minus_cos(rows, sketches[path]) if len(rows) else np.zeros(0)
        over = np.flatnonzero(est > tol.descriptor)
        if len(over):
            out.append(f"different: {path}: {len(over)} rows beyond the tolerance (row {int(over[0])}: 1 − cos ≈ "
                       f"{est[over[0]]:.1e} to its pinned row, tolerance {tol.descriptor:g})")
        drift.cos, drift.rows = max(drift.cos, float(est.max(initial=0.0))), drift.rows + len(rows)
    return out + [f"different: {path} extra" for path in have if path not in pinned]


def _whitening_part(split_dir: Path, pinned: dict) -> list[str]:
    """Differences in what the split's models are fitted with (whitening and vocabulary files)."""
    from topobench_sim.io.manifest import fitted_files

    out = []
    have = fitted_files(split_dir)
    for rel, want in pinned.items():
        if rel not in have:
            out.append(f"different: {rel} missing")
            continue
        got = have[rel]
        out += [f"different: {rel} {k} {want[k]} → {got[k]}" for k in want if got.get(k) != want[k]]
    return out + [f"different: {rel} extra" for rel in have if rel not in pinned]


def compare_to_pin(split_dir: Path, pin: Pin, tol: Tolerance = TOLERANCE) -> Comparison:
    """The level a split reaches against a pin, with a line for each difference (DESIGN §2, §3)."""
    from topobench_sim.io.split import read_split

    split_dir = Path(split_dir)
    have = pinned_form(manifest(split_dir))["groups"]
    changed = byte_differences(have, pin.groups)
    if not changed:
        return Comparison(IDENTICAL, (), f"{split_dir}: identical to {pin.path} ({len(pin.groups)} entries, "
                                         f"{pin.files} files)")
    if pin.equivalence is None:
        note = (f"{pin.path}: this pin holds only sha256s (schema 1), so only bytes are compared; re-pin with "
                "`topobench verify SPLIT --pin FILE --force` to tell numeric drift from a different benchmark")
        return Comparison(DIFFERENT, tuple(changed) + (note,),
                          f"{split_dir}: different from {pin.path}: {len(changed)} differences in bytes")
    eq, drift = pin.equivalence, _Drift()
    split = read_split(split_dir)
    lines = (_exact_part(have, pin.groups) + _split_part(split_dir, eq["split"], drift)
             + _cases_part(split, eq["cases"], tol, drift) + _whitening_part(split_dir, eq["whitening"])
             + _descriptor_part(split_dir, eq["descriptors"], pin.sketches or {}, tol, drift))
    compared = ", difficulty factors" if any(v.get("factors") is not None for v in eq["cases"].values()) else ""
    if lines:
        return Comparison(DIFFERENT, tuple(lines + drift.notes),
                          f"{split_dir}: different from {pin.path}: {len(lines)} difference{'s' * (len(lines) != 1)}")
    return Comparison(EQUIVALENT, tuple(drift.notes), (
        f"{split_dir}: equivalent to {pin.path}: traversals identical, {len(split.cases)} cases the same (types, roles, "
        f"variants, frames, ground truth{compared}); {len(changed)} entries differ only in numbers within the tolerance: "
        f"descriptors 1 − cos ≤ {drift.cos:.1e} over {drift.rows} rows (tolerance {tol.descriptor:g}), "
        f"S⁺/S⁻ |Δ| ≤ {drift.score:.1e}, r |Δ| ≤ {drift.ratio:.1e} (tolerance {tol.score:g}, {tol.ratio:g})"))
