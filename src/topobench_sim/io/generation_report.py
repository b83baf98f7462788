"""A split's generation report, `generation/report.json`: how its cases were made — for every split,
the windows judged by outcome (a type, or why a window is no case) and how roles were drawn; for a
generated split also the targets, the rounds and the counts per role. Read by `topobench stats`."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from topobench_sim.errors import InputError
from topobench_sim.io.atomic import write_json_atomic
from topobench_sim.io.fields import Fields, load_json

REPORT_SCHEMA = 1


@dataclass(frozen=True)
class GenerationReport:
    """`windows`: judged windows by outcome; `kinds`: revisit / novel / neither counts (when known);
    `role_unit`: environment or block; `details`: what else the stage that wrote it records."""

    windows: dict[str, int]
    role_unit: str
    kinds: dict[str, int] = field(default_factory=dict)
    details: dict = field(default_factory=dict)

    def to_json(self) -> dict:
        """The report.json object."""
        return {"schema_version": REPORT_SCHEMA, **self.details, "role_unit": self.role_unit,
                "windows": dict(sorted(self.windows.items())), "kinds": dict(sorted(self.kinds.items()))}


def report_path(split_dir: Path) -> Path:
    """Where a split keeps its generation report."""
    return Path(split_dir) / "generation" / "report.json"


def write_generation_report(split_dir: Path, report: GenerationReport) -> Path:
    """Write `generation/report.json` into a split folder (or a staged one)."""
    path = report_path(split_dir)
    write_json_atomic(path, report.to_json())
    return path


def read_generation_report(split_dir: Path) -> GenerationReport | None:
    """A split's generation report, or None when it has none (a split made by hand)."""
    path = report_path(split_dir)
    if not path.is_file():
        return None
    f = Fields(load_json(path), path)
    f.schema("schema_version", REPORT_SCHEMA)
    windows, kinds = f.obj("windows").data, f.obj("kinds", {}).data
    for name, d in (("windows", windows), ("kinds", kinds)):
        if not all(isinstance(v, int) and not isinstance(v, bool) for v in d.values()):
            raise InputError(path, f"field '{name}': expected counts")
    details = {k: v for k, v in f.data.items() if k not in {"schema_version", "windows", "kinds", "role_unit"}}
    return GenerationReport(windows, f.str("role_unit"), kinds, details)
