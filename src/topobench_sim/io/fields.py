"""Typed access to parsed JSON/YAML objects, failing with one line that names the file and field."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from topobench_sim.errors import InputError

_MISSING = object()


def read_text(path: Path) -> str:
    """A text file's contents; bytes that are not UTF-8 become one line naming the file and offset."""
    path = Path(path)
    try:
        return path.read_bytes().decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(path, f"not UTF-8 text (byte {exc.start})", "save the file as UTF-8") from None


def read_jsonl(path: Path):
    """(line number, parsed value) of every non-blank line of a JSONL file; a line that is not JSON
    is one line naming the file and the line."""
    import json

    for line_no, line in enumerate(read_text(path).splitlines(), start=1):
        if not line.strip():
            continue
        try:
            yield line_no, json.loads(line)
        except json.JSONDecodeError as exc:
            raise InputError(path, f"line {line_no}: not valid JSON: {exc.msg}") from None


def read_csv_rows(path: Path) -> list[list[str]]:
    """Every row of a UTF-8 CSV file; a malformed file (a NUL byte, an unclosed quote) is one line."""
    import csv
    import io

    try:
        return list(csv.reader(io.StringIO(read_text(path), newline="")))
    except csv.Error as exc:
        raise InputError(path, f"not a valid CSV file: {exc}") from None


def load_json(path: Path) -> Any:
    """Parse a JSON file, turning a missing file or a syntax error into one line."""
    path = Path(path)
    if not path.is_file():
        raise InputError(path, "file not found", "check the path")
    try:
        return json.loads(read_text(path))
    except json.JSONDecodeError as exc:
        raise InputError(path, f"not valid JSON: {exc}", "fix the syntax") from None


def load_yaml(path: Path, what: str = "file", where: str = "") -> Any:
    """Parse a YAML recipe, turning a missing file or a syntax error into one line."""
    import yaml

    path = Path(path)
    if not path.is_file():
        raise InputError(path, f"{what} not found", f"check the path{' (shipped ones are in ' + where + ')' if where else ''}")
    try:
        return yaml.safe_load(read_text(path))
    except yaml.YAMLError as exc:
        raise InputError(path, f"not valid YAML: {str(exc).splitlines()[0]}") from None


def _finite(value: int | float) -> bool:
    try:
        return math.isfinite(value)
    except OverflowError:  # an integer too large for a float
        return False


