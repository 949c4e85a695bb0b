"""The building blocks of scenario sections: the strict base model, file paths, ids, time
windows and zones.

Every section of the schema (`cosim.scenario`) and every registered fault and event kind
(`cosim.faults`, `cosim.events`) is built from these, so that a kind module needs neither
the scenario nor the world.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Self

from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    ValidationInfo,
    model_validator,
)


def _resolve_path(value: object, info: ValidationInfo) -> object:
    """Resolve a path given in a scenario file against the scenario's directory."""
    if not isinstance(value, str | Path):
        return value
    path = Path(value).expanduser()
    base = (info.context or {}).get("base_dir")
    if not path.is_absolute() and base is not None:
        path = Path(base) / path
    return path.resolve()


def _must_exist(path: Path) -> Path:
    if not path.is_file():
        raise ValueError(f"file not found: {path}")
    return path


InputFile = Annotated[Path, BeforeValidator(_resolve_path), AfterValidator(_must_exist)]
"""A path to an existing file, relative to the scenario file."""

Identifier = Annotated[str, Field(pattern=r"^[A-Za-z0-9_.\-]+$", min_length=1, max_length=64)]
"""An id usable in SUMO and in file names: letters, digits, `_`, `.`, `-`."""

EdgeId = Annotated[str, Field(min_length=1)]


class StrictModel(BaseModel):
    """Base of every scenario section: unknown keys refused, no type coercion, no infinite
    or NaN number (YAML's ``.inf`` and ``.nan``)."""

    model_config = ConfigDict(extra="forbid", strict=True, frozen=True, allow_inf_nan=False,
                              use_attribute_docstrings=True)


class TimeWindow(StrictModel):
    """A time window [s]."""

    start_s: float = Field(ge=0.0)
    """Start [s]."""
    end_s: float = Field(gt=0.0)
    """End [s]."""

    @model_validator(mode="after")
    def _ordered(self) -> Self:
        if self.end_s <= self.start_s:
            raise ValueError(f"end_s {self.end_s} must be after start_s {self.start_s}")
        return self


class Zone(StrictModel):
    """A disc in net coordinates [m]."""

    x_m: float
    """Centre, east [m]."""
    y_m: float
    """Centre, north [m]."""
    radius_m: float = Field(gt=0.0, le=10_000.0)
    """Radius [m]."""
