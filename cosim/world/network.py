"""The road network as the world sees it: a SUMO .net.xml read with sumolib.

Loading checks that the file is a SUMO network whose shapes are finite numbers (GEOS, the
geometry engine of the pole layouts, cannot use ``nan`` or ``inf``); edge and route look-ups
fail with a one-line `InputError` that names the scenario field and suggests close edge ids.
"""

from __future__ import annotations

import difflib
import functools
import itertools
import xml.sax
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import sumolib

from cosim.errors import InputError
from poles_gis.errors import PoleInputError
from poles_gis.network import check_geometry

CYBERCAR_VCLASS = "custom1"
"""SUMO vehicle class of the cybercars: allowed on ordinary roads and in pedestrian zones."""


@dataclass(frozen=True)
class RoadNetwork:
    """A SUMO network, with internal (junction) lanes.

    Attributes:
        path: the .net.xml file.
        net: the sumolib network.
    """

    path: Path
    net: Any

    def edge(self, edge_id: str, *, source: Path | None = None, field: str | None = None,
             vclass: str = CYBERCAR_VCLASS) -> Any:
        """The normal edge `edge_id`, which must allow `vclass`.

        Raises:
            InputError: if the edge does not exist or does not allow the class.
        """
        if not self.net.hasEdge(edge_id) or self.net.getEdge(edge_id).getFunction() == "internal":
            ids = [e.getID() for e in self.net.getEdges(withInternal=False)]
            close = difflib.get_close_matches(edge_id, ids, n=3, cutoff=0.5)
            hint = f" (did you mean {', '.join(repr(c) for c in close)}?)" if close else ""
            raise InputError(f"edge {edge_id!r} does not exist in {self.path.name}{hint}",
                             source=source, field=field)
        edge = self.net.getEdge(edge_id)
        if not edge.allows(vclass):
            raise InputError(
                f"edge {edge_id!r} does not allow the vehicle class {vclass!r}", source=source,
                field=field,
            )
        return edge

    def shortest_route(self, from_id: str, to_id: str, *, vclass: str = CYBERCAR_VCLASS,
                       source: Path | None = None, field: str | None = None) -> list[str]:
        """Edge ids of the shortest route from one edge to another for `vclass`.

        Raises:
            InputError: if an edge is bad or the destination cannot be reached.
        """
        start = self.edge(from_id, source=source, field=f"{field}.from_edge", vclass=vclass)
        end = self.edge(to_id, source=source, field=f"{field}.to_edge", vclass=vclass)
        edges, _ = self.net.getShortestPath(start, end, vClass=vclass)
        if edges is None:
            raise InputError(
                f"no route for class {vclass!r} from edge {from_id!r} to edge {to_id!r}",
                source=source, field=field,
            )
        return [e.getID() for e in edges]

    def check_chain(self, edge_ids: Sequence[str], *, loop: bool = False,
                    vclass: str = CYBERCAR_VCLASS, source: Path | None = None,
                    field: str | None = None) -> None:
        """Check that each edge leads into the next for `vclass` (and the last into the first
        for a loop).

        Raises:
            InputError: naming the first break.
        """
        edges = [self.edge(e, source=source, field=f"{field}.edges[{i}]", vclass=vclass)
                 for i, e in enumerate(edge_ids)]
        pairs = list(itertools.pairwise(edges))
        if loop:
            pairs.append((edges[-1], edges[0]))
        for i, (a, b) in enumerate(pairs):
            if not any(c.allows(vclass) for c in a.getConnections(b)):
                at = f"edges[{i}]" if i < len(edges) - 1 else "loop"
                raise InputError(
                    f"edge {a.getID()!r} does not lead into {b.getID()!r} for class {vclass!r}",
                    source=source, field=f"{field}.{at}",
                )

    def nearest_edge(self, x_m: float, y_m: float, vclass: str) -> str:
        """The normal edge allowing `vclass` nearest to (x, y) (within 200 m).

        Raises:
            InputError: if there is none.
        """
        for radius in (10.0, 50.0, 200.0):
            near = [(d, e.getID()) for e, d in self.net.getNeighboringEdges(x_m, y_m, radius)
                    if e.getFunction() != "internal" and e.allows(vclass)]
            if near:
                return str(min(near)[1])
        raise InputError(f"no edge for class {vclass!r} within 200 m of ({x_m:.0f}, {y_m:.0f})",
                         source=self.path)


@functools.lru_cache(maxsize=4)
def load_network(path: Path) -> RoadNetwork:
    """Read a SUMO network with its internal lanes (cached per path).

    Raises:
        InputError: if the file cannot be read or is not a SUMO network.
    """
    if not path.is_file():
        raise InputError("network file not found", source=path)
    try:
        net = sumolib.net.readNet(str(path), withInternal=True, withPedestrianConnections=True)
    except (xml.sax.SAXException, OSError, ValueError, KeyError, IndexError) as exc:
        raise InputError(f"not a readable SUMO network ({exc})", source=path) from None
    if not net.getEdges(withInternal=False):
        raise InputError("not a SUMO network: it has no edges", source=path)
    try:
        check_geometry(net, path)
    except PoleInputError as exc:
        raise InputError(exc.message, source=path, field=exc.field) from None
    return RoadNetwork(path, net)
