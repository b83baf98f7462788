"""The one error type that bad input becomes: it names the file, what is wrong and how to fix it."""

from __future__ import annotations

from pathlib import Path


_ONE_LINE = str.maketrans({"\n": "\\n", "\r": "\\r", "\x00": "\\x00"})


class InputError(Exception):
    """Bad input or a refused output: the CLI prints it as one line and exits with code 2."""

    def __init__(self, file: str | Path, what: str, fix: str = "") -> None:
        self.file = str(file)
        self.what = what
        self.fix = fix
        super().__init__(str(self))

    def __reduce__(self):  # so an error raised in a worker process arrives whole
        return (type(self), (self.file, self.what, self.fix))

    def __str__(self) -> str:
        text = f"{self.file}: {self.what}"
        text = f"{text} ({self.fix})" if self.fix else text
        return text.translate(_ONE_LINE)  # a newline inside a quoted field name or value stays visible
