"""Corners rebuilt to a vehicle's turning radius inside its lanes, or found undrivable."""

import math

import numpy as np
import pytest
import shapely

from cosim.world.drivable import (
    UndrivableError,
    bound_curvature,
    corridor_of,
    curvature_along,
    turn_bound_1pm,
)

BOUND = turn_bound_1pm(1.65 / math.tan(math.radians(35.0)), 0.15)  # 1 / 2.71 m
HALF_WIDTH = 0.6
LANE = 3.2


def right_turn(radius: float) -> tuple[np.ndarray, np.ndarray, shapely.Geometry]:
    """East to the origin, a right quarter circle of `radius`, then south; 0.5 m apart,
    in two 3.2 m lanes joined by a junction square."""
    a = np.arange(-20.0, 0.0, 0.5)
    arc = np.linspace(0.0, math.pi / 2, max(round(radius * math.pi / 2 / 0.5), 2) + 1)
    down = -radius - np.arange(1, 41) * 0.5
    x = np.concatenate([a, radius * np.sin(arc), np.full(40, radius)])
    y = np.concatenate([np.zeros_like(a), -radius * (1 - np.cos(arc)), down])
    lanes = [(np.array([-20.0, 0.0]), np.array([0.0, 0.0]), LANE),
             (np.array([radius, radius]), np.array([-radius, -radius - 20.0]), LANE)]
    junction = np.array([[-0.5, 1.6], [radius + 1.6, 1.6], [radius + 1.6, -radius - 0.5],
                         [-0.5, -radius - 0.5]])
    return x, y, corridor_of(lanes, [junction])


@pytest.mark.parametrize("radius", [1.0, 1.5, 2.0])
def test_a_sharp_corner_is_rebuilt_within_the_bound_and_the_lanes(radius: float) -> None:
    x, y, area = right_turn(radius)
    assert np.abs(curvature_along(x, y, False)).max() > 1.3 * BOUND
    nx, ny = bound_curvature(x, y, BOUND, area, HALF_WIDTH, 0.5, False)
    assert np.abs(curvature_along(nx, ny, False)).max() <= 1.02 * BOUND
    moved = np.hypot(nx - x, ny - y)
    rebuilt = moved > 0.0
    # every moved point keeps the vehicle's centre line half its width inside the lanes
    # (less the 0.2 m the smoothed centre line may stray)
    assert shapely.contains_xy(area.buffer(0.2 - HALF_WIDTH + 1e-6), nx[rebuilt],
                               ny[rebuilt]).all()
    assert moved.max() < 0.7
    assert moved[:10].max() == 0.0 and moved[-10:].max() == 0.0  # far from it, untouched


def test_a_path_within_the_bound_is_left_as_it_is() -> None:
    x, y, area = right_turn(3.0)
    nx, ny = bound_curvature(x, y, BOUND, area, HALF_WIDTH, 0.5, False)
    assert np.array_equal(nx, x) and np.array_equal(ny, y)


def u_turn(gap: float) -> tuple[np.ndarray, np.ndarray, shapely.Geometry]:
    """East along y = 0, back west along y = gap: a half circle between lanes `gap` apart."""
    r = gap / 2
    a = np.arange(-20.0, 0.0, 0.5)
    arc = np.linspace(-math.pi / 2, math.pi / 2, 11)
    x = np.concatenate([a, r * np.cos(arc), a[::-1]])
    y = np.concatenate([np.zeros_like(a), r + r * np.sin(arc), np.full(len(a), gap)])
    lanes = [(np.array([-20.0, 0.0]), np.array([0.0, 0.0]), LANE),
             (np.array([0.0, -20.0]), np.array([gap, gap]), LANE)]
    junction = np.array([[0.0, -1.6], [r + 1.6, -1.6], [r + 1.6, gap + 1.6], [0.0, gap + 1.6]])
    return x, y, corridor_of(lanes, [junction])


def test_a_u_turn_in_a_street_narrower_than_the_turning_circle_is_undrivable() -> None:
    x, y, area = u_turn(3.2)  # two lanes of a street: 6.4 m of tarmac
    with pytest.raises(UndrivableError) as caught:
        bound_curvature(x, y, BOUND, area, HALF_WIDTH, 0.5, False)
    assert caught.value.curvature_1pm == pytest.approx(1 / 1.6, rel=0.05)


def test_a_u_turn_with_room_is_rebuilt() -> None:
    x, y, area = u_turn(6.5)  # lanes 6.5 m apart: the 2.7 m circle fits
    nx, ny = bound_curvature(x, y, BOUND, area, HALF_WIDTH, 0.5, False)
    assert np.abs(curvature_along(nx, ny, False)).max() <= 1.02 * BOUND


def test_degenerate_lanes_and_junctions_are_left_out_of_the_corridor() -> None:
    area = corridor_of([(np.array([0.0, 0.0]), np.array([5.0, 5.0]), 3.2),  # zero length
                        (np.array([0.0, 10.0]), np.array([0.0, 0.0]), 3.2)],
                       [np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]),  # no area
                        np.array([[1.0, 1.0]])])
    assert area.area == pytest.approx(10.0 * 3.2)
