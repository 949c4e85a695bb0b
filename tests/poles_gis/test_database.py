"""PoleDatabase queries equal brute force; construction and loading."""

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from poles_gis.database import PoleDatabase
from poles_gis.errors import PoleInputError
from poles_gis.formats import read_poles, write_csv, write_geojson
from poles_gis.layout import generate_layout
from poles_gis.network import Network
from poles_gis.pole import Pole

coordinate = st.floats(-200.0, 200.0, allow_nan=False)
points = st.lists(st.tuples(coordinate, coordinate), min_size=0, max_size=60)


def brute_within(xy: np.ndarray, x: float, y: float, r: float) -> list[int]:
    d = np.hypot(xy[:, 0] - x, xy[:, 1] - y)
    return [int(i) for i in np.lexsort((np.arange(len(xy)), d)) if d[i] <= r]


def brute_nearest(xy: np.ndarray, x: float, y: float, k: int) -> list[int]:
    d = np.hypot(xy[:, 0] - x, xy[:, 1] - y)
    return [int(i) for i in np.lexsort((np.arange(len(xy)), d))[:k]]


def database(pts: list[tuple[float, float]]) -> PoleDatabase:
    return PoleDatabase([f"P{i}" for i in range(len(pts))], np.array(pts).reshape(-1, 2))


@settings(max_examples=150, deadline=None)
@given(points, coordinate, coordinate, st.floats(0.0, 150.0))
def test_within_equals_brute_force(
    pts: list[tuple[float, float]], x: float, y: float, r: float
) -> None:
    db = database(pts)
    assert db.within(x, y, r).tolist() == brute_within(db.xy, x, y, r)


@settings(max_examples=150, deadline=None)
@given(points, coordinate, coordinate, st.integers(1, 8))
def test_nearest_equals_brute_force(
    pts: list[tuple[float, float]], x: float, y: float, k: int
) -> None:
    db = database(pts)
    assert db.nearest(x, y, k).tolist() == brute_nearest(db.xy, x, y, k)


def test_a_tie_that_rounding_creates_at_the_edge_of_the_search_box() -> None:
    # both poles are exactly 1.0 m away once rounded, one of them a hair outside the box
    db = database([(0.0, -2.816915280894791e-22), (0.0, 0.0)])
    assert db.within(0.0, 1.0, 1.0).tolist() == [0, 1]
    assert db.nearest(0.0, 1.0, 1).tolist() == [0]


def test_queries_on_a_grid_with_ties() -> None:
    grid = [(float(i), float(j)) for i in range(5) for j in range(5)]
    db = database(grid)
    assert db.within(2.0, 2.0, 1.0).tolist() == brute_within(db.xy, 2.0, 2.0, 1.0)
    assert len(db.within(2.0, 2.0, 1.0)) == 5  # centre and its 4 neighbours at exactly 1 m
    assert db.nearest(2.0, 2.0, 3).tolist() == [12, 7, 11]
    assert db.nearest(0.0, 0.0, 100).tolist() == brute_nearest(db.xy, 0.0, 0.0, 100)


def test_layout_database(old_town: Network) -> None:
    poles = generate_layout(old_town)
    db = PoleDatabase.from_poles(poles)
    assert len(db) == len(poles) and db.ids == tuple(p.id for p in poles)
    assert db.index_of(poles[7].id) == 7
    assert db.diameter_m.tolist() == [0.05] * len(poles)
    rng = np.random.default_rng(0)
    for x, y in rng.uniform(100, 1000, size=(200, 2)):
        assert db.within(x, y, 12.0).tolist() == brute_within(db.xy, x, y, 12.0)
        assert db.nearest(x, y, 4).tolist() == brute_nearest(db.xy, x, y, 4)


def test_arrays_are_read_only_and_errors() -> None:
    db = PoleDatabase(["a", "b"], [[0.0, 0.0], [1.0, 1.0]], [0.05, 0.08])
    with pytest.raises(ValueError, match="read-only"):
        db.xy[0, 0] = 5.0
    with pytest.raises(ValueError, match="read-only"):
        db.diameter_m[0] = 1.0
    with pytest.raises(KeyError):
        db.index_of("c")
    with pytest.raises(PoleInputError):
        PoleDatabase(["a", "a"], [[0.0, 0.0], [1.0, 1.0]])
    with pytest.raises(PoleInputError):
        PoleDatabase(["a"], [[0.0, float("nan")]])
    with pytest.raises(PoleInputError):
        PoleDatabase(["a", "b"], [[0.0, 0.0]])
    with pytest.raises(PoleInputError):
        PoleDatabase(["a"], [[0.0, 0.0]], 0.0)
    with pytest.raises(PoleInputError):
        db.nearest(0.0, 0.0, 0)
    empty = PoleDatabase([], np.empty((0, 2)))
    assert len(empty) == 0 and empty.within(0, 0, 10).size == 0 and empty.nearest(0, 0).size == 0


def test_load(tmp_path: Path, old_town: Network) -> None:
    poles = generate_layout(old_town)[:20]
    write_geojson(tmp_path / "p.geojson", poles, old_town)
    write_csv(tmp_path / "p.csv", [Pole(p.id, p.x, p.y, diameter_m=0.06) for p in poles])
    from_json = PoleDatabase.from_poles(read_poles(tmp_path / "p.geojson", old_town))
    from_csv = PoleDatabase.from_poles(read_poles(tmp_path / "p.csv"))
    assert from_json.ids == from_csv.ids == tuple(p.id for p in poles)
    assert np.abs(from_json.xy - from_csv.xy).max() < 1e-3
    assert from_csv.diameter_m.tolist() == [0.06] * 20
