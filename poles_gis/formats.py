"""Pole layout files: GeoJSON (RFC 7946), CSV, and SUMO additional files of POIs.

Frames and units: ``x``/``y``/``x_net``/``y_net`` are net coordinates in metres (see
`poles_gis.network`); ``lon``/``lat`` and GeoJSON coordinates are WGS84 degrees, longitude first.

* GeoJSON: a FeatureCollection of Point features with properties ``id``, ``edge``, ``side``,
  ``offset_m``, ``x_net``, ``y_net``, ``diameter_m``. When the network has no geo projection the
  coordinates are net coordinates, and the top-level member ``crs_note`` says so.
* CSV: a header line, then one pole per line; columns ``id,x,y`` (net coordinates) or
  ``id,lon,lat`` (WGS84, needs the network), an optional ``diameter_m``; other columns ignored.
* SUMO additional file: one ``<poi type="reflective_pole">`` per pole, for sumo-gui.

Files are written atomically (to ``NAME.tmp``, then renamed). Readers raise PoleInputError with
a one-line message naming the file and the feature or line at fault.

**Geo-reference.** Read against a network, a layout must belong to it. A GeoJSON's positions
are its geometry: WGS84 longitude/latitude projected through the network's own projection
(pyproj, from its ``projParameter`` and ``netOffset``), or net coordinates when the file has
our ``crs_note``. ``x_net``/``y_net``, which the writer adds, must agree with that position to
within `AGREEMENT_M` (1 m), and every pole must lie within `BOUNDS_MARGIN_M` (50 m) of the
network's bounding box: a layout made for another city, or for another conversion of the
network with another ``netOffset``, is refused in one line instead of being used where it does
not belong. Where ``x_net``/``y_net`` agree with the geometry to within `SAME_POINT_M` (1 mm:
the writer renders one point both ways, each to 0.1 mm), they are that point in net
coordinates and are taken as they are, so that a layout read back gives the positions it was
written with, bit for bit. CSV positions (``x,y``, or ``lon,lat`` through the projection) are
checked against the bounding box. Without a network nothing can be checked: ``x_net`` and
``y_net`` are taken as they are.
"""

from __future__ import annotations

import csv
import io
import itertools
import json
import math
import os
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any, cast

import numpy as np
from numpy.typing import NDArray

from poles_gis.errors import PoleInputError
from poles_gis.network import Network
from poles_gis.pole import Pole, Side

CRS_NOTE = "net coordinates (metres), not WGS84: the network has no projection"
"""Value of the top-level ``crs_note`` of a GeoJSON written for a network without projection."""
DEFAULT_DIAMETER_M = 0.05
NET_DECIMALS = 4  # 0.1 mm
GEO_DECIMALS = 9  # about 0.1 mm
BOUNDS_MARGIN_M = 50.0
"""How far beyond the network's bounding box a pole may stand [m]."""
AGREEMENT_M = 1.0
"""Largest distance between a GeoJSON pole's geometry and its ``x_net``/``y_net`` [m]."""
SAME_POINT_M = 1e-3
"""A geometry and ``x_net``/``y_net`` this close are one point written twice [m]."""


def write_geojson(path: Path | str, poles: Sequence[Pole], net: Network) -> bool:
    """Write `poles` as a GeoJSON FeatureCollection of Points.

    Returns:
        True if the coordinates are WGS84 (lon, lat); False if the network has no projection and
        net coordinates were written instead (the file's ``crs_note`` says so).
    """
    xy = np.array([(p.x, p.y) for p in poles], dtype=np.float64).reshape(-1, 2)
    if net.projection is None:
        coordinates = xy
    else:
        lon, lat = net.projection.to_lonlat(xy[:, 0], xy[:, 1])
        coordinates = np.column_stack([lon, lat])
    decimals = NET_DECIMALS if net.projection is None else GEO_DECIMALS
    features = [
        {
            "type": "Feature",
            "id": pole.id,
            "geometry": {"type": "Point",
                         "coordinates": [round(float(c), decimals) for c in point]},
            "properties": {
                "id": pole.id, "edge": pole.edge, "side": pole.side, "offset_m": pole.offset_m,
                "x_net": round(pole.x, NET_DECIMALS), "y_net": round(pole.y, NET_DECIMALS),
                "diameter_m": pole.diameter_m,
            },
        }
        for pole, point in zip(poles, coordinates, strict=True)
    ]
    collection: dict[str, Any] = {"type": "FeatureCollection"}
    if net.projection is None:
        collection["crs_note"] = CRS_NOTE
    collection["features"] = features
    _write_atomically(Path(path), json.dumps(collection, indent=1, ensure_ascii=False) + "\n")
    return net.projection is not None


