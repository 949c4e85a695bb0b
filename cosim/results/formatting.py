"""How numbers and flags are shown in tables (the command line's and the report's)."""

from __future__ import annotations

from typing import Any


def format_value(value: Any, digits: int = 2, missing: str = "-") -> str:
    """A table cell: floats to `digits` decimals, booleans as yes/no, None as `missing`."""
    if value is None:
        return missing
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.{digits}f}"
    return str(value)
