"""The one exception that poles_gis raises for bad input."""

from __future__ import annotations

from pathlib import Path


class PoleInputError(ValueError):
    """Bad input: a file (or parameter), the field at fault, and what was expected.

    ``str(error)`` is a single line ``source: field: message`` made of the parts that are known,
    so that a command line can print it as it is.

    Attributes:
        message: what is wrong and what was expected.
        source: the file at fault, or None when the input was a function argument.
        field: the field at fault, e.g. ``line 4``, ``features[2]`` or ``spacing_m``.
    """

    def __init__(
        self, message: str, source: Path | str | None = None, field: str | None = None
    ) -> None:
        self.message = " ".join(message.split())
        self.source = None if source is None else str(source)
        self.field = field
        super().__init__(": ".join(part for part in (self.source, field, self.message) if part))