def read_geojson(path: Path | str, net: Network | None = None) -> list[Pole]:
    """Poles from a GeoJSON FeatureCollection of Points.

    With `net`, positions come from the geometry (module docstring: geo-reference): WGS84
    coordinates through `net`'s projection (so it must have one), or net coordinates if the
    file has our ``crs_note``; ``x_net``/``y_net``, where present, must agree with them, and
    the poles must lie on the network. Without `net`, positions are the ``x_net``/``y_net``
    properties, or the coordinates of a file with our ``crs_note``. Ids come from the ``id``
    property or the feature's ``id``, else ``P0001``... by feature order; they must be unique.
    """
    path = Path(path)
    document = _read_json(path)
    features = _feature_list(path, document)
    in_net = "crs_note" in document
    wheres = [f"features[{i}]" for i in range(len(features))]
    geometry = np.full((len(features), 2), np.nan)
    stated = np.full((len(features), 2), np.nan)
    records: list[dict[str, Any]] = []
    for i, (feature, where) in enumerate(zip(features, wheres, strict=True)):
        point, props = _point_and_properties(feature, path, where)
        records.append(_pole_properties(props, feature.get("id"), path, where))
        geometry[i] = point
        if "x_net" in props and "y_net" in props:
            stated[i] = [_number(props[k], k, path, where) for k in ("x_net", "y_net")]
    has_stated = np.isfinite(stated).all(axis=1)
    if in_net:
        xy = geometry
    elif net is not None:
        xy = _projected(geometry, net, path, wheres)
    else:
        missing = np.flatnonzero(~has_stated)
        if len(missing):
            raise PoleInputError(
                "positions are longitude/latitude: the network is needed to convert them",
                path, wheres[missing[0]],
            )
        xy = stated
    poles = _poles(records, xy, path, wheres)
    if net is not None:
        check_within_network(poles, net, source=path, fields=wheres)
    _check_agreement(xy, stated, has_stated, geometry, in_net, net, path, wheres)
    same = has_stated & (np.hypot(*(xy - stated).T) <= SAME_POINT_M)
    return [replace(pole, x=float(stated[i, 0]), y=float(stated[i, 1])) if same[i] else pole
            for i, pole in enumerate(poles)]


def _projected(lonlat: NDArray[np.float64], net: Network, path: Path,
               wheres: Sequence[str]) -> NDArray[np.float64]:
    """WGS84 (lon, lat) rows in net coordinates through `net`'s projection (m)."""
    for point, where in zip(lonlat, wheres, strict=True):
        _check_lonlat(point, path, where)
    projection = net.require_projection(f"place the WGS84 poles of {path}")
    xy = np.column_stack(projection.from_lonlat(lonlat[:, 0], lonlat[:, 1])).reshape(-1, 2)
    lost = np.flatnonzero(~np.isfinite(xy).all(axis=1))
    if len(lost):
        lon, lat = lonlat[lost[0]]
        raise PoleInputError(
            f"({lon}, {lat}) cannot be projected into {net.source.name} (its projection does "
            "not reach there): a layout made for another place?", path, wheres[lost[0]],
        )
    return xy


