"""The scenario's reflective-pole layout, read with poles_gis against the scenario's network."""

from __future__ import annotations

from pathlib import Path

from cosim.errors import InputError
from cosim.world.network import RoadNetwork
from poles_gis.errors import PoleInputError
from poles_gis.formats import read_poles
from poles_gis.network import Network
from poles_gis.pole import Pole


def gis_network(network: RoadNetwork) -> Network:
    """The poles_gis view of an already loaded network (no second parse)."""
    return Network(network.net, network.path)


def load_layout(path: Path, network: RoadNetwork, *, source: Path | None = None) -> list[Pole]:
    """The poles of a layout file, checked to belong to the network: read through the
    network's own projection, ``x_net``/``y_net`` agreeing with the geometry, every pole on
    the network (see `poles_gis.formats`).

    Raises:
        InputError: unreadable layout or one made for another network, naming the scenario
            field, the layout file and the feature or line at fault.
    """
    try:
        return read_poles(path, gis_network(network))
    except PoleInputError as exc:
        where = ": ".join(part for part in (exc.source or str(path), exc.field) if part)
        raise InputError(f"{where}: {exc.message}", source=source, field="poles") from None
