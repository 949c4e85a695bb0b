"""Reading networks, lanes by use, junction shapes and the geo projection."""

import ast
import sys
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
import shapely

from poles_gis.errors import PoleInputError
from poles_gis.network import FOOT_CLASSES, Network, check_vclass, read_network
from tests.poles_gis.conftest import ROOT


def one_line_error(excinfo: pytest.ExceptionInfo[PoleInputError], *parts: str) -> str:
    text = str(excinfo.value)
    assert "\n" not in text
    for part in parts:
        assert part in text
    return text


def test_missing_network_is_an_input_error(tmp_path: Path) -> None:
    with pytest.raises(PoleInputError) as excinfo:
        read_network(tmp_path / "nowhere.net.xml")
    one_line_error(excinfo, "nowhere.net.xml", "file not found")


@pytest.mark.parametrize(
    "text", ["hello, not xml", '<routes><vehicle id="a" depart="0"/></routes>', "<net><edge"]
)
def test_not_a_network_is_an_input_error(tmp_path: Path, text: str) -> None:
    path = tmp_path / "bad.net.xml"
    path.write_text(text)
    with pytest.raises(PoleInputError) as excinfo:
        read_network(path)
    one_line_error(excinfo, "bad.net.xml", "not a SUMO network")


def test_vehicle_classes() -> None:
    assert check_vclass("custom1") == "custom1"
    assert check_vclass("passenger") == "passenger"
    with pytest.raises(PoleInputError) as excinfo:
        check_vclass("hovercraft")
    one_line_error(excinfo, "hovercraft", "vclass")


def test_drivable_lanes_exclude_sidewalks_and_internal_lanes(osm_town: Network) -> None:
    lanes = osm_town.drivable_lanes("custom1")
    assert len(lanes) > 3000
    assert all(lane.allows("custom1") for lane in lanes)
    assert not any(lane.getEdge().isSpecial() for lane in lanes)
    assert not any(set(lane.getPermissions()) <= FOOT_CLASSES for lane in lanes)
    assert {lane.getEdge().getType() for lane in lanes}.isdisjoint(
        {"highway.footway", "highway.cycleway", "highway.service", "railway.rail"})
    rail = osm_town.drivable_lanes("rail")
    assert rail and {lane.getEdge().getType() for lane in rail} == {"railway.rail"}


def test_osm_town_is_a_realistic_test_network(osm_town: Network) -> None:
    """The data promised by make_osm_town.py: thousands of edges of all kinds."""
    functions = Counter(edge.getFunction() for edge in osm_town.sumo.getEdges())
    normal = osm_town.normal_edges()
    assert len(normal) >= 2000
    assert functions["internal"] > 1000
    assert functions["crossing"] > 100
    assert functions["walkingarea"] > 100
    types = Counter(edge.getType() for edge in normal)
    for kind in ("primary", "secondary", "residential", "service", "footway", "pedestrian",
                 "cycleway", "busway"):
        assert types[f"highway.{kind}"] > 0, kind
    assert types["railway.rail"] > 0
    without_custom1 = [e for e in normal if not any(ln.allows("custom1") for ln in e.getLanes())]
    assert len(without_custom1) > 300
    sidewalks = [ln for e in normal for ln in e.getLanes() if set(ln.getPermissions()) == {
        "pedestrian"} and len(e.getLanes()) > 1]
    assert len(sidewalks) > 1000
    bus_only = [ln for e in normal for ln in e.getLanes()
                if "bus" in ln.getPermissions() and not ln.allows("passenger")]
    assert len(bus_only) > 10
    assert len(osm_town.sumo.getRoundabouts()) >= 2
    assert osm_town.projection is not None


def test_osm_generator_uses_only_the_standard_library() -> None:
    tree = ast.parse((ROOT / "tests/poles_gis/data/make_osm_town.py").read_text())
    modules = {alias.name.split(".")[0] for node in ast.walk(tree)
               if isinstance(node, ast.Import) for alias in node.names}
    modules |= {node.module.split(".")[0] for node in ast.walk(tree)
                if isinstance(node, ast.ImportFrom) and node.module}
    assert modules <= set(sys.stdlib_module_names) | {"__future__"}


def test_junction_shapes_are_polygons_with_area(old_town: Network) -> None:
    shapes = old_town.junction_shapes
    assert len(shapes) > 40
    assert all(shape.area > 1.0 for shape in shapes.values())
    node = old_town.sumo.getNode("Resistance")
    x, y = node.getCoord()
    assert shapes["Resistance"].buffer(1.0).contains(shapely.Point(x, y))


def test_projection_round_trip_and_agreement_with_sumolib(old_town: Network) -> None:
    rng = np.random.default_rng(3)
    xmin, ymin, xmax, ymax = old_town.bounds
    x = rng.uniform(xmin, xmax, 200)
    y = rng.uniform(ymin, ymax, 200)
    lon, lat = old_town.to_lonlat(x, y)
    back_x, back_y = old_town.from_lonlat(lon, lat)
    assert np.hypot(back_x - x, back_y - y).max() < 0.01
    sumo = np.array([old_town.sumo.convertXY2LonLat(a, b) for a, b in zip(x, y, strict=True)])
    sumo_lon, sumo_lat = sumo[:, 0], sumo[:, 1]
    # compare in metres: map sumolib's lon/lat back with our inverse
    sx, sy = old_town.from_lonlat(sumo_lon, sumo_lat)
    assert np.hypot(sx - x, sy - y).max() < 0.01
    assert np.abs(sumo_lon - lon).max() < 1e-7  # about 1 cm
    single = old_town.to_lonlat(500.0, 500.0)
    assert isinstance(single[0], float)
    assert single == pytest.approx(old_town.sumo.convertXY2LonLat(500.0, 500.0), abs=1e-7)
    assert 1.4 < single[0] < 1.6 and 48.4 < single[1] < 48.5


def test_network_without_projection(plain_straight: Network) -> None:
    assert plain_straight.projection is None
    with pytest.raises(PoleInputError) as excinfo:
        plain_straight.to_lonlat(0.0, 0.0)
    one_line_error(excinfo, "straight.net.xml", "no geo projection")


def test_unknown_edge_and_lane(old_town: Network) -> None:
    with pytest.raises(PoleInputError):
        old_town.edge("no_such_edge")
    with pytest.raises(PoleInputError):
        old_town.lane("no_such_lane_0")
    assert old_town.lane("bd_Chasles_1_1").getWidth() == pytest.approx(3.25)
