"""A SUMO road network as poles_gis sees it: lanes by use, junction shapes, geo projection.

Frames and units: *net coordinates* are SUMO's Cartesian coordinates in metres (x east, y north)
as written in the .net.xml, i.e. the projected coordinates plus the network's ``netOffset``.
*WGS84* coordinates are longitude and latitude in degrees (EPSG:4326, longitude first).

**Degenerate geometry.** netconvert writes, on real OpenStreetMap data, internal lanes of zero
length (two identical shape points), shapes with repeated points, walking areas that touch
themselves and kerbs too tight to offset. Every lane or edge shape that poles_gis turns into
geometry is read through `clean_shape` (repeated points merged, at least two points kept, a
non-finite coordinate refused), and point queries go through `poles_gis.points.query_points`,
which never hands GEOS a non-finite point (GEOS raises on them).
"""

from __future__ import annotations

import itertools
import math
import xml.sax
from collections.abc import Sequence
from functools import cached_property
from pathlib import Path
from typing import Any, overload

import numpy as np
import pyproj
import shapely
import sumolib
from numpy.typing import NDArray
from shapely.geometry.base import BaseGeometry

from poles_gis.errors import PoleInputError

DEFAULT_VCLASS = "custom1"
"""The vehicle class of the project's cybercars."""

VEHICLE_CLASSES: frozenset[str] = frozenset(sumolib.net.lane.SUMO_VEHICLE_CLASSES)
"""Every vehicle class name that SUMO knows (from sumolib)."""

FOOT_CLASSES: frozenset[str] = frozenset({"pedestrian", "wheelchair"})
"""Classes that walk: a lane that only they may use is a sidewalk or footway, not drivable."""

Lane = Any
"""A ``sumolib.net.lane.Lane`` (sumolib has no type hints)."""
Edge = Any
"""A ``sumolib.net.edge.Edge``."""

FloatArray = NDArray[np.float64]


def check_vclass(vclass: str) -> str:
    """Return `vclass` if SUMO knows it, else raise PoleInputError naming the parameter."""
    if vclass not in VEHICLE_CLASSES:
        raise PoleInputError(
            f"unknown vehicle class {vclass!r}: expected a SUMO vehicle class such as "
            f"{DEFAULT_VCLASS}, passenger or bus",
            field="vclass",
        )
    return vclass


def is_vehicle_lane(lane: Lane) -> bool:
    """True if some class other than pedestrians (and wheelchairs) may use `lane`."""
    return bool(set(lane.getPermissions()) - FOOT_CLASSES)


REPEATED_POINT_M = 1e-3
"""Consecutive shape points nearer than this (m) are one point (netconvert writes 0.01 m)."""


def clean_shape(points: Sequence[Sequence[float]], *, field: str = "shape",
                source: Path | str | None = None) -> FloatArray:
    """A polyline (N x 2, net coordinates, m) without repeated consecutive points.

    A shape that collapses to a single point (a zero-length lane) keeps two copies of it, so
    that it still makes a LineString (of length 0). Heights (a third coordinate) are dropped.

    Raises:
        PoleInputError: no point, or a coordinate that is not a finite number (naming `field`
            and `source`; `check_geometry` finds these when a network is read).
    """
    kept: list[tuple[float, float]] = []
    for point in points:  # a plain loop: shapes have a few points, and this runs per lane
        x, y = float(point[0]), float(point[1])
        if not (math.isfinite(x) and math.isfinite(y)):
            raise PoleInputError("a coordinate is not a finite number", source, field)
        if kept and math.hypot(x - kept[-1][0], y - kept[-1][1]) < REPEATED_POINT_M:
            continue
        kept.append((x, y))
    if not kept:
        raise PoleInputError("no point: expected a polyline", source, field)
    if len(kept) == 1:
        kept.append(kept[0])
    return np.array(kept, dtype=np.float64)


def lane_shape(lane: Lane) -> FloatArray:
    """The centre line of a lane through `clean_shape` (N x 2, net coordinates, m)."""
    return clean_shape(lane.getShape(), field=f"lane {lane.getID()} shape")


def check_geometry(sumo_net: Any, source: Path | str) -> None:
    """PoleInputError naming the first lane or junction of a ``sumolib.net.Net`` whose shape
    has a coordinate that is not a finite number (``nan``, ``inf``: GEOS cannot use them)."""
    for edge in sumo_net.getEdges(withInternal=True):
        for lane in edge.getLanes():
            if not all(map(math.isfinite, itertools.chain.from_iterable(lane.getShape()))):
                clean_shape(lane.getShape(), field=f"lane {lane.getID()} shape", source=source)
    for node in sumo_net.getNodes():
        outline = node.getShape()
        if not all(map(math.isfinite, itertools.chain.from_iterable(outline))):
            clean_shape(outline, field=f"junction {node.getID()} shape", source=source)


