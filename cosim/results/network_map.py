"""The streets of a SUMO network, drawn as they are: every lane a filled polygon of its own
width, coloured by what it is for (roads, sidewalks, crossings, walking areas, pedestrian
zones), on the junctions' areas.

The polygons of a network are built once per file (`network_polygons`, cached on the file's
path and modification time) and drawn on any matplotlib axes (`draw_network`).
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import shapely
from matplotlib.axes import Axes
from matplotlib.collections import PolyCollection
from matplotlib.patches import Patch

from cosim.errors import InputError
from cosim.geometry import FloatArray
from cosim.results.writer import read_json_object
from cosim.world.network import LaneType, RoadNetwork, load_network

LANE_COLOURS: Mapping[str, str] = {
    "junction": "#c9c9c9",
    "lane": "#b3b3b3",
    "shared_lane": "#e6d5a3",
    "sidewalk": "#dedede",
    "walking_area": "#d6d6d6",
    "crossing": "#ffffff",
}
"""Fill colour of each kind of area (`LaneType`, and the junctions' areas)."""
LANE_LABELS: Mapping[str, str] = {
    "lane": "road",
    "shared_lane": "pedestrian zone (shared)",
    "sidewalk": "sidewalk",
    "walking_area": "walking area",
    "crossing": "crossing",
    "junction": "junction",
}
"""The legend's name of each kind of area."""
BACKGROUND = "#f3f1ec"
_DRAW_ORDER: tuple[str, ...] = ("junction", "walking_area", "sidewalk", "lane",
                                "shared_lane", "crossing")


@dataclass(frozen=True)
class NetworkPolygons:
    """The areas of a network, by kind: each a list of (N, 2) outlines [m, net frame]."""

    areas: Mapping[str, tuple[FloatArray, ...]]
    bounds: tuple[float, float, float, float]
    """(xmin, ymin, xmax, ymax) of the network's areas [m]: its lanes' full widths, beyond
    the centre lines SUMO's boundary encloses."""


def network_polygons(network: RoadNetwork) -> NetworkPolygons:
    """The network's lanes and junctions as filled outlines (cached per file)."""
    stat = network.path.stat()
    return _polygons(network.path, stat.st_mtime_ns, stat.st_size)


@functools.lru_cache(maxsize=8)
def _polygons(path: Path, _mtime_ns: int, _size: int) -> NetworkPolygons:
    network = load_network(path)
    net = network.net
    areas: dict[str, list[FloatArray]] = {kind: [] for kind in _DRAW_ORDER}
    for node in net.getNodes():
        shape = node.getShape()
        if len(shape) >= 3:
            areas["junction"].append(np.asarray(shape, dtype=float)[:, :2])
    for edge in net.getEdges(withInternal=True):
        if edge.getFunction() == "internal":  # inside a junction: its area covers it
            continue
        for lane in edge.getLanes():
            kind: LaneType | None = network.lane_type(lane.getID())
            if kind is None:
                continue
            outline = _lane_outline(np.asarray(lane.getShape(), dtype=float)[:, :2],
                                    lane.getWidth(), closed=kind == "walking_area")
            if outline is not None:
                areas[kind].append(outline)
    (xmin, ymin), (xmax, ymax) = net.getBBoxXY()  # of the centre lines
    for outline in itertools.chain.from_iterable(areas.values()):
        xmin, xmax = min(xmin, float(outline[:, 0].min())), max(xmax, float(outline[:, 0].max()))
        ymin, ymax = min(ymin, float(outline[:, 1].min())), max(ymax, float(outline[:, 1].max()))
    return NetworkPolygons({k: tuple(v) for k, v in areas.items()},
                           (float(xmin), float(ymin), float(xmax), float(ymax)))


def _lane_outline(shape: FloatArray, width_m: float, closed: bool) -> FloatArray | None:
    """The area a lane covers: its centre line grown by half its width (flat ends), or, for
    a walking area, the polygon its shape already is."""
    if closed:
        return shape if len(shape) >= 3 else None
    if len(shape) < 2:
        return None
    area = shapely.LineString(shape).buffer(
        0.5 * width_m, cap_style="flat", join_style="mitre", mitre_limit=3.0)
    if area.is_empty:
        return None
    parts = [g for g in shapely.get_parts(area) if isinstance(g, shapely.Polygon)]
    if not parts:
        return None
    largest = max(parts, key=lambda g: g.area)  # a lane that folds on itself: its largest part
    return np.asarray(largest.exterior.coords, dtype=float)


def recorded_network(run_dir: Path) -> RoadNetwork | None:
    """The network a run drove on (its scenario.json names it), None when that file is not
    there or not readable any more (a run directory copied to another machine): an
    animation is then drawn without its streets."""
    scenario_file = run_dir / "scenario.json"
    if not scenario_file.is_file():
        return None
    try:
        network = read_json_object(scenario_file).get("network")
        return load_network(Path(network)) if isinstance(network, str) else None
    except (InputError, OSError):
        return None


def draw_network(ax: Axes, network: RoadNetwork, *, legend: bool = True) -> NetworkPolygons:
    """Draw the network's areas on `ax` (below anything drawn later), its extent framed
    with equal axes; returns the polygons drawn."""
    polygons = network_polygons(network)
    ax.set_facecolor(BACKGROUND)
    handles = []
    for z, kind in enumerate(_DRAW_ORDER):
        outlines = polygons.areas.get(kind, ())
        if not outlines:
            continue
        edge = "#9a9a9a" if kind == "crossing" else "none"
        ax.add_collection(PolyCollection(list(outlines), facecolors=LANE_COLOURS[kind],
                                         edgecolors=edge, linewidths=0.3, zorder=z * 0.01))
        handles.append(Patch(facecolor=LANE_COLOURS[kind], edgecolor="#9a9a9a",
                             linewidth=0.5, label=LANE_LABELS[kind]))
    xmin, ymin, xmax, ymax = polygons.bounds
    ax.set_xlim(xmin, xmax)
    ax.set_ylim(ymin, ymax)
    ax.set_aspect("equal")
    if legend and handles:
        ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0),
                  fontsize=8, frameon=False)
    return polygons
