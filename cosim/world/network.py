"""The road network as the world sees it: a SUMO .net.xml read with sumolib.

Loading checks that the file is a SUMO network whose shapes are finite numbers (GEOS, the
geometry engine of the pole layouts, cannot use ``nan`` or ``inf``); edge and route look-ups
fail with a one-line `InputError` that names the scenario field and suggests close edge ids.
"""

from __future__ import annotations

import difflib
import functools
import gzip
import heapq
import itertools
import math
import xml.sax
import zlib
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import sumolib

from cosim.errors import InputError
from poles_gis.errors import PoleInputError
from poles_gis.network import check_geometry

CYBERCAR_VCLASS = "custom1"
"""SUMO vehicle class of the cybercars: allowed on ordinary roads and in pedestrian zones."""

Connection = tuple[str, str]
"""A turn from one normal edge into the next: (from edge id, to edge id)."""

LaneType = Literal["lane", "shared_lane", "sidewalk", "walking_area", "crossing"]
"""What a lane is for road users: ``crossing`` and ``walking_area`` (the junction's
pedestrian areas), ``sidewalk`` (pedestrians only), ``shared_lane`` (pedestrians and
vehicles: a pedestrian zone), ``lane`` (vehicles only)."""
_JUNCTION_LANE_TYPES: dict[str, LaneType] = {"crossing": "crossing",
                                             "walkingarea": "walking_area"}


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
                       source: Path | None = None, field: str | None = None,
                       avoid: frozenset[Connection] = frozenset()) -> list[str]:
        """Edge ids of the shortest route from one edge to another for `vclass`, not taking
        the turns in `avoid`.

        Raises:
            InputError: if an edge is bad or the destination cannot be reached.
        """
        start = self.edge(from_id, source=source, field=f"{field}.from_edge", vclass=vclass)
        end = self.edge(to_id, source=source, field=f"{field}.to_edge", vclass=vclass)
        if avoid:
            route = self.route_avoiding(from_id, to_id, avoid, vclass=vclass)
        else:
            edges, _ = self.net.getShortestPath(start, end, vClass=vclass)
            route = None if edges is None else [e.getID() for e in edges]
        if route is None:
            raise InputError(
                f"no route for class {vclass!r} from edge {from_id!r} to edge {to_id!r}",
                source=source, field=field,
            )
        return route

    def route_avoiding(self, from_id: str, to_id: str, avoid: frozenset[Connection], *,
                       vclass: str = CYBERCAR_VCLASS) -> list[str] | None:
        """The shortest route (by edge length, as SUMO's router counts it) from one edge to
        another for `vclass` that takes none of the turns in `avoid`; None if there is
        none. Ties are broken by edge id, so the answer does not depend on the order the
        network lists its edges in."""
        net = self.net
        best: dict[str, float] = {from_id: 0.0}
        previous: dict[str, str] = {}
        queue: list[tuple[float, str]] = [(0.0, from_id)]
        while queue:
            cost, edge_id = heapq.heappop(queue)
            if edge_id == to_id:
                route = [edge_id]
                while route[-1] != from_id:
                    route.append(previous[route[-1]])
                return route[::-1]
            if cost > best[edge_id]:
                continue
            edge = net.getEdge(edge_id)
            for nxt, conns in edge.getOutgoing().items():
                nxt_id = nxt.getID()
                if ((edge_id, nxt_id) in avoid or nxt.getFunction() != ""
                        or not nxt.allows(vclass)
                        or not any(c.allows(vclass) and c.getFromLane().allows(vclass)
                                   and c.getToLane().allows(vclass) for c in conns)):
                    continue
                step = cost + float(nxt.getLength())
                if step < best.get(nxt_id, math.inf):
                    best[nxt_id] = step
                    previous[nxt_id] = edge_id
                    heapq.heappush(queue, (step, nxt_id))
        return None

    def is_turnaround(self, from_id: str, to_id: str) -> bool:
        """True when the turn from one edge into the other goes back the way it came (the
        reverse edge, between the same two junctions)."""
        a, b = self.net.getEdge(from_id), self.net.getEdge(to_id)
        return bool(a.getFromNode() == b.getToNode() and a.getToNode() == b.getFromNode())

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

    def lane_type(self, lane_id: str) -> LaneType | None:
        """The type of the lane `lane_id` (normal or internal); None for an id the network
        does not have (an empty one included)."""
        return _lane_type(self.net, lane_id) if lane_id else None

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


def _lane_type(net: Any, lane_id: str) -> LaneType | None:
    try:
        lane = net.getLane(lane_id)
    except (KeyError, ValueError, IndexError):
        return None
    junction = _JUNCTION_LANE_TYPES.get(lane.getEdge().getFunction())
    if junction is not None:
        return junction
    allowed = lane.getPermissions()
    if "pedestrian" not in allowed:
        return "lane"
    return "sidewalk" if len(allowed) == 1 else "shared_lane"


def load_network(path: Path) -> RoadNetwork:
    """Read a SUMO network with its internal lanes (cached per file: a file written again
    since, as by a new import into the same directory, is read again).

    Raises:
        InputError: if the file cannot be read or is not a SUMO network.
    """
    if not path.is_file():
        raise InputError("network file not found", source=path)
    stat = path.stat()
    return _read_network(path, stat.st_mtime_ns, stat.st_size)


PROLOGUE_BYTES = 65_536
"""How much of a network file is searched for a DOCTYPE before its root element."""


def _check_prologue(path: Path) -> None:
    """Refuse a network whose DOCTYPE declares entities: Python's XML readers leave them
    out, SUMO fails on them ("Process Error"), and an external one is a way to read other
    files (XXE).

    Raises:
        InputError: naming the file.
    """
    opener = gzip.open if path.suffix == ".gz" else open
    try:
        with opener(path, "rb") as stream:
            head = stream.read(PROLOGUE_BYTES)
    except (OSError, EOFError, zlib.error):
        return  # the reader says what is wrong with it
    root = head.find(b"<net")
    prologue = head if root < 0 else head[:root]
    if b"<!ENTITY" in prologue:
        raise InputError("its DOCTYPE declares XML entities, which SUMO does not read: "
                         "remove the DOCTYPE (netconvert never writes one)", source=path)


@functools.lru_cache(maxsize=4)
def _read_network(path: Path, _mtime_ns: int, _size: int) -> RoadNetwork:
    """The network at `path` as it was at that modification time and size."""
    _check_prologue(path)
    try:
        net = sumolib.net.readNet(str(path), withInternal=True, withPedestrianConnections=True)
    except (xml.sax.SAXException, OSError, ValueError, KeyError, IndexError, EOFError,
            zlib.error) as exc:  # EOFError, zlib.error: a truncated or damaged .net.xml.gz
        raise InputError(f"not a readable SUMO network ({exc or type(exc).__name__})",
                         source=path) from None
    if not net.getEdges(withInternal=False):
        raise InputError("not a SUMO network: it has no edges", source=path)
    try:
        check_geometry(net, path)
    except PoleInputError as exc:
        raise InputError(exc.message, source=path, field=exc.field) from None
    return RoadNetwork(path, net)
