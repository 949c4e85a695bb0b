"""Coverage of lanes by a pole layout, against hand computations, and its map."""

import math
from pathlib import Path

import matplotlib.image
import numpy as np
import pytest

from poles_gis.coverage import coverage, plot_coverage
from poles_gis.database import PoleDatabase
from poles_gis.errors import PoleInputError
from poles_gis.layout import generate_layout
from poles_gis.network import Network
from poles_gis.pole import Pole

# On the straight road, lane road_1 runs east along y = -1.6 from x = 0 to 500 and lane
# road_r_1 runs west along y = +1.6. One pole at x = 250, 3 m right of road_1's centre line.
POLE = Pole("P1", 250.0, -4.6)


@pytest.mark.parametrize(
    ("lane", "fov_deg", "expected_m", "first_gap_m"),
    [
        # fov 180: seen while the pole is ahead (x <= 250) and within 12 m
        ("road_1", 180.0, math.sqrt(12**2 - 3**2), 250 - math.sqrt(12**2 - 3**2)),
        # fov 90: also the bearing <= 45 deg, i.e. forward distance >= lateral 3 m: x <= 247
        ("road_1", 90.0, math.sqrt(12**2 - 3**2) - 3.0, 250 - math.sqrt(12**2 - 3**2)),
        # westbound, lateral 6.2 m: seen for 250 <= x <= 250 + sqrt(12^2 - 6.2^2)
        ("road_r_1", 180.0, math.sqrt(12**2 - 6.2**2), 250 - math.sqrt(12**2 - 6.2**2)),
    ],
)
def test_hand_computed_coverage(
    straight: Network, lane: str, fov_deg: float, expected_m: float, first_gap_m: float
) -> None:
    report = coverage(straight, [POLE], lanes=[lane], fov_deg=fov_deg, step_m=0.05)
    (result,) = report.lanes
    assert result.length_m == pytest.approx(500.0)
    covered_m = result.covered_fraction * result.length_m
    assert covered_m == pytest.approx(expected_m, rel=0.01)
    assert report.covered_length_m == pytest.approx(expected_m, rel=0.01)
    assert len(result.covered) == 1
    start, end = result.covered[0]
    assert end - start == pytest.approx(expected_m, rel=0.01)
    assert result.uncovered[0][1] == pytest.approx(start)
    assert result.longest_gap_m == pytest.approx(max(first_gap_m, 500 - first_gap_m - expected_m),
                                                 rel=0.01)


def test_default_step_is_within_one_interval(straight: Network) -> None:
    report = coverage(straight, [POLE], lanes=["road_1"])
    assert report.covered_length_m == pytest.approx(math.sqrt(135), abs=2 * 0.5)
    assert report.step_m == 0.5 and report.range_m == 12.0


def test_totals_are_length_weighted(straight: Network) -> None:
    poles = [POLE, Pole("P2", 400.0, 4.6)]
    report = coverage(straight, poles)
    assert [lane.lane_id for lane in report.lanes] == ["road_1", "road_r_1"]
    assert report.total_length_m == pytest.approx(1000.0)
    each = [lane.covered_fraction * lane.length_m for lane in report.lanes]
    assert report.covered_fraction == pytest.approx(sum(each) / 1000.0)
    assert report.longest_gap_m == max(lane.longest_gap_m for lane in report.lanes)
    assert coverage(straight, PoleDatabase.from_poles(poles)) == report


def test_full_coverage_with_dense_poles(straight: Network) -> None:
    poles = generate_layout(straight, spacing_m=10.0, min_spacing_m=0.0)
    report = coverage(straight, poles, step_m=0.25)
    assert report.covered_fraction > 0.99
    assert report.longest_gap_m <= 0.5


def test_no_poles_no_coverage(old_town: Network) -> None:
    report = coverage(old_town, [])
    assert report.covered_fraction == 0.0
    assert report.total_length_m > 10_000
    longest = max(report.lanes, key=lambda lane: lane.length_m)
    assert report.longest_gap_m == pytest.approx(longest.length_m)


def test_plot_coverage(tmp_path: Path, old_town: Network) -> None:
    poles = generate_layout(old_town)
    report = coverage(old_town, poles)
    path = tmp_path / "coverage.png"
    plot_coverage(old_town, poles, report, path)
    image = matplotlib.image.imread(path)[:, :, :3]
    assert image.shape[0] > 500 and image.shape[1] > 500
    red, green, blue = image[:, :, 0], image[:, :, 1], image[:, :, 2]
    greenish = (green > 0.5) & (red < 0.35) & (blue < 0.35)
    reddish = (red > 0.7) & (green < 0.3) & (blue < 0.3)
    assert greenish.sum() > 500 and reddish.sum() > 500


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"range_m": 0.0}, "range_m"),
        ({"fov_deg": 0.0}, "fov_deg"),
        ({"fov_deg": 400.0}, "fov_deg"),
        ({"step_m": -1.0}, "step_m"),
        ({"vclass": "hovercraft"}, "vclass"),
        ({"lanes": ["no_such_lane_0"]}, "lanes"),
        ({"lanes": ["road_0"]}, "lanes"),
    ],
)
def test_bad_parameters(straight: Network, kwargs: dict[str, object], field: str) -> None:
    with pytest.raises(PoleInputError) as excinfo:
        coverage(straight, [POLE], **kwargs)  # type: ignore[arg-type]
    assert excinfo.value.field == field and "\n" not in str(excinfo.value)


def test_coverage_of_osm_town(osm_town: Network) -> None:
    poles = generate_layout(osm_town)
    report = coverage(osm_town, poles)
    assert len(report.lanes) == len(osm_town.drivable_lanes())
    assert 0.15 < report.covered_fraction < 0.6
    fractions = np.array([lane.covered_fraction for lane in report.lanes])
    assert ((fractions >= 0) & (fractions <= 1)).all()
