"""Degenerate lane geometry, as netconvert writes it on real OpenStreetMap data, through the
layout, the coverage and the junction shapes: repeated shape points, zero-length lanes,
self-touching outlines and a kerb that vanishes at a tight corner change nothing, and never
reach GEOS as a NaN."""

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from poles_gis.coverage import coverage
from poles_gis.errors import PoleInputError
from poles_gis.layout import generate_layout
from poles_gis.network import Network, clean_shape, is_vehicle_lane, read_network
from poles_gis.pole import Pole
from tests.poles_gis.conftest import OLD_TOWN, ROOT
from tests.poles_gis.test_layout import assert_clear_of_roads

HELSINKI = ROOT / "networks" / "helsinki" / "helsinki.net.xml"
ZERO_LENGTH_AT = ("Abbaye", "Chasles", "Guillaume", "Marceau_c", "Epars")
"""Junctions of old_town that get an extra internal lane of zero length."""
SPIKED = "Abbaye"
"""The junction whose outline gets a spike (out to a point and back: it touches itself)."""
CORNER = [(0.0, 0.0), (-1.44, -0.03), (-1.47, 1.57)]
"""A short lane with a right-angle bend, as on Helsinki's edge -141473613#2: offset by half
its width and 1 m, its right kerb vanishes [m, relative to where it is put]."""


def _repeated(shape: str) -> str:
    """Each point of a SUMO shape attribute written twice."""
    return " ".join(point for point in shape.split() for _ in range(2))


def _shape(points: list[tuple[float, float]]) -> str:
    return " ".join(f"{x:.2f},{y:.2f}" for x, y in points)


def _junction(parent: ET.Element, junction_id: str, x: float, y: float) -> None:
    ET.SubElement(parent, "junction", {"id": junction_id, "type": "dead_end", "x": f"{x:.2f}",
                                       "y": f"{y:.2f}", "incLanes": "", "intLanes": "",
                                       "shape": ""})


def _edge(parent: ET.Element, index: int, edge_id: str, ends: tuple[str, str],
          points: list[tuple[float, float]]) -> None:
    edge = ET.Element("edge", {"id": edge_id, "from": ends[0], "to": ends[1],
                               "priority": "1"})
    ET.SubElement(edge, "lane", {"id": f"{edge_id}_0", "index": "0", "speed": "8.33",
                                 "length": "3.00", "width": "3.50", "shape": _shape(points)})
    parent.insert(index, edge)


def degrade(source: Path, target: Path) -> None:
    """A copy of a network with the degenerate geometry of real OSM imports added."""
    tree = ET.parse(source)
    root = tree.getroot()
    for lane in root.iter("lane"):
        lane.set("shape", _repeated(lane.get("shape", "")))
    junctions = {j.get("id"): j for j in root.iter("junction")}
    for junction in junctions.values():
        if junction.get("shape"):
            junction.set("shape", _repeated(junction.get("shape", "")))
    first_junction = list(root).index(next(iter(junctions.values())))
    for k, junction_id in enumerate(ZERO_LENGTH_AT):
        x, y = (float(junctions[junction_id].get(k, "")) for k in ("x", "y"))
        internal = ET.Element("edge", {"id": f":{junction_id}_99", "function": "internal"})
        ET.SubElement(internal, "lane", {"id": f":{junction_id}_99_0", "index": "0",
                                         "speed": "5.00", "length": "0.10",
                                         "shape": _shape([(x, y), (x, y)])})
        root.insert(first_junction + k, internal)
    spiked = junctions[SPIKED]
    outline = spiked.get("shape", "").split()
    tip = "{:.2f},{:.2f}".format(*np.array(outline[0].split(","), dtype=float) + 40.0)
    spiked.set("shape", " ".join([outline[0], tip, *outline]))
    xmax = max(float(j.get("x", "0")) for j in junctions.values())
    far = xmax + 400.0  # away from every road of the network
    _junction(root, "stub_a", far, 500.0)
    _junction(root, "stub_b", far, 500.0)
    _edge(root, first_junction, "zero_length", ("stub_a", "stub_b"), [(far, 500.0)] * 2)
    _junction(root, "corner_a", far, 600.0)
    _junction(root, "corner_b", far + CORNER[-1][0], 600.0 + CORNER[-1][1])
    _edge(root, first_junction, "tight_corner", ("corner_a", "corner_b"),
          [(far + x, 600.0 + y) for x, y in CORNER])
    tree.write(target, encoding="utf-8", xml_declaration=True)


@pytest.fixture(scope="module")
def degraded(tmp_path_factory: pytest.TempPathFactory) -> Network:
    path = tmp_path_factory.mktemp("degenerate") / "old_town.net.xml"
    degrade(OLD_TOWN, path)
    return read_network(path)


@pytest.fixture(scope="module")
def clean_poles(old_town: Network) -> list[Pole]:
    return generate_layout(old_town)


def test_the_copy_holds_the_degenerate_geometry(degraded: Network) -> None:
    lane = degraded.lane(f":{ZERO_LENGTH_AT[0]}_99_0")
    assert len(set(lane.getShape())) == 1
    assert len(degraded.lane("zero_length_0").getShape()) == 2
    assert len(degraded.lane("tight_corner_0").getShape()) == len(CORNER)
    street = degraded.lane("bd_de_la_Resistance_1")
    shape = street.getShape()
    assert shape[0] == shape[1]


