"""The shipped recipes — scenes, split generators, evaluation suites — found by name or by path.

They live in the repository's top-level `scenes/`, `generators/` and `eval/` folders (the package's
`recipes/` links to them), so a checkout and an installed wheel hold the same files.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from topobench_sim.errors import InputError

HERE = Path(__file__).resolve().parent
KINDS = {"scene": "scenes", "generator": "generators", "suite": "eval"}


def packaged(kind: str) -> dict[str, Path]:
    """The shipped recipes of one kind, by name (the file name without .yaml)."""
    folder = HERE / KINDS[kind]
    return {p.stem: p for p in sorted(folder.glob("*.yaml"))} if folder.is_dir() else {}


def resolve(kind: str, text: str | Path) -> Path:
    """A recipe given by path (as it is) or by the name of a shipped one (`demo`, `topobench`)."""
    path = Path(text)
    try:
        if path.is_file():
            return path
    except OSError:  # a name the filesystem refuses (too long, say) is not a file
        pass
    found = packaged(kind).get(path.name[:-5] if path.name.endswith(".yaml") else path.name)
    if found is not None and len(path.parts) == 1:
        return found
    names = ", ".join(packaged(kind)) or "none"
    raise InputError(text, f"{kind} recipe not found", f"give a path, or a shipped {kind}: {names} (topobench recipes list)")


def pinned_manifest(text: str | Path) -> Path:
    """A pinned split manifest by path, or by the name of the shipped recipe it pins (`topobench-sim`)."""
    path = Path(text)
    if path.is_file() or len(path.parts) > 1:
        return path
    found = HERE / "generators" / f"{path.name}.manifest.json"
    return found if found.is_file() else path


def describe(path: Path) -> str:
    """The first sentence of a recipe's opening comment: what it is."""
    words = []
    for line in Path(path).read_text(encoding="utf-8").splitlines():
        if not line.startswith("#"):
            break
        words.append(line.lstrip("#").strip())
    text = " ".join(w for w in words if w)
    end = text.find(". ")
    return text if end < 0 else text[:end + 1]


def listing() -> list[tuple[str, str, str]]:
    """(kind, name, description) of every shipped recipe."""
    return [(kind, name, describe(p)) for kind in KINDS for name, p in packaged(kind).items()]


def copy_recipe(name: str, dest: Path, force: bool = False) -> list[Path]:
    """Copy a shipped recipe into `dest` to start one's own: a generator recipe with the scenes it
    names (under dest/scenes/, where its paths find them); returns the files written."""
    for kind in KINDS:
        if name in packaged(kind):
            src = packaged(kind)[name]
            break
    else:
        raise InputError(name, "no shipped recipe of that name", "topobench recipes list shows them")
    dest = Path(dest)
    files = [(src, dest / src.name)]
    if kind == "generator":
        from topobench_sim.io.fields import Fields, load_yaml

        data = load_yaml(src, "recipe")
        scenes = Fields(data, src).str_list("scenes", []) if isinstance(data, dict) and "scenes" in data else []
        files += [(HERE / "scenes" / Path(s).name, dest / "scenes" / Path(s).name) for s in scenes]
    for _, target in files:
        if target.exists() and not force:
            raise InputError(target, "already exists", "pass --force to overwrite it")
    for source, target in files:
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(source, target)
    return [t for _, t in files]
