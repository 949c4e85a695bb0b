"""The anticollision corridor on a path with degenerate segments: a zero-length internal lane
of a real OSM network, taken as it is into a path, repeats a point; the corridor must see the
same obstacles at the same gaps as on the path without it."""

import numpy as np
import pytest

from cosim.geometry import polyline_lengths
from cosim.messages import PathMessage
from cosim.onboard.anticollision import clearance
from tests.onboard.test_anticollision import CONFIG, obstacle, points


def path(x: np.ndarray, y: np.ndarray) -> PathMessage:
    return PathMessage(0.0, polyline_lengths(x, y), x, y, np.zeros_like(x), np.zeros_like(x),
                       np.full_like(x, 4.0), False)


def bend(repeat: bool) -> PathMessage:
    """30 m east, then 30 m north; with `repeat`, the corner point twice (a zero-length
    segment) and one point repeated at the start."""
    east = np.linspace(0.0, 30.0, 61)
    north = np.linspace(0.5, 30.0, 60)
    x = np.concatenate([east, np.full_like(north, 30.0)])
    y = np.concatenate([np.zeros_like(east), north])
    if repeat:
        x, y = np.insert(x, [60, 0], [x[60], x[0]]), np.insert(y, [60, 0], [y[60], y[0]])
    return path(x, y)


@pytest.mark.parametrize("where", [(20.0, 0.3), (30.0, 0.0), (30.2, 5.0), (29.5, 12.0)])
def test_the_corridor_ignores_repeated_points(where: tuple[float, float]) -> None:
    clean, repeated = bend(repeat=False), bend(repeat=True)
    assert np.diff(repeated.s_m).min() == 0.0
    seen = 0
    for progress_m in (0.0, 8.0, 16.0, 25.0):  # the corridor reaches 22 m beyond them
        expected = clearance(clean, progress_m, [obstacle(*where)], points(where), CONFIG)
        got = clearance(repeated, progress_m, [obstacle(*where)], points(where), CONFIG)
        assert got.gap_m == pytest.approx(expected.gap_m, abs=1e-9)
        assert got.speed_mps == pytest.approx(expected.speed_mps, abs=1e-9)
        seen += bool(np.isfinite(got.gap_m))
    assert seen >= 1


def test_a_path_of_one_repeated_point_sees_only_what_is_on_it() -> None:
    standing = path(np.array([5.0, 5.0]), np.array([2.0, 2.0]))
    near = clearance(standing, 0.0, [], points((5.0, 2.3)), CONFIG, standing=True)
    far = clearance(standing, 0.0, [], points((5.0, 8.0)), CONFIG, standing=True)
    assert near.gap_m == 0.0 and near.speed_mps == 0.0
    assert far.gap_m == np.inf