def test_the_layout_is_that_of_the_clean_network(degraded: Network,
                                                 clean_poles: list[Pole]) -> None:
    poles = generate_layout(degraded)
    assert len(poles) == len(clean_poles) == 322
    assert [p.id for p in poles] == [p.id for p in clean_poles]
    assert [p.edge for p in poles] == [p.edge for p in clean_poles]
    gap = np.hypot([p.x - q.x for p, q in zip(poles, clean_poles, strict=True)],
                   [p.y - q.y for p, q in zip(poles, clean_poles, strict=True)])
    assert gap.max() < 1e-9
    assert_clear_of_roads(degraded, poles, 1.0)
    assert not any(p.edge in ("zero_length", "tight_corner") for p in poles)


def test_both_kerbs_of_the_tight_corner(degraded: Network) -> None:
    """Poles every 2 m along the 3.04 m lane: its right kerb vanishes (no pole at 0 and 2 m),
    its left one is there (poles at 1 and 3 m); the zero-length lane has no room for any."""
    poles = generate_layout(degraded, spacing_m=2.0, sides="both",
                            edges=["tight_corner", "zero_length"])
    assert [(p.edge, p.side) for p in poles] == [("tight_corner", "left")] * 2
    assert all(math.isfinite(p.x) and math.isfinite(p.y) for p in poles)


def test_coverage_is_that_of_the_clean_network(degraded: Network, old_town: Network,
                                               clean_poles: list[Pole]) -> None:
    clean = coverage(old_town, clean_poles)
    same_lanes = coverage(degraded, clean_poles, lanes=[c.lane_id for c in clean.lanes])
    assert same_lanes.total_length_m == pytest.approx(clean.total_length_m, abs=1e-9)
    assert same_lanes.covered_fraction == pytest.approx(clean.covered_fraction, abs=1e-12)
    assert same_lanes.longest_gap_m == pytest.approx(clean.longest_gap_m, abs=1e-9)
    assert {c.lane_id: c.covered for c in same_lanes.lanes} == {
        c.lane_id: c.covered for c in clean.lanes}
    every = coverage(degraded, clean_poles)
    by_id = {c.lane_id: c for c in every.lanes}
    assert by_id["zero_length_0"].length_m == 0.0
    corner = float(np.hypot(*np.diff(np.array(CORNER), axis=0).T).sum())
    assert by_id["tight_corner_0"].length_m == pytest.approx(corner, abs=1e-3)
    assert every.total_length_m == pytest.approx(clean.total_length_m + corner, abs=1e-3)


def test_junction_and_lane_areas(degraded: Network, old_town: Network) -> None:
    """The spike of a self-touching outline adds no area; a zero-length lane's area is the
    disc of half its width."""
    assert degraded.junction_shapes[SPIKED].area == pytest.approx(
        old_town.junction_shapes[SPIKED].area, rel=1e-9)
    assert degraded.junction_shapes[SPIKED].geom_type == "Polygon"
    lanes = [lane for edge in degraded.sumo.getEdges(withInternal=True)
             for lane in edge.getLanes() if is_vehicle_lane(lane)]
    index = next(i for i, lane in enumerate(lanes) if lane.getID() == ":Abbaye_99_0")
    radius = lanes[index].getWidth() / 2
    assert degraded.vehicle_lane_areas[index].area == pytest.approx(math.pi * radius**2,
                                                                    rel=0.02)


def test_the_real_lane_that_crashed_the_layout() -> None:
    """Helsinki's edge -141473613#2: a 3 m lane bent at a right angle, whose right kerb
    vanishes; the layout used to hand GEOS a NaN pole for it."""
    net = read_network(HELSINKI)
    lane = net.lane("-141473613#2_0")
    assert len(lane.getShape()) == 3 and lane.getLength() < 3.5
    poles = generate_layout(net)
    assert len(poles) == 123
    assert all(math.isfinite(p.x) and math.isfinite(p.y) for p in poles)
    assert_clear_of_roads(net, poles, 1.0)
    report = coverage(net, poles)
    assert 0.0 < report.covered_fraction < 1.0


@pytest.mark.parametrize(
    ("points", "expected"),
    [
        ([(0, 0), (0, 0), (3, 4), (3, 4.0005), (6, 8)], [(0, 0), (3, 4), (6, 8)]),
        ([(1, 2), (1, 2)], [(1, 2), (1, 2)]),
        ([(1, 2)], [(1, 2), (1, 2)]),
        ([(1, 2, 7), (4, 6, 9)], [(1, 2), (4, 6)]),
    ],
)
def test_clean_shape(points: list[tuple[float, ...]], expected: list[tuple[float, float]]
                     ) -> None:
    assert clean_shape(points).tolist() == [list(p) for p in expected]


@pytest.mark.parametrize(("points", "message"),
                         [([], "no point"), ([(0, 0), (math.nan, 1)], "not a finite number")])
def test_clean_shape_refuses(points: list[tuple[float, float]], message: str) -> None:
    with pytest.raises(PoleInputError) as excinfo:
        clean_shape(points, field="lane x_0 shape", source="a.net.xml")
    assert str(excinfo.value) == f"a.net.xml: lane x_0 shape: {excinfo.value.message}"
    assert message in str(excinfo.value)


def test_a_network_with_a_nan_coordinate_is_refused(tmp_path: Path) -> None:
    text = OLD_TOWN.read_text(encoding="utf-8")
    start = text.index('shape="', text.index('<lane id="bd_de_la_Resistance_1"')) + 7
    path = tmp_path / "nan.net.xml"
    path.write_text(text[:start] + "nan," + text[start:], encoding="utf-8")
    with pytest.raises(PoleInputError) as excinfo:
        read_network(path)
    assert str(excinfo.value).startswith(f"{path}: lane bd_de_la_Resistance_1 shape: ")
