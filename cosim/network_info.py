"""`cosim network info`: what a SUMO network holds, to write a scenario on it without
opening the .net.xml: its extent and geo-reference, its lanes by use, the edges a cybercar
may drive (names, lengths, speed limits), and a map of them to pick routes from.
"""

from __future__ import annotations

import argparse
import itertools
import math
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from rich.console import Console

from cosim.world.network import CYBERCAR_VCLASS, RoadNetwork, load_network


@dataclass(frozen=True)
class EdgeInfo:
    """A normal edge a cybercar may drive."""

    id: str
    name: str
    length_m: float
    speed_limit_mps: float
    lanes: int
    """Its lanes a cybercar may drive on."""
    shared: bool
    """Pedestrians walk on its cybercar lanes (a pedestrian zone)."""


@dataclass(frozen=True)
class NetworkInfo:
    """A network's summary (see `network_info`)."""

    path: Path
    bounds: tuple[float, float, float, float]
    geo_projection: str | None
    """The PROJ string of its geo-reference, None for plain coordinates."""
    location_offset: tuple[float, float]
    edges: int
    """Normal edges (junctions' internal edges, crossings and walking areas apart)."""
    junctions: int
    traffic_lights: int
    lane_km: dict[str, float]
    """Length of lanes of each use (`LaneType`) [km], crossings and walking areas included."""
    cybercar_edges: tuple[EdgeInfo, ...]


def network_info(network: RoadNetwork) -> NetworkInfo:
    """What `network` holds."""
    net = network.net
    km: Counter[str] = Counter()
    for edge in net.getEdges(withInternal=True):
        if edge.getFunction() == "internal":
            continue
        for lane in edge.getLanes():
            kind = network.lane_type(lane.getID())
            if kind is not None:
                km[kind] += lane.getLength() / 1000.0
    normal = net.getEdges(withInternal=False)
    cybercar = []
    for edge in sorted(normal, key=lambda e: e.getID()):
        lanes = [lane for lane in edge.getLanes() if lane.allows(CYBERCAR_VCLASS)]
        if not lanes:
            continue
        cybercar.append(EdgeInfo(
            edge.getID(), edge.getName() or "", float(edge.getLength()),
            max(float(lane.getSpeed()) for lane in lanes), len(lanes),
            any(lane.allows("pedestrian") for lane in lanes)))
    (xmin, ymin), (xmax, ymax) = net.getBBoxXY()
    offset = net.getLocationOffset()
    return NetworkInfo(
        network.path, (float(xmin), float(ymin), float(xmax), float(ymax)),
        str(net.getGeoProj().srs) if net.hasGeoProj() else None,
        (float(offset[0]), float(offset[1])), len(normal), len(net.getNodes()),
        len(net.getTrafficLights()), {k: km[k] for k in sorted(km)}, tuple(cybercar))


def describe(info: NetworkInfo) -> str:
    """The summary as printed by `cosim network info`."""
    xmin, ymin, xmax, ymax = info.bounds
    lanes = ", ".join(f"{kind.replace('_', ' ')} {length:.1f} km"
                      for kind, length in info.lane_km.items())
    dx, dy = info.location_offset
    geo = (f"{info.geo_projection}; projected x, y = net x, y - ({dx:.1f}, {dy:.1f}) m"
           if info.geo_projection else "none (plain coordinates)")
    return (f"{info.path.name}: {info.edges} edges, {info.junctions} junctions, "
            f"{info.traffic_lights} traffic lights\n"
            f"extent: x {xmin:.0f} to {xmax:.0f} m, y {ymin:.0f} to {ymax:.0f} m "
            f"({(xmax - xmin) / 1000:.2f} x {(ymax - ymin) / 1000:.2f} km)\n"
            f"geo-reference: {geo}\n"
            f"lanes: {lanes or 'none'}\n"
            f"edges a cybercar may drive: {len(info.cybercar_edges)}")


