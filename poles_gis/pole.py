"""A reflective pole: the record that layouts, files, coverage and the pole database share.

Frames and units: net coordinates in metres (see `poles_gis.network`). This module needs
nothing but the standard library, so that what imports a pole (the pole database, a
cybercar's onboard software) does not load sumolib or pyproj.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

Side = Literal["right", "left"]
"""A side of an edge, relative to its direction of travel."""


@dataclass(frozen=True)
class Pole:
    """A reflective pole.

    Attributes:
        id: stable, readable id (``P0001``, ...).
        x: position east in net coordinates (m).
        y: position north in net coordinates (m).
        edge: the edge it was planted beside, if known.
        side: the side of that edge, relative to its direction of travel, if known.
        offset_m: distance from the outer edge of the edge's outermost vehicle lane (m), if known.
        diameter_m: pole diameter (m).
    """

    id: str
    x: float
    y: float
    edge: str | None = None
    side: Side | None = None
    offset_m: float | None = None
    diameter_m: float = 0.05