def lane_lines(lanes: Sequence[Lane]) -> NDArray[np.object_]:
    """The centre line of each lane (shapely LineStrings, net coordinates), through
    `clean_shape`: a zero-length lane is a LineString of length 0."""
    shapes = [lane_shape(lane) for lane in lanes]
    if not shapes:
        return np.empty(0, dtype=object)
    indices = np.repeat(np.arange(len(shapes)), [len(shape) for shape in shapes])
    return np.asarray(shapely.linestrings(np.concatenate(shapes), indices=indices), dtype=object)


def lane_polygons(lanes: Sequence[Lane]) -> NDArray[np.object_]:
    """The area of each lane: its centre line buffered by half its width (round caps); the
    area of a zero-length lane is the disc of half its width about its point."""
    widths = np.array([lane.getWidth() for lane in lanes], dtype=np.float64)
    return np.asarray(shapely.buffer(lane_lines(lanes), widths / 2.0), dtype=object)


class GeoProjection:
    """Conversion between net coordinates (metres) and WGS84 longitude/latitude (degrees).

    Built with pyproj from the network's ``projParameter`` and ``netOffset``:
    ``projected = net - netOffset``, then the inverse projection to EPSG:4326.
    """

    def __init__(self, crs: pyproj.CRS, net_offset: tuple[float, float]) -> None:
        self.crs = crs
        self.net_offset = net_offset
        self._to_wgs84 = pyproj.Transformer.from_crs(crs, "EPSG:4326", always_xy=True)

    @overload
    def to_lonlat(self, x: float, y: float) -> tuple[float, float]: ...
    @overload
    def to_lonlat(self, x: FloatArray, y: FloatArray) -> tuple[FloatArray, FloatArray]: ...

    def to_lonlat(self, x: Any, y: Any) -> tuple[Any, Any]:
        """Net coordinates (m) to (longitude, latitude) in degrees; scalars or arrays."""
        dx, dy = self.net_offset
        lon, lat = self._to_wgs84.transform(np.asarray(x) - dx, np.asarray(y) - dy)
        return _like(x, lon), _like(y, lat)

    @overload
    def from_lonlat(self, lon: float, lat: float) -> tuple[float, float]: ...
    @overload
    def from_lonlat(self, lon: FloatArray, lat: FloatArray) -> tuple[FloatArray, FloatArray]: ...

    def from_lonlat(self, lon: Any, lat: Any) -> tuple[Any, Any]:
        """(Longitude, latitude) in degrees to net coordinates (m); scalars or arrays."""
        dx, dy = self.net_offset
        px, py = self._to_wgs84.transform(
            np.asarray(lon), np.asarray(lat), direction=pyproj.enums.TransformDirection.INVERSE
        )
        return _like(lon, np.asarray(px) + dx), _like(lat, np.asarray(py) + dy)


def _like(template: Any, value: Any) -> Any:
    """`value` as a float if `template` is a scalar, else as a float64 array."""
    if np.ndim(template) == 0:
        return float(value)
    return np.asarray(value, dtype=np.float64)


