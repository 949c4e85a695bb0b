"""Pole detections from scans: grouping, radius correction, single beams kept."""

import math

import numpy as np
import pytest

from cosim.messages import LadarScan
from cosim.onboard.perception import pole_detections
from cosim.world.sensors.ladar import Ladar, TruePoles, build_scene
from tests import specs
from tests.world.sensors.test_ladar import users

STEP = math.radians(0.25)


def scan_with(runs: list[tuple[int, list[float]]], n: int = 721) -> LadarScan:
    ranges = np.full(n, np.nan)
    reflective = np.zeros(n, dtype=bool)
    for start, values in runs:
        ranges[start:start + len(values)] = values
        reflective[start:start + len(values)] = True
    return LadarScan(0.0, -math.pi / 2, STEP, ranges, reflective)


def test_runs_of_reflective_beams_become_poles() -> None:
    scan = scan_with([(100, [5.0, 4.99, 5.01]), (400, [11.0]), (402, [8.0])])
    poles = pole_detections(scan, 0.025)
    assert [p.beams for p in poles] == [3, 1, 1]
    assert poles[0].range_m == pytest.approx(5.0 + 0.025)
    assert poles[0].bearing_rad == pytest.approx(-math.pi / 2 + 101 * STEP)
    assert poles[1].bearing_rad == pytest.approx(-math.pi / 2 + 400 * STEP)


def test_a_jump_in_range_splits_two_poles_side_by_side() -> None:
    poles = pole_detections(scan_with([(200, [6.0, 6.01, 9.0, 9.01])]), 0.025)
    assert [(p.beams, round(p.range_m, 2)) for p in poles] == [(2, 6.03), (2, 9.03)]


def test_non_reflective_returns_are_not_poles() -> None:
    ranges = np.full(721, 4.0)
    scan = LadarScan(0.0, -math.pi / 2, STEP, ranges, np.zeros(721, dtype=bool))
    assert pole_detections(scan, 0.025) == []


@pytest.mark.parametrize(("distance", "side"), [(3.0, 0.5), (7.0, -2.0), (11.0, 3.0)])
def test_detections_of_a_ray_cast_pole_locate_its_centre(distance: float, side: float) -> None:
    params = specs.ladar(range_noise_m=0.0, range_resolution_m=0.0, mount_x_m=0.0)
    poles = TruePoles(np.array([distance]), np.array([side]), np.array([0.025]))
    scan = Ladar(params, np.random.default_rng(0)).scan(
        0.0, 0.0, 0.0, 0.0, build_scene(0.0, 0.0, 25.0, poles, users()))
    (pole,) = pole_detections(scan, 0.025)
    true_range = math.hypot(distance, side)
    # within the pole radius in range, within the pole's angular half-width in bearing
    assert pole.range_m == pytest.approx(true_range, abs=0.025)
    assert pole.bearing_rad == pytest.approx(math.atan2(side, distance),
                                             abs=math.atan(0.025 / true_range) + 1e-9)
