"""Pole layouts: count and rhythm, streets across edges, two-way rule, clearances, jitter."""

import numpy as np
import pytest
import shapely

from poles_gis.errors import PoleInputError
from poles_gis.layout import find_streets, generate_layout
from poles_gis.network import Network, is_vehicle_lane, lane_polygons
from poles_gis.pole import Pole


def xy(poles: list[Pole]) -> np.ndarray:
    return np.array([(p.x, p.y) for p in poles]).reshape(-1, 2)


def assert_clear_of_roads(net: Network, poles: list[Pole], offset_m: float) -> None:
    """Every pole at least offset_m (-1 mm) from every vehicle lane area, outside junctions."""
    lanes = [lane for edge in net.sumo.getEdges(withInternal=True) for lane in edge.getLanes()
             if is_vehicle_lane(lane)]
    areas = lane_polygons(lanes)
    points = shapely.points(xy(poles))
    _, distance = shapely.STRtree(areas).query_nearest(points, return_distance=True)
    assert distance.min() >= offset_m - 1e-3
    for junction in net.junction_shapes.values():
        assert not shapely.intersects(junction, points).any()


def assert_min_spacing(poles: list[Pole], min_spacing_m: float) -> None:
    points = xy(poles)
    tree = shapely.STRtree(shapely.points(points))
    pairs = tree.query(shapely.points(points), predicate="dwithin", distance=min_spacing_m)
    near = pairs[:, pairs[0] != pairs[1]]
    assert near.size == 0 or np.hypot(*(points[near[0]] - points[near[1]]).T).min() >= (
        min_spacing_m)


def test_straight_road_count_and_spacing(straight: Network) -> None:
    """500 m two-way road, spacing 50: 11 poles on the first kerb (0..500 m), 10 staggered on
    the other (25..475 m); offset 1 m beyond the 3.2 m lanes (y = -+4.2)."""
    poles = generate_layout(straight, spacing_m=50.0)
    assert [s.edges for s in find_streets(straight)] == [("road",)]
    first = sorted((p for p in poles if p.edge == "road"), key=lambda p: p.x)
    second = sorted((p for p in poles if p.edge == "road_r"), key=lambda p: p.x)
    assert len(first) == 11 and len(second) == 10 and len(poles) == 21
    assert np.diff([p.x for p in first]) == pytest.approx(np.full(10, 50.0), abs=0.5)
    assert np.diff([p.x for p in second]) == pytest.approx(np.full(9, 50.0), abs=0.5)
    assert (first[0].x, first[-1].x, second[0].x) == pytest.approx((0, 500, 25), abs=0.5)
    assert {round(p.y, 3) for p in first} == {-4.2}
    assert {round(p.y, 3) for p in second} == {4.2}
    assert {p.side for p in poles} == {"right"}
    assert [p.id for p in poles] == [f"P{n:04d}" for n in range(1, 22)]


def test_one_direction_and_sides(straight: Network) -> None:
    """Only `road` (eastbound) used: sides selects its right kerb, its left kerb, or both."""
    right = generate_layout(straight, edges=["road"], sides="right")
    assert len(right) == 11 and {round(p.y, 3) for p in right} == {-4.2}
    left = generate_layout(straight, edges=["road"], sides="left")
    assert len(left) == 10 and {round(p.y, 3) for p in left} == {4.2}
    assert {p.edge for p in left} == {"road_r"}
    both = generate_layout(straight, edges=["road"], sides="both")
    assert len(both) == 21
    assert len(generate_layout(straight, edges=["road_r"], sides="right")) == 11
    # used both ways: every side choice plants each kerb once
    for sides in ("left", "both"):
        assert sorted(map(tuple, xy(generate_layout(straight, sides=sides)).round(3))) == (
            sorted(map(tuple, xy(generate_layout(straight, sides="right")).round(3))))


def test_spacing_and_offset_parameters(straight: Network) -> None:
    poles = generate_layout(straight, spacing_m=20.0, offset_m=2.5, edges=["road"],
                            diameter_m=0.1)
    assert len(poles) == 26
    assert {round(p.y, 3) for p in poles} == {-(1.6 + 1.6 + 2.5)}
    assert {p.offset_m for p in poles} == {2.5} and {p.diameter_m for p in poles} == {0.1}