def _check_agreement(
    xy: NDArray[np.float64], stated: NDArray[np.float64], has_stated: NDArray[np.bool_],
    geometry: NDArray[np.float64], in_net: bool, net: Network | None, path: Path,
    wheres: Sequence[str],
) -> None:
    """PoleInputError for the first feature whose ``x_net``/``y_net`` lie more than
    `AGREEMENT_M` from its position from the geometry (when both are known)."""
    if not in_net and net is None:
        return
    gap = np.where(has_stated, np.hypot(*(xy - stated).T), 0.0)
    bad = np.flatnonzero(gap > AGREEMENT_M)
    if not len(bad):
        return
    i = bad[0]
    if in_net:
        origin = "the geometry's net coordinates"
    else:
        assert net is not None
        lon, lat = geometry[i]
        origin = f"the geometry ({lon}, {lat}) through the projection of {net.source.name}"
    raise PoleInputError(
        f"x_net/y_net ({stated[i, 0]:.2f}, {stated[i, 1]:.2f}) are {gap[i]:.1f} m from "
        f"{origin}, ({xy[i, 0]:.2f}, {xy[i, 1]:.2f}): expected at most {AGREEMENT_M:g} m "
        "(a layout made for another network?)", path, wheres[i],
    )


def write_csv(
    path: Path | str, poles: Sequence[Pole], *, net: Network | None = None, lonlat: bool = False
) -> None:
    """Write `poles` as CSV: ``id,x,y,diameter_m``, or ``id,lon,lat,diameter_m`` when `lonlat`
    (WGS84, then `net` with a projection is required)."""
    xy = np.array([(p.x, p.y) for p in poles], dtype=np.float64).reshape(-1, 2)
    columns, decimals = ("x", "y"), NET_DECIMALS
    if lonlat:
        if net is None:
            raise PoleInputError("writing longitude/latitude needs the network", path)
        lon, lat = net.require_projection("write longitude/latitude").to_lonlat(
            xy[:, 0], xy[:, 1])
        xy, columns, decimals = np.column_stack([lon, lat]), ("lon", "lat"), GEO_DECIMALS
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(["id", *columns, "diameter_m"])
    for pole, (a, b) in zip(poles, xy, strict=True):
        writer.writerow([pole.id, f"{a:.{decimals}f}", f"{b:.{decimals}f}", f"{pole.diameter_m:g}"])
    _write_atomically(Path(path), out.getvalue())


def read_csv(path: Path | str, net: Network | None = None) -> list[Pole]:
    """Poles from a CSV with columns ``id,x,y`` or ``id,lon,lat`` (needs `net`), optional
    ``diameter_m`` (default 0.05 m). Blank lines are skipped. With `net`, the poles must lie
    on the network (`check_within_network`)."""
    path = Path(path)
    rows, lines = _csv_rows(path)
    header = [name.strip() for name in rows[0]] if rows else []
    if "id" in header and {"x", "y"} <= set(header):
        columns = ("x", "y")
    elif "id" in header and {"lon", "lat"} <= set(header):
        columns = ("lon", "lat")
    else:
        raise PoleInputError(
            f"header {','.join(header)!r}: expected columns id,x,y or id,lon,lat", path, "line 1"
        )
    records: list[dict[str, Any]] = []
    xy = np.full((len(rows) - 1, 2), np.nan)
    wheres = [f"line {n}" for n in lines[1:]]
    for k, (row, where) in enumerate(zip(rows[1:], wheres, strict=True)):
        if len(row) != len(header):
            raise PoleInputError(f"expected {len(header)} fields, found {len(row)}", path, where)
        cells = dict(zip(header, (cell.strip() for cell in row), strict=True))
        if not cells["id"]:
            raise PoleInputError("empty id", path, where)
        xy[k] = [_number_text(cells[c], c, path, where) for c in columns]
        diameter = cells.get("diameter_m") or str(DEFAULT_DIAMETER_M)
        records.append({"id": cells["id"], "diameter_m": _number_text(
            diameter, "diameter_m", path, where)})
        if columns == ("lon", "lat"):
            _check_lonlat(xy[k], path, where)
    if columns == ("lon", "lat") and len(xy):
        if net is None:
            raise PoleInputError("columns lon,lat: the network is needed to convert them", path)
        xy = _projected(xy, net, path, wheres)
    poles = _poles(records, xy, path, wheres)
    if net is not None:
        check_within_network(poles, net, source=path, fields=wheres)
    return poles


