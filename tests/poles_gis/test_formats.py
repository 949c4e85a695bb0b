"""GeoJSON, CSV and POI files: round trips, foreign files, and one-line errors."""

import json
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from poles_gis.errors import PoleInputError
from poles_gis.formats import (
    CRS_NOTE,
    check_within_network,
    read_csv,
    read_geojson,
    read_poles,
    write_csv,
    write_geojson,
    write_poi_file,
)
from poles_gis.layout import generate_layout
from poles_gis.network import Network
from poles_gis.pole import Pole


@pytest.fixture(scope="module")
def poles(old_town: Network) -> list[Pole]:
    return generate_layout(old_town)


def xy(poles: list[Pole]) -> np.ndarray:
    return np.array([(p.x, p.y) for p in poles]).reshape(-1, 2)


def error_of(call: object, *args: object) -> PoleInputError:
    with pytest.raises(PoleInputError) as excinfo:
        call(*args)  # type: ignore[operator]
    assert "\n" not in str(excinfo.value)
    return excinfo.value


def test_geojson_round_trip(tmp_path: Path, old_town: Network, poles: list[Pole]) -> None:
    path = tmp_path / "poles.geojson"
    assert write_geojson(path, poles, old_town) is True
    assert not list(tmp_path.glob("*.tmp"))
    document = json.loads(path.read_text())
    assert document["type"] == "FeatureCollection" and "crs_note" not in document
    first = document["features"][0]
    assert first["geometry"]["type"] == "Point"
    assert set(first["properties"]) == {"id", "edge", "side", "offset_m", "x_net", "y_net",
                                        "diameter_m"}
    lon, lat = first["geometry"]["coordinates"]
    assert (lon, lat) == pytest.approx(old_town.sumo.convertXY2LonLat(poles[0].x, poles[0].y),
                                       abs=1e-7)
    back = read_geojson(path)  # x_net/y_net: no network needed
    assert [p.id for p in back] == [p.id for p in poles]
    assert np.abs(xy(back) - xy(poles)).max() < 1e-3
    assert [(p.edge, p.side, p.offset_m, p.diameter_m) for p in back] == [
        (p.edge, p.side, p.offset_m, p.diameter_m) for p in poles]


def test_geojson_without_projection(tmp_path: Path, plain_straight: Network) -> None:
    poles = generate_layout(plain_straight)
    path = tmp_path / "poles.geojson"
    assert write_geojson(path, poles, plain_straight) is False
    document = json.loads(path.read_text())
    assert document["crs_note"] == CRS_NOTE
    assert document["features"][0]["geometry"]["coordinates"] == pytest.approx(
        [poles[0].x, poles[0].y], abs=1e-3)
    for feature in document["features"]:  # coordinates alone suffice, thanks to crs_note
        del feature["properties"]["x_net"], feature["properties"]["y_net"]
    path.write_text(json.dumps(document))
    assert np.abs(xy(read_geojson(path)) - xy(poles)).max() < 1e-3


def surveyed(tmp_path: Path, net: Network, poles: list[Pole], ids: bool = True) -> Path:
    """A GeoJSON from elsewhere: only lon/lat (and maybe an id)."""
    features = []
    for pole in poles:
        lon, lat = net.to_lonlat(pole.x, pole.y)
        feature: dict[str, object] = {"type": "Feature", "geometry": {
            "type": "Point", "coordinates": [lon, lat]}, "properties": {"note": "survey"}}
        if ids:
            feature["id"] = pole.id
        features.append(feature)
    path = tmp_path / "survey.geojson"
    path.write_text(json.dumps({"type": "FeatureCollection", "features": features}))
    return path


def test_surveyed_geojson_in_wgs84(
    tmp_path: Path, old_town: Network, plain_straight: Network, poles: list[Pole]
) -> None:
    path = surveyed(tmp_path, old_town, poles[:30])
    back = read_geojson(path, old_town)
    assert [p.id for p in back] == [p.id for p in poles[:30]]
    assert np.hypot(*(xy(back) - xy(poles[:30])).T).max() < 0.01
    assert back[0].edge is None and back[0].diameter_m == 0.05
    assert "network is needed" in str(error_of(read_geojson, path))
    assert "no geo projection" in str(error_of(read_geojson, path, plain_straight))
    anonymous = read_geojson(surveyed(tmp_path, old_town, poles[:3], ids=False), old_town)
    assert [p.id for p in anonymous] == ["P0001", "P0002", "P0003"]


@pytest.mark.parametrize(
    ("document", "expected"),
    [
        ({"type": "FeatureCollection", "features": [
            {"type": "Feature", "geometry": {"type": "Point", "coordinates": [1.0, 2.0]}},
            {"type": "Feature", "geometry": {"type": "LineString",
                                             "coordinates": [[1, 2], [3, 4]]}}]},
         "features[1]: geometry is LineString: expected a Point"),
        ({"type": "Feature", "geometry": None}, "expected a GeoJSON FeatureCollection"),
        ({"type": "FeatureCollection", "features": [
            {"type": "Feature", "geometry": {"type": "Point", "coordinates": ["a", 2.0]}}]},
         "features[0]: coordinates 'a': expected a finite number"),
        ({"type": "FeatureCollection", "crs_note": "x", "features": [
            {"type": "Feature", "geometry": {"type": "Point", "coordinates": [1e400, 2.0]}}]},
         "features[0]: coordinates inf: expected a finite number"),
        ({"type": "FeatureCollection", "crs_note": "x", "features": [
            {"type": "Feature", "id": "a", "geometry": {"type": "Point", "coordinates": [1, 2]}},
            {"type": "Feature", "id": "a", "geometry": {"type": "Point", "coordinates": [3, 4]}},
        ]}, "features[1]: duplicate id 'a' (first at features[0])"),
    ],
)
def test_bad_geojson(tmp_path: Path, document: object, expected: str) -> None:
    path = tmp_path / "bad.geojson"
    path.write_text(json.dumps(document))
    message = str(error_of(read_geojson, path))
    assert message.startswith(str(path)) and expected in message