def edge_table(info: NetworkInfo) -> str:
    """The edges a cybercar may drive, one per line: id, length, speed limit, lanes,
    whether pedestrians share them, street name."""
    width = max((len(e.id) for e in info.cybercar_edges), default=4)
    lines = [f"{'edge':<{width}}  {'length':>8}  {'limit':>9}  lanes  shared  name"]
    for e in info.cybercar_edges:
        lines.append(f"{e.id:<{width}}  {e.length_m:>6.1f} m  {e.speed_limit_mps * 3.6:>5.0f} "
                     f"km/h  {e.lanes:>5}  {'yes' if e.shared else 'no':>6}  {e.name}")
    return "\n".join(lines)


def draw_map(network: RoadNetwork, info: NetworkInfo, path: Path) -> None:
    """A PNG of the network's streets, each edge a cybercar may drive labelled with its id
    at its middle, along it (written whole, or not at all)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from cosim.results.network_map import draw_network
    from cosim.results.plots import save_figure

    xmin, ymin, xmax, ymax = info.bounds
    span = max(xmax - xmin, ymax - ymin, 1.0)
    inches = min(max(span / 60.0, 8.0), 40.0)  # about 60 m per inch, 8 to 40 inches
    scale = inches / span
    figure = Figure(figsize=(max((xmax - xmin) * scale, 4.0) + 2.5,
                             max((ymax - ymin) * scale, 4.0)))
    FigureCanvasAgg(figure)
    ax = figure.add_subplot()
    draw_network(ax, network)
    ids = {e.id for e in info.cybercar_edges}
    for edge in network.net.getEdges(withInternal=False):
        if edge.getID() not in ids or edge.getLength() < 8.0:
            continue
        shape = edge.getShape()
        x, y, angle = _middle(shape)
        ax.text(x, y, edge.getID(), fontsize=4.5, rotation=angle, rotation_mode="anchor",
                ha="center", va="center", color="#1f3b73", zorder=5)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"{info.path.name}: the edges a cybercar may drive, by id", fontsize=10)
    save_figure(figure, path, dpi=150, bbox_inches="tight")


def _middle(shape: Any) -> tuple[float, float, float]:
    """The point half-way along a polyline, and the text angle along it there [deg, kept
    upright]."""
    pts = [(float(p[0]), float(p[1])) for p in shape]
    lengths = [math.dist(a, b) for a, b in itertools.pairwise(pts)]
    half = 0.5 * sum(lengths)
    for (a, b), length in zip(itertools.pairwise(pts), lengths, strict=True):
        if half <= length and length > 0.0:
            f = half / length
            angle = math.degrees(math.atan2(b[1] - a[1], b[0] - a[0]))
            if angle > 90.0:
                angle -= 180.0
            elif angle < -90.0:
                angle += 180.0
            return a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), angle
        half -= length
    return pts[-1][0], pts[-1][1], 0.0


def add_parser(commands: Any) -> None:
    """Register `cosim network info` among the `network` commands."""
    info = commands.add_parser(
        "info", help="what a network holds: extent, lanes, the edges a cybercar may drive")
    info.add_argument("network", type=Path, help="SUMO network (.net.xml or .net.xml.gz)")
    info.add_argument("--edges", action="store_true",
                      help="list the edges a cybercar may drive: id, length, speed limit, "
                           "lanes, shared with pedestrians, street name")
    info.add_argument("--map", type=Path, metavar="FILE.png",
                      help="draw the streets, each edge a cybercar may drive labelled by id")
    info.set_defaults(handler=_cmd_info)


def _cmd_info(args: argparse.Namespace, console: Console) -> int:
    from cosim.paths import check_output_file

    out = check_output_file(args.map, "--map") if args.map is not None else None
    network = load_network(args.network)
    info = network_info(network)
    console.print(describe(info))
    if args.edges:
        console.print(edge_table(info))
    if out is not None:
        draw_map(network, info, out)
        console.print(f"map: {out}")
    return 0
