"""Errors that the command line reports in one line with exit code 2 (bad input)."""

from __future__ import annotations

from pathlib import Path


class InputError(Exception):
    """Bad user input: a file, a field of it, and what was expected.

    Attributes:
        source: the file at fault (or None when the input came from the command line).
        field: dotted path of the field at fault, e.g. ``cybercars[0].route.from_edge``.
        line: 1-based line in `source`, when known.
        message: what is wrong and what was expected.
    """

    def __init__(
        self, message: str, *, source: Path | str | None = None, field: str | None = None,
        line: int | None = None,
    ) -> None:
        self.source = source
        self.field = field
        self.line = line
        self.message = message
        super().__init__(self.one_line())

    def one_line(self) -> str:
        """``file:line: field: message`` with the parts that are known, on a single line."""
        where = ""
        if self.source is not None:
            where = str(self.source) + (f":{self.line}" if self.line else "")
        parts = [p for p in (where, self.field) if p]
        text = " ".join(self.message.split())
        return ": ".join([*parts, text])


class RunError(Exception):
    """A run that started on valid input failed (exit code 1)."""
