"""Getting the Sweet Home 3D libraries without Java: the Debian packages that carry them are
downloaded (pinned version and sha256), unpacked in Python (a .deb is an `ar` archive holding
`data.tar.xz`) and their library files kept in the asset folder with an install record.

Outside Debian the same `.sh3f` libraries are published by the Sweet Home 3D project; any folder
of `.deb`, `.sh3f`, `.sh3t` or the application's `.jar` installs with `--from DIR`."""

from __future__ import annotations

import fnmatch
import hashlib
import io
import os
import tarfile
import time
import urllib.error
import urllib.request
from dataclasses import dataclass
from pathlib import Path

from topobench_sim.assets.library import file_sha256, read_library
from topobench_sim.cache import cache_dir
from topobench_sim.errors import InputError
from topobench_sim.io.atomic import write_bytes_atomic, write_json_atomic

RECORD = "installed.json"
RECORD_SCHEMA = 1
MIRRORS = ("https://deb.debian.org/debian", "http://deb.debian.org/debian",
           "https://snapshot.debian.org/archive/debian/20250520T000000Z")
LIBRARY_SUFFIXES = (".sh3f", ".sh3t", ".jar")


@dataclass(frozen=True)
class DebPackage:
    """A Debian package that carries libraries: where it lies in the archive, its sha256 and which
    of its files are libraries."""

    name: str
    version: str
    pool: str
    sha256: str
    size: int
    members: tuple[str, ...]
    licence: str

    @property
    def filename(self) -> str:  # noqa: D102
        return self.pool.rsplit("/", 1)[1]


PACKAGES = (
    DebPackage("sweethome3d-furniture", "1.8-1",
               "pool/main/s/sweethome3d-furniture/sweethome3d-furniture_1.8-1_all.deb",
               "3ccb90c63f9525e887a767b9cd5c8b6933b8b6b2973a615a5359ee68a2118668", 119782356,
               ("usr/share/sweethome3d/furniture/*.sh3f",), "CC0-1.0 / CC-BY-3.0 (per library, see its LICENSE.TXT)"),
    DebPackage("sweethome3d", "7.0.2+dfsg-3", "pool/main/s/sweethome3d/sweethome3d_7.0.2+dfsg-3_all.deb",
               "54bce4394ae763da1ffccff8f025565ce7161dc6934371e07480034ef155c411", 17004768,
               ("usr/share/sweethome3d/sweethome3d.jar",), "GPL-2+ / CC-BY-3.0 (models and textures by eTeks)"),
)


def assets_dir() -> Path:
    """Where the libraries are installed: $TOPOBENCH_ASSETS, else the cache's `assets/` folder."""
    env = os.environ.get("TOPOBENCH_ASSETS")
    return Path(env) if env else cache_dir() / "assets"


def ar_members(data: bytes) -> dict[str, bytes]:
    """The files of a Unix `ar` archive (the container of a .deb)."""
    if data[:8] != b"!<arch>\n":
        raise ValueError("not an ar archive")
    out, pos = {}, 8
    while pos + 60 <= len(data):
        header = data[pos:pos + 60]
        name = header[:16].decode("ascii").strip().rstrip("/")
        size = int(header[48:58].decode("ascii").strip())
        out[name] = data[pos + 60:pos + 60 + size]
        pos += 60 + size + (size & 1)
    return out


def deb_files(data: bytes, patterns: tuple[str, ...]) -> dict[str, bytes]:
    """The files of a .deb's data archive whose paths match `patterns`, by base name."""
    members = ar_members(data)
    payload = next((v for k, v in members.items() if k.startswith("data.tar")), None)
    if payload is None:
        raise ValueError("no data.tar.* in the package")
    out = {}
    with tarfile.open(fileobj=io.BytesIO(payload), mode="r:*") as tar:
        for info in tar:
            path = info.name.lstrip("./")
            if info.isfile() and any(fnmatch.fnmatchcase(path, p) for p in patterns):
                out[Path(path).name] = tar.extractfile(info).read()
    return out


