"""The colours every picture of a run shares: the maps, the report, the replay and the
live view draw each cybercar, the pedestrians and SUMO's vehicles alike.

Hex strings for matplotlib; `rgba` turns one into the (r, g, b, a) that sumo-gui takes.
"""

from __future__ import annotations

CYBERCAR_COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b",
                    "#e377c2", "#7f7f7f", "#bcbd22", "#17becf")
"""The k-th cybercar of a scenario takes the k-th colour (round again after ten): matplotlib's
default cycle, so that its plots' first lines match."""
PERSON_COLOUR, PERSON_EDGE = "#9e4fa5", "#5e2a63"
"""Pedestrians: purple."""
VEHICLE_COLOUR = "#6f6f6f"
"""SUMO's vehicles (cars, bicycles): dark grey."""


def cybercar_colour(index: int) -> str:
    """The colour of the `index`-th cybercar of a scenario."""
    return CYBERCAR_COLOURS[index % len(CYBERCAR_COLOURS)]


def rgba(colour: str, alpha: int = 255) -> tuple[int, int, int, int]:
    """'#rrggbb' as sumo-gui's (r, g, b, a), 0-255."""
    value = colour.lstrip("#")
    return int(value[0:2], 16), int(value[2:4], 16), int(value[4:6], 16), alpha