def write_poi_file(path: Path | str, poles: Sequence[Pole], *, color: str = "255,128,0") -> None:
    """Write a SUMO additional file with one ``<poi type="reflective_pole">`` per pole (net
    coordinates, width and height = diameter), so that sumo-gui shows the layout."""
    root = ET.Element("additional")
    for pole in poles:
        ET.SubElement(root, "poi", {
            "id": pole.id, "x": f"{pole.x:.{NET_DECIMALS}f}", "y": f"{pole.y:.{NET_DECIMALS}f}",
            "color": color, "type": "reflective_pole", "layer": "10",
            "width": f"{pole.diameter_m:g}", "height": f"{pole.diameter_m:g}",
        })
    ET.indent(root, space="    ")
    text = '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode")
    _write_atomically(Path(path), text + "\n")


def read_poles(path: Path | str, net: Network | None = None) -> list[Pole]:
    """Poles from a .geojson/.json or .csv file; with `net`, checked to belong to the network
    (module docstring: geo-reference)."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix in (".geojson", ".json"):
        return read_geojson(path, net)
    if suffix == ".csv":
        return read_csv(path, net)
    raise PoleInputError(f"unknown pole file type {suffix!r}: expected .geojson or .csv", path)


def check_within_network(
    poles: Sequence[Pole], net: Network, *, margin_m: float = BOUNDS_MARGIN_M,
    source: Path | str | None = None, fields: Sequence[str] | None = None,
) -> None:
    """PoleInputError ("pole layout outside the network") unless every pole lies within the
    network's bounding box grown by `margin_m` metres; `fields` names where each pole comes
    from in `source` (``features[3]``, ``line 5``), for the message."""
    xmin, ymin, xmax, ymax = net.bounds
    for k, pole in enumerate(poles):
        dx = max(xmin - pole.x, pole.x - xmax, 0.0)
        dy = max(ymin - pole.y, pole.y - ymax, 0.0)
        if math.hypot(dx, dy) > margin_m:
            raise PoleInputError(
                f"pole layout outside the network: pole {pole.id!r} at "
                f"({pole.x:.1f}, {pole.y:.1f}) is {_distance_text(math.hypot(dx, dy))} from "
                f"the bounding box of {net.source.name} ({xmin:.0f}..{xmax:.0f}, "
                f"{ymin:.0f}..{ymax:.0f}); expected at most {margin_m:g} m",
                source, None if fields is None else fields[k],
            )


def _distance_text(metres: float) -> str:
    return f"{metres:.0f} m" if metres < 10_000 else f"{metres / 1000:.0f} km"


def _write_atomically(path: Path, text: str) -> None:
    """Write `text` to `path` through ``NAME.tmp`` and an atomic rename."""
    temporary = path.with_name(path.name + ".tmp")
    temporary.write_text(text, encoding="utf-8")
    os.replace(temporary, path)


def _read_text(path: Path) -> str:
    try:
        return path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise PoleInputError("file not found: expected a pole layout", path) from None
    except (OSError, UnicodeDecodeError) as error:
        raise PoleInputError(f"cannot read it ({error})", path) from error


def _read_json(path: Path) -> Any:
    try:
        return json.loads(_read_text(path))
    except json.JSONDecodeError as error:
        raise PoleInputError(
            f"not JSON ({error.msg}): expected a GeoJSON FeatureCollection", path,
            f"line {error.lineno}",
        ) from error


def _feature_list(path: Path, document: Any) -> list[dict[str, Any]]:
    if not isinstance(document, dict) or document.get("type") != "FeatureCollection":
        raise PoleInputError("expected a GeoJSON FeatureCollection of Point features", path)
    features = document.get("features")
    if not isinstance(features, list):
        raise PoleInputError("expected a list of features", path, "features")
    for i, feature in enumerate(features):
        if not isinstance(feature, dict) or feature.get("type") != "Feature":
            raise PoleInputError("expected a GeoJSON Feature", path, f"features[{i}]")
    return cast(list[dict[str, Any]], features)


def _point_and_properties(
    feature: dict[str, Any], path: Path, where: str
) -> tuple[list[float], dict[str, Any]]:
    geometry = feature.get("geometry")
    kind = geometry.get("type") if isinstance(geometry, dict) else None
    if kind != "Point":
        raise PoleInputError(f"geometry is {kind or 'missing'}: expected a Point", path, where)
    assert isinstance(geometry, dict)
    coordinates = geometry.get("coordinates")
    if not isinstance(coordinates, list) or len(coordinates) not in (2, 3):
        raise PoleInputError("expected coordinates [lon, lat] or [x, y]", path, where)
    point = [_number(c, "coordinates", path, where) for c in coordinates[:2]]
    props = feature.get("properties") or {}
    if not isinstance(props, dict):
        raise PoleInputError("expected properties to be an object", path, where)
    return point, props


def _pole_properties(
    props: dict[str, Any], feature_id: Any, path: Path, where: str
) -> dict[str, Any]:
    """The optional attributes of a pole from GeoJSON properties, checked."""
    pole_id = props.get("id", feature_id)
    record: dict[str, Any] = {"id": None if pole_id is None else str(pole_id)}
    edge, side = props.get("edge"), props.get("side")
    if edge is not None and not isinstance(edge, str):
        raise PoleInputError(f"edge {edge!r}: expected a string", path, where)
    if side not in (None, "right", "left"):
        raise PoleInputError(f"side {side!r}: expected 'right' or 'left'", path, where)
    record["edge"], record["side"] = edge, cast(Side | None, side)
    if props.get("offset_m") is not None:
        record["offset_m"] = _number(props["offset_m"], "offset_m", path, where)
    if props.get("diameter_m") is not None:
        record["diameter_m"] = _number(props["diameter_m"], "diameter_m", path, where)
    return record


def _poles(
    records: Sequence[dict[str, Any]], xy: NDArray[np.float64], path: Path, wheres: Sequence[str]
) -> list[Pole]:
    """Poles from checked records and positions; ids generated where missing, unique."""
    taken = {r["id"] for r in records if r.get("id")}
    generated = (f"P{n:04d}" for n in itertools.count(1))
    first_seen: dict[str, str] = {}
    poles = []
    for record, (x, y), where in zip(records, xy, wheres, strict=True):
        pole_id = record.get("id") or next(i for i in generated if i not in taken)
        if pole_id in first_seen:
            raise PoleInputError(
                f"duplicate id {pole_id!r} (first at {first_seen[pole_id]})", path, where
            )
        first_seen[pole_id] = where
        diameter = record.get("diameter_m", DEFAULT_DIAMETER_M)
        if diameter <= 0:
            raise PoleInputError(f"diameter_m {diameter!r}: expected > 0 m", path, where)
        poles.append(Pole(
            id=pole_id, x=float(x), y=float(y), edge=record.get("edge"),
            side=record.get("side"), offset_m=record.get("offset_m"), diameter_m=diameter,
        ))
    return poles


def _number(value: Any, name: str, path: Path, where: str) -> float:
    """`value` as a finite float (JSON numbers only; booleans refused)."""
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise PoleInputError(f"{name} {value!r}: expected a finite number", path, where)
    return float(value)


def _number_text(text: str, name: str, path: Path, where: str) -> float:
    """A CSV cell as a finite float."""
    try:
        value = float(text)
    except ValueError:
        raise PoleInputError(f"{name} {text!r}: expected a number", path, where) from None
    if not math.isfinite(value):
        raise PoleInputError(f"{name} {text!r}: expected a finite number", path, where)
    return value


def _check_lonlat(point: Sequence[float], path: Path, where: str) -> None:
    lon, lat = point
    if not (-180.0 <= lon <= 180.0 and -90.0 <= lat <= 90.0):
        raise PoleInputError(
            f"({lon}, {lat}) is not a longitude/latitude in degrees", path, where
        )


def _csv_rows(path: Path) -> tuple[list[list[str]], list[int]]:
    """Non-blank CSV rows and the line number where each starts."""
    reader = csv.reader(io.StringIO(_read_text(path), newline=""))
    rows, lines = [], []
    line = 1
    try:
        for row in reader:
            if any(cell.strip() for cell in row):
                rows.append(row)
                lines.append(line)
            line = reader.line_num + 1
    except csv.Error as error:
        raise PoleInputError(f"not CSV ({error})", path, f"line {reader.line_num}") from error
    return rows, lines
