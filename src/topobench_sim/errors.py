"""The one error type that bad input becomes: it names the file, what is wrong and how to fix it."""

from __future__ import annotations

from pathlib import Path


class InputError(Exception):
    """Bad input or a refused output: the CLI prints it as one line and exits with code 2."""

    def __init__(self, file: str | Path, what: str, fix: str = "") -> None:
        self.file = str(file)
        self.what = what
        self.fix = fix
        super().__init__(str(self))

    def __str__(self) -> str:
        text = f"{self.file}: {self.what}"
        return f"{text} ({self.fix})" if self.fix else text