def test_street_keeps_its_rhythm_across_edges(tee: Network) -> None:
    """a1 (0-170 m), a2, a3 chained through a plain node and straight on through a T junction."""
    streets = {s.edges: s.reverse_edges for s in find_streets(tee)}
    assert streets[("a1", "a2", "a3")] == ("a1_r", "a2_r", "a3_r")
    assert streets[("side",)] == ("side_r",)
    poles = generate_layout(tee, spacing_m=50.0)
    first = sorted(p.x for p in poles if p.edge in ("a1", "a2", "a3"))
    assert first == pytest.approx([0, 50, 100, 150, 200, 250, 350, 400, 450, 500], abs=0.05)
    second = sorted(p.x for p in poles if p.edge in ("a1_r", "a2_r", "a3_r"))
    assert second == pytest.approx([25 + 50 * k for k in range(10)], abs=0.05)
    assert_clear_of_roads(tee, poles, 1.0)


@pytest.mark.parametrize(("offset_m", "jitter_m"), [(1.0, 0.0), (2.0, 0.5)])
def test_old_town_poles_clear_of_roads_and_junctions(
    old_town: Network, offset_m: float, jitter_m: float
) -> None:
    poles = generate_layout(old_town, offset_m=offset_m, jitter_m=jitter_m, seed=7)
    assert len(poles) > 250
    assert_clear_of_roads(old_town, poles, offset_m)
    assert_min_spacing(poles, 25.0)
    assert all(p.offset_m is not None and p.offset_m >= offset_m for p in poles)


def test_osm_town_layout(osm_town: Network) -> None:
    poles = generate_layout(osm_town)
    assert len(poles) > 2000
    assert_clear_of_roads(osm_town, poles, 1.0)
    assert_min_spacing(poles, 25.0)
    edges = {p.edge for p in poles}
    assert all(any(ln.allows("custom1") for ln in osm_town.edge(e).getLanes()) for e in edges)
    assert len({p.id for p in poles}) == len(poles)


def test_other_vehicle_class_and_subset(osm_town: Network) -> None:
    rail = generate_layout(osm_town, vclass="rail", spacing_m=100.0)
    assert len(rail) > 20
    assert {osm_town.edge(p.edge).getType() for p in rail} == {"railway.rail"}
    longest = max(find_streets(osm_town), key=lambda street: len(street.edges))
    assert len(longest.edges) >= 5
    subset = generate_layout(osm_town, edges=longest.edges)
    assert len(subset) > 5
    assert {p.edge for p in subset} <= set(longest.edges)


def test_deterministic_jitter(old_town: Network) -> None:
    nominal = generate_layout(old_town, seed=1)
    assert generate_layout(old_town, seed=2) == nominal  # no jitter: the seed does not matter
    a = generate_layout(old_town, seed=5, jitter_m=0.3)
    assert generate_layout(old_town, seed=5, jitter_m=0.3) == a
    b = generate_layout(old_town, seed=6, jitter_m=0.3)
    assert xy(a).shape != xy(b).shape or not np.allclose(xy(a), xy(b))
    extra = np.array([p.offset_m for p in a]) - 1.0
    assert extra.min() >= 0.0 and 0.15 < extra.mean() < 0.35  # half-normal, mean 0.8 sigma


def test_min_spacing(old_town: Network) -> None:
    dense = generate_layout(old_town, spacing_m=10.0, min_spacing_m=8.0)
    assert_min_spacing(dense, 8.0)
    loose = generate_layout(old_town, spacing_m=10.0, min_spacing_m=0.0)
    assert len(loose) > len(dense)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"spacing_m": 0.0}, "spacing_m"),
        ({"spacing_m": -5.0}, "spacing_m"),
        ({"spacing_m": float("nan")}, "spacing_m"),
        ({"offset_m": 0.0}, "offset_m"),
        ({"jitter_m": -1.0}, "jitter_m"),
        ({"min_spacing_m": -1.0}, "min_spacing_m"),
        ({"diameter_m": 0.0}, "diameter_m"),
        ({"sides": "middle"}, "sides"),
        ({"vclass": "hovercraft"}, "vclass"),
        ({"edges": ["no_such_edge"]}, "edges"),
        ({"edges": ["road_r"], "vclass": "rail"}, "edges"),
    ],
)
def test_bad_parameters(straight: Network, kwargs: dict[str, object], field: str) -> None:
    with pytest.raises(PoleInputError) as excinfo:
        generate_layout(straight, **kwargs)  # type: ignore[arg-type]
    assert excinfo.value.field == field
    assert "\n" not in str(excinfo.value) and field in str(excinfo.value)
