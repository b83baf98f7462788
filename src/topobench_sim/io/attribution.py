"""A split's ATTRIBUTION.md and attribution.json: the licence and source of every traversal it
holds and, for rendered ones, every asset their images show (CC-BY requires the credit)."""

from __future__ import annotations

from pathlib import Path

from topobench_sim.io.atomic import write_json_atomic, write_text_atomic
from topobench_sim.io.traversal import read_meta


def collect(split_dir: Path) -> tuple[list[dict], list[dict]]:
    """(traversals: name, licence, source; assets: each credit once), from every meta.json."""
    split_dir = Path(split_dir)
    traversals, credits = [], {}
    for meta_path in sorted(list(split_dir.glob("traversals/*/meta.json")) + list(split_dir.glob("training/traversals/*/meta.json"))):
        meta = read_meta(meta_path)
        traversals.append({"traversal": meta_path.parent.relative_to(split_dir).as_posix(), "licence": meta.licence,
                           "source": meta.source})
        for c in meta.attribution:
            credits[(c["library"], c["kind"], c["id"])] = c
    return traversals, [credits[k] for k in sorted(credits)]


def write_attribution(split_dir: Path, libraries: dict[str, str] | None = None) -> Path:
    """Write ATTRIBUTION.md and attribution.json into a split; `libraries`: name → sha256."""
    from topobench_sim.world.attribution import Credit, credits_markdown

    traversals, credits = collect(split_dir)
    libs = {n: {"sha256": d} for n, d in (libraries or {}).items()}
    for c in credits:
        libs.setdefault(c["library"], {})["licence"] = c["licence"]
    write_json_atomic(Path(split_dir) / "attribution.json", {"traversals": traversals, "assets": credits,
                                                             "libraries": libs})
    text = credits_markdown([Credit(**c) for c in credits], libs) if credits else "# Attribution\n\n"
    text += "\n## Traversals\n\n" + "\n".join(f"- `{t['traversal']}`: {t['licence']} ({t['source']})" for t in traversals)
    write_text_atomic(Path(split_dir) / "ATTRIBUTION.md", text + "\n")
    return Path(split_dir) / "ATTRIBUTION.md"