class Fields:
    """A view of one JSON object; `where` names it inside the file (e.g. 'line 3')."""

    def __init__(self, data: Any, file: str | Path, where: str = "") -> None:
        self.file = str(file)
        self.where = where
        if not isinstance(data, dict):
            raise InputError(self.file, f"{self._at()}expected a JSON object, got {type(data).__name__}")
        self.data = data

    def _at(self, key: str | None = None) -> str:
        parts = [p for p in (self.where, f"field '{key}'" if key else "") if p]
        return ", ".join(parts) + ": " if parts else ""

    def error(self, key: str | None, what: str, fix: str = "") -> InputError:
        """An InputError located at `key` of this object."""
        return InputError(self.file, f"{self._at(key)}{what}", fix)

    def reject_unknown(self, allowed: set[str] | frozenset[str]) -> None:
        """Unknown keys are errors: a typo must never be silently ignored."""
        unknown = sorted((k for k in self.data if k not in allowed), key=str)
        if unknown:
            raise self.error(unknown[0], "unknown field", f"allowed: {', '.join(sorted(allowed))}")

    def raw(self, key: str, default: Any = _MISSING) -> Any:
        """The value under `key`, or `default`; missing without default is an error."""
        if key not in self.data:
            if default is _MISSING:
                raise self.error(key, "missing", "add it")
            return default
        return self.data[key]

    def str(self, key: str, default: Any = _MISSING) -> str:
        """A non-empty string field."""
        value = self.raw(key, default)
        if value is default and default is not _MISSING:
            return value
        if not isinstance(value, str) or not value:
            raise self.error(key, f"expected a non-empty string, got {value!r}")
        return value

    def int(self, key: str, default: Any = _MISSING, minimum: int | None = None) -> int:
        """An integer field (booleans refused)."""
        value = self.raw(key, default)
        if value is default and default is not _MISSING:
            return value
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(key, f"expected an integer, got {value!r}")
        if minimum is not None and value < minimum:
            raise self.error(key, f"must be at least {minimum}, got {value}")
        return value

    def float(self, key: str, default: Any = _MISSING, minimum: float | None = None,
              maximum: float | None = None, nullable: bool = False) -> float | None:
        """A finite number field, optionally bounded; `nullable` accepts JSON null."""
        value = self.raw(key, default)
        if value is default and default is not _MISSING:
            return value
        if value is None and nullable:
            return None
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not _finite(value):
            raise self.error(key, f"expected a finite number, got {value!r}")
        if minimum is not None and value < minimum:
            raise self.error(key, f"must be at least {minimum}, got {value}")
        if maximum is not None and value > maximum:
            raise self.error(key, f"must be at most {maximum}, got {value}")
        return float(value)

    def obj(self, key: str, default: Any = _MISSING) -> "Fields":
        """A nested object field."""
        value = self.raw(key, default)
        where = f"{self.where}, field '{key}'" if self.where else f"field '{key}'"
        return Fields(value, self.file, where)

    def list(self, key: str, default: Any = _MISSING) -> list:
        """A list field."""
        value = self.raw(key, default)
        if not isinstance(value, list):
            raise self.error(key, f"expected a list, got {type(value).__name__}")
        return value

    def str_list(self, key: str, default: Any = _MISSING, choices: tuple[str, ...] | None = None) -> list[str]:
        """A list of non-empty strings, each one of `choices` when given."""
        value = self.list(key, default)
        for item in value:
            if not isinstance(item, str) or not item:
                raise self.error(key, f"expected a list of strings, got the item {item!r}")
            if choices is not None and item not in choices:
                raise self.error(key, f"unknown value {item!r}", f"use one of {', '.join(choices)}")
        return value

    def numbers(self, key: str, count: int, default: Any = _MISSING) -> list[float]:
        """A list of exactly `count` finite numbers."""
        value = self.list(key, default)
        if len(value) != count or any(isinstance(v, bool) or not isinstance(v, (int, float)) or not _finite(v)
                                      for v in value):
            raise self.error(key, f"expected {count} finite numbers, got {value!r}")
        return [float(v) for v in value]

    def choice(self, key: str, choices: tuple[str, ...] | list[str], default: Any = _MISSING) -> str:
        """A string field that must be one of `choices`."""
        value = self.raw(key, default)
        if not isinstance(value, str) or value not in choices:
            raise self.error(key, f"unknown value {value!r}", f"use one of {', '.join(choices)}")
        return value

    def schema(self, key: str, supported: int | tuple[int, ...]) -> int:
        """Check a schema version field (one version, or the versions a reader knows): newer files are
        refused rather than guessed at."""
        version = self.int(key)
        known = (supported,) if isinstance(supported, int) else tuple(supported)
        if version not in known:
            which = f"version {known[0]}" if len(known) == 1 else f"versions {', '.join(map(str, known))}"
            raise self.error(key, f"schema version {version} is not supported",
                             f"this topobench reads {which}; upgrade or regenerate the file")
        return version


def number_record(cls: type, f: Fields, bounds: dict[str, tuple[float | None, float | None]] | None = None,
                  defaults: Any = None) -> Any:
    """A frozen dataclass whose fields are all ints or floats, read from `f` (absent keys take the
    dataclass's defaults, or those of the instance `defaults`); each value checked against `bounds`."""
    import dataclasses

    bounds = bounds or {}
    base = defaults if defaults is not None else cls()
    values = {}
    for fd in dataclasses.fields(cls):
        lo, hi = bounds.get(fd.name, (None, None))
        default = getattr(base, fd.name)
        if isinstance(default, int) and not isinstance(default, bool):
            values[fd.name] = f.int(fd.name, default, minimum=None if lo is None else int(lo))
            if hi is not None and values[fd.name] > hi:
                raise f.error(fd.name, f"must be at most {hi:g}, got {values[fd.name]}")
        else:
            values[fd.name] = f.float(fd.name, float(default), minimum=lo, maximum=hi)
    return cls(**values)