def test_not_json(tmp_path: Path) -> None:
    path = tmp_path / "bad.geojson"
    path.write_text("{ not json")
    assert "not JSON" in str(error_of(read_geojson, path))
    assert "file not found" in str(error_of(read_geojson, tmp_path / "missing.geojson"))


def test_csv_round_trips(tmp_path: Path, old_town: Network, poles: list[Pole]) -> None:
    net_csv, geo_csv = tmp_path / "xy.csv", tmp_path / "lonlat.csv"
    write_csv(net_csv, poles)
    write_csv(geo_csv, poles, net=old_town, lonlat=True)
    assert net_csv.read_text().splitlines()[0] == "id,x,y,diameter_m"
    assert geo_csv.read_text().splitlines()[0] == "id,lon,lat,diameter_m"
    from_xy = read_csv(net_csv)
    from_geo = read_csv(geo_csv, old_town)
    assert [p.id for p in from_xy] == [p.id for p in from_geo] == [p.id for p in poles]
    assert np.abs(xy(from_xy) - xy(poles)).max() < 1e-3
    assert np.hypot(*(xy(from_geo) - xy(poles)).T).max() < 0.01
    assert "network is needed" in str(error_of(read_csv, geo_csv))


def test_csv_optional_and_extra_columns(tmp_path: Path) -> None:
    path = tmp_path / "poles.csv"
    path.write_text("note,id,x,y,diameter_m\nold,a,1.5,2.5,0.08\n\nnew,b,3,4,\n")
    poles = read_csv(path)
    assert [(p.id, p.x, p.y, p.diameter_m) for p in poles] == [
        ("a", 1.5, 2.5, 0.08), ("b", 3.0, 4.0, 0.05)]


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("id,x,y\na,1,2\nb,1,zz\n", "line 3: y 'zz': expected a number"),
        ("id,x,y\na,1,2\nb,nan,2\n", "line 3: x 'nan': expected a finite number"),
        ("id,x,y\na,1\n", "line 2: expected 3 fields, found 2"),
        ("id,east,north\na,1,2\n", "line 1: header 'id,east,north': expected columns"),
        ("id,x,y\na,1,2\na,3,4\n", "line 3: duplicate id 'a' (first at line 2)"),
        ("id,x,y\n,1,2\n", "line 2: empty id"),
        ("id,x,y,diameter_m\na,1,2,-1\n", "line 2: diameter_m -1.0: expected > 0 m"),
        ("id,lon,lat\na,500,2\n", "line 2: (500.0, 2.0) is not a longitude/latitude"),
    ],
)
def test_bad_csv(tmp_path: Path, text: str, expected: str) -> None:
    path = tmp_path / "bad.csv"
    path.write_text(text)
    message = str(error_of(read_csv, path))
    assert message.startswith(str(path)) and expected in message


def test_poi_file(tmp_path: Path, poles: list[Pole]) -> None:
    path = tmp_path / "poles.add.xml"
    write_poi_file(path, poles)
    root = ET.parse(path).getroot()
    assert root.tag == "additional"
    pois = root.findall("poi")
    assert len(pois) == len(poles)
    assert {poi.get("type") for poi in pois} == {"reflective_pole"}
    assert {poi.get("width") for poi in pois} == {"0.05"} == {poi.get("height") for poi in pois}
    assert [poi.get("id") for poi in pois] == [p.id for p in poles]
    assert float(pois[3].get("x", "nan")) == pytest.approx(poles[3].x, abs=1e-3)
    assert all(poi.get("color") for poi in pois)


def test_atomic_write_replaces(tmp_path: Path, old_town: Network, poles: list[Pole]) -> None:
    path = tmp_path / "poles.geojson"
    path.write_text("old content")
    write_geojson(path, poles[:2], old_town)
    assert len(json.loads(path.read_text())["features"]) == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["poles.geojson"]


def test_layout_outside_the_network(tmp_path: Path, old_town: Network) -> None:
    xmin, ymin, xmax, _ = old_town.bounds
    check_within_network([Pole("near", xmax + 30.0, ymin)], old_town)
    far = [Pole("a", xmin, ymin), Pole("far", xmax + 1000.0, ymin)]
    message = str(error_of(check_within_network, far, old_town))
    assert "pole layout outside the network" in message and "'far'" in message
    path = tmp_path / "far.csv"
    write_csv(path, far)
    assert str(error_of(read_poles, path, old_town)).startswith(str(path))
    assert len(read_poles(path)) == 2  # without the network there is nothing to check against


def test_unknown_file_type(tmp_path: Path) -> None:
    path = tmp_path / "poles.kml"
    path.write_text("<kml/>")
    assert "expected .geojson or .csv" in str(error_of(read_poles, path))