def _download(pkg: DebPackage, progress: bool) -> bytes:
    from tqdm import tqdm

    errors = []
    for mirror in (os.environ.get("TOPOBENCH_DEBIAN_MIRROR", ""), *MIRRORS):
        if not mirror:
            continue
        url = f"{mirror.rstrip('/')}/{pkg.pool}"
        try:
            with urllib.request.urlopen(url, timeout=60) as resp:
                buf = bytearray()
                with tqdm(total=pkg.size, unit="B", unit_scale=True, desc=pkg.filename, leave=False,
                          disable=None if progress else True) as bar:
                    for block in iter(lambda: resp.read(1 << 20), b""):
                        buf += block
                        bar.update(len(block))
            data = bytes(buf)
        except (urllib.error.URLError, OSError, TimeoutError) as exc:
            errors.append(f"{url}: {exc}")
            continue
        digest = hashlib.sha256(data).hexdigest()
        if digest == pkg.sha256:
            return data
        errors.append(f"{url}: sha256 {digest[:12]}… is not the pinned {pkg.sha256[:12]}…")
    raise InputError(pkg.filename, "could not be downloaded: " + "; ".join(errors)[:300],
                     "download the .deb by hand and run: topobench assets install --from DIR")


def _local_sources(folder: Path) -> list[tuple[str, bytes, str, str]]:
    """(file name, bytes, package, version) of every library in a folder: inside pinned .debs, or as files."""
    out = []
    for path in sorted(Path(folder).iterdir()):
        if path.suffix == ".deb":
            data = path.read_bytes()
            pkg = next((p for p in PACKAGES if p.sha256 == hashlib.sha256(data).hexdigest()), None)
            if pkg is None:
                raise InputError(path, "is not one of the pinned packages",
                                 f"expected {', '.join(p.filename for p in PACKAGES)}")
            out += [(n, b, pkg.name, pkg.version) for n, b in deb_files(data, pkg.members).items()]
        elif path.suffix in LIBRARY_SUFFIXES:
            out.append((path.name, path.read_bytes(), "local", ""))
    if not out:
        raise InputError(folder, "holds no .deb, .sh3f, .sh3t or .jar file", "point --from at the downloaded files")
    return out


def install(source: Path | None = None, force: bool = False, progress: bool = True, root: Path | None = None) -> Path:
    """Install the libraries (from the Debian archive, or from a folder of files) into `root`
    (default assets_dir()) and write the install record; returns the record's path. An existing
    install is kept unless `force`."""
    root = Path(root) if root is not None else assets_dir()
    record = root / RECORD
    if record.is_file() and not force and source is None:
        return record
    if source is not None:
        files = _local_sources(source)
    else:
        files = []
        for pkg in PACKAGES:
            files += [(n, b, pkg.name, pkg.version) for n, b in deb_files(_download(pkg, progress), pkg.members).items()]
    entries = []
    for name, data, package, version in files:
        folder = f"{package}_{version}" if version else package
        path = root / folder / name
        write_bytes_atomic(path, data)
        st = path.stat()
        entries.append({"name": Path(name).stem, "file": f"{folder}/{name}", "package": package, "version": version,
                        "sha256": hashlib.sha256(data).hexdigest(), "size": st.st_size, "mtime_ns": st.st_mtime_ns})
    for e in entries:  # every file must read as a library before the install counts
        read_library(root / e["file"], e["sha256"])
    write_json_atomic(record, {"schema_version": RECORD_SCHEMA, "installed": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
                               "libraries": sorted(entries, key=lambda e: e["name"])})
    return record


def record_entries() -> list[dict]:
    """The install record's libraries, each checked against its file (size and time, else its sha256)."""
    import json

    root = assets_dir()
    record = root / RECORD
    if not record.is_file():
        raise InputError(root, "the Sweet Home 3D asset libraries are not installed",
                         "install them with: topobench assets install; make setup does it")
    doc = json.loads(record.read_text())
    if doc.get("schema_version") != RECORD_SCHEMA:
        raise InputError(record, f"schema_version {doc.get('schema_version')!r} is not {RECORD_SCHEMA}",
                         "reinstall: topobench assets install --force")
    for e in doc["libraries"]:
        path = root / e["file"]
        if not path.is_file():
            raise InputError(path, "asset library missing", "reinstall: topobench assets install --force")
        st = path.stat()
        if (st.st_size, st.st_mtime_ns) != (e["size"], e["mtime_ns"]) and file_sha256(path) != e["sha256"]:
            raise InputError(path, "asset library changed since it was installed",
                             "reinstall: topobench assets install --force")
    return doc["libraries"]


