"""Java `.properties` files, as Sweet Home 3D writes its catalogs: ISO-8859-1 text, `key=value`
(or `key: value`, or `key value`), `#`/`!` comments, backslash line continuations and escapes
(`\\uXXXX`, `\\t`, `\\n`, `\\=`, ...)."""

from __future__ import annotations

_ESCAPES = {"t": "\t", "n": "\n", "r": "\r", "f": "\f"}


def _unescape(text: str) -> str:
    out, i = [], 0
    while i < len(text):
        c = text[i]
        if c != "\\" or i + 1 == len(text):
            out.append(c)
            i += 1
            continue
        n = text[i + 1]
        if n == "u" and i + 6 <= len(text):
            try:
                out.append(chr(int(text[i + 2:i + 6], 16)))
                i += 6
                continue
            except ValueError:
                pass
        out.append(_ESCAPES.get(n, n))
        i += 2
    return "".join(out)


def _logical_lines(text: str):
    """Physical lines joined where a line ends in an odd number of backslashes; comments dropped."""
    pending = ""
    for raw in text.splitlines():
        line = raw.lstrip(" \t\f")
        if not pending and (not line or line[0] in "#!"):
            continue
        trailing = len(line) - len(line.rstrip("\\"))
        if trailing % 2:
            pending += line[:-1]
            continue
        yield pending + line
        pending = ""
    if pending:
        yield pending


def _split(line: str) -> tuple[str, str]:
    """Key and value: the key ends at the first unescaped `=`, `:` or whitespace."""
    i = 0
    while i < len(line):
        c = line[i]
        if c == "\\":
            i += 2
            continue
        if c in "=: \t\f":
            break
        i += 1
    key, rest = line[:i], line[i:].lstrip(" \t\f")
    if rest[:1] in ("=", ":"):
        rest = rest[1:].lstrip(" \t\f")
    return _unescape(key), _unescape(rest)


def parse_properties(data: bytes) -> dict[str, str]:
    """Every key and value of a properties file (the last one wins, as in Java)."""
    return dict(_split(line) for line in _logical_lines(data.decode("latin-1")))


def indexed(props: dict[str, str]) -> dict[int, dict[str, str]]:
    """Entries of a catalog (`name#7=…`, `width#7=…`) grouped by their index, in index order."""
    out: dict[int, dict[str, str]] = {}
    for key, value in props.items():
        base, sep, idx = key.rpartition("#")
        if sep and idx.isdigit() and base:
            out.setdefault(int(idx), {})[base] = value
    return dict(sorted(out.items()))