class Network:
    """A SUMO network read with its internal lanes, with the queries that poles_gis needs.

    Attributes:
        source: the .net.xml file it was read from.
        sumo: the ``sumolib.net.Net`` itself.
    """

    def __init__(self, sumo_net: Any, source: Path | str) -> None:
        self.sumo = sumo_net
        self.source = Path(source)

    @cached_property
    def projection(self) -> GeoProjection | None:
        """The geo projection, or None when the network has none (``projParameter="!"``)."""
        if not self.sumo.hasGeoProj():
            return None
        try:
            crs = self.sumo.getGeoProj().crs
        except (pyproj.exceptions.CRSError, RuntimeError) as error:
            raise PoleInputError(
                f"unusable projParameter ({error}): expected a PROJ definition or '!'", self.source
            ) from error
        x_off, y_off = self.sumo.getLocationOffset()
        return GeoProjection(crs, (float(x_off), float(y_off)))

    def require_projection(self, purpose: str) -> GeoProjection:
        """The geo projection; PoleInputError saying that `purpose` needs one if there is none."""
        if self.projection is None:
            raise PoleInputError(
                f"the network has no geo projection (projParameter '!'), needed to {purpose}",
                self.source,
            )
        return self.projection

    @overload
    def to_lonlat(self, x: float, y: float) -> tuple[float, float]: ...
    @overload
    def to_lonlat(self, x: FloatArray, y: FloatArray) -> tuple[FloatArray, FloatArray]: ...

    def to_lonlat(self, x: Any, y: Any) -> tuple[Any, Any]:
        """Net coordinates (m) to WGS84 (lon, lat) degrees; PoleInputError without projection."""
        return self.require_projection("convert to longitude/latitude").to_lonlat(x, y)

    @overload
    def from_lonlat(self, lon: float, lat: float) -> tuple[float, float]: ...
    @overload
    def from_lonlat(self, lon: FloatArray, lat: FloatArray) -> tuple[FloatArray, FloatArray]: ...

    def from_lonlat(self, lon: Any, lat: Any) -> tuple[Any, Any]:
        """WGS84 (lon, lat) degrees to net coordinates (m); PoleInputError without projection."""
        return self.require_projection("convert longitude/latitude").from_lonlat(lon, lat)

    @cached_property
    def bounds(self) -> tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax) of the network's geometry in net coordinates (m)."""
        (xmin, ymin), (xmax, ymax) = self.sumo.getBBoxXY()
        return float(xmin), float(ymin), float(xmax), float(ymax)

    def edge(self, edge_id: str) -> Edge:
        """The edge `edge_id`; PoleInputError if the network has none of that id."""
        if not self.sumo.hasEdge(edge_id):
            raise PoleInputError(f"no edge {edge_id!r} in the network", self.source, "edges")
        return self.sumo.getEdge(edge_id)

    def lane(self, lane_id: str) -> Lane:
        """The lane `lane_id`; PoleInputError if the network has none of that id."""
        try:
            return self.sumo.getLane(lane_id)
        except (KeyError, ValueError) as error:
            raise PoleInputError(
                f"no lane {lane_id!r} in the network", self.source, "lanes"
            ) from error

    def normal_edges(self) -> list[Edge]:
        """Every edge that is not internal, a crossing or a walking area, sorted by id."""
        return sorted(e for e in self.sumo.getEdges(withInternal=False) if not e.isSpecial())

    def drivable_lanes(self, vclass: str = DEFAULT_VCLASS) -> list[Lane]:
        """The lanes of normal edges that `vclass` may use, sidewalks excluded, sorted by id."""
        check_vclass(vclass)
        return [
            lane for edge in self.normal_edges() for lane in edge.getLanes()
            if lane.allows(vclass) and is_vehicle_lane(lane)
        ]

    @cached_property
    def vehicle_lane_areas(self) -> NDArray[np.object_]:
        """Areas of every lane that a class other than pedestrians may use, internal included.

        These are the areas where no pole may stand (see `lane_polygons`).
        """
        lanes = [
            lane for edge in self.sumo.getEdges(withInternal=True)
            for lane in edge.getLanes() if is_vehicle_lane(lane)
        ]
        return lane_polygons(lanes)

    @cached_property
    def vehicle_lane_index(self) -> shapely.STRtree:
        """STRtree over `vehicle_lane_areas` (tree indices are indices into that array)."""
        return shapely.STRtree(self.vehicle_lane_areas)

    @cached_property
    def junction_index(self) -> shapely.STRtree:
        """STRtree over the values of `junction_shapes`, in their order."""
        return shapely.STRtree(list(self.junction_shapes.values()))

    @cached_property
    def junction_shapes(self) -> dict[str, BaseGeometry]:
        """Junction id to its shape (shapely polygon, net coordinates), for shapes with area.

        An outline is read through `clean_shape`; one that crosses or touches itself is
        repaired (``make_valid``) and only its polygonal parts are kept.
        """
        shapes: dict[str, BaseGeometry] = {}
        for node in self.sumo.getNodes():
            outline = node.getShape()
            if not outline:
                continue
            ring = clean_shape(outline, field=f"junction {node.getID()} shape",
                               source=self.source)
            if len(ring) < 3:
                continue
            polygon = _polygonal(shapely.make_valid(shapely.Polygon(ring)))
            if polygon.area > 0.0:
                shapes[node.getID()] = polygon
        return shapes


def _polygonal(geometry: BaseGeometry) -> BaseGeometry:
    """The polygons of a geometry (the lines and points that ``make_valid`` may leave of a
    self-touching outline dropped), as one geometry."""
    parts = [g for g in shapely.get_parts(geometry)
             if isinstance(g, shapely.Polygon | shapely.MultiPolygon)]
    return shapely.union_all(parts) if parts else shapely.Polygon()


def read_network(path: Path | str) -> Network:
    """Read a SUMO .net.xml (or .net.xml.gz) with its internal lanes.

    Raises:
        PoleInputError: the file is missing or is not a SUMO network.
    """
    path = Path(path)
    if not path.is_file():
        raise PoleInputError("file not found: expected a SUMO network (.net.xml)", path)
    try:
        sumo_net = sumolib.net.readNet(str(path), withInternal=True)
        sumo_net.getLocationOffset()
    except (xml.sax.SAXException, KeyError, ValueError, OSError, EOFError) as error:
        raise PoleInputError(
            f"not a SUMO network ({type(error).__name__}): expected a .net.xml written by "
            "netconvert",
            path,
        ) from error
    if not sumo_net.getEdges(withInternal=False):
        raise PoleInputError("not a SUMO network: it has no edges", path)
    check_geometry(sumo_net, path)
    return Network(sumo_net, path)
