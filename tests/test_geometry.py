"""Plane geometry: frames, rectangles, circles, projections on polylines."""

import math

import numpy as np
import pytest

from cosim.geometry import (
    PolylineCursor,
    polyline_lengths,
    project_on_polyline,
    rectangle_circle_distance,
    rectangle_corners,
    rectangles_overlap,
    to_vehicle_frame,
    wrap_angle,
)


def test_wrap_angle() -> None:
    assert wrap_angle(3 * math.pi / 2) == pytest.approx(-math.pi / 2)
    assert wrap_angle(-3 * math.pi / 2) == pytest.approx(math.pi / 2)
    assert wrap_angle(0.25) == pytest.approx(0.25)


def test_vehicle_frame() -> None:
    # a vehicle at (1, 1) heading north sees (1, 3) 2 m ahead and (0, 1) 1 m to its left
    assert to_vehicle_frame(1, 1, math.pi / 2, 1, 3) == pytest.approx((2.0, 0.0))
    assert to_vehicle_frame(1, 1, math.pi / 2, 0, 1) == pytest.approx((0.0, 1.0))


def one(v: float) -> np.ndarray:
    return np.array([v])


def test_rectangle_corners_and_overlap() -> None:
    a = rectangle_corners(one(0.0), one(0.0), one(0.0), one(4.0), one(2.0))[0]
    assert a[:, 0].min() == pytest.approx(-2) and a[:, 1].max() == pytest.approx(1)
    others = rectangle_corners(np.array([3.9, 4.1, 0.0, 2.0]), np.array([0.0, 0.0, 2.5, 2.0]),
                               np.array([0.0, 0.0, 0.0, math.pi / 4]), np.full(4, 4.0),
                               np.full(4, 2.0))
    # just touching at x = 2 +- 0.1, clear, clear above, and a rotated one whose corner dips in
    assert rectangles_overlap(a, others).tolist() == [True, False, False, True]


def test_rotated_rectangles_that_only_look_close_do_not_overlap() -> None:
    a = rectangle_corners(one(0.0), one(0.0), one(math.pi / 4), one(4.0), one(1.0))[0]
    b = rectangle_corners(one(1.5), one(-1.5), one(math.pi / 4), one(4.0), one(1.0))
    assert not rectangles_overlap(a, b)[0]


def test_rectangle_circle_distance() -> None:
    rect = rectangle_corners(one(0.0), one(0.0), one(math.pi / 2), one(4.0), one(2.0))[0]
    # long side along y: the rectangle spans x in [-1, 1], y in [-2, 2]
    d = rectangle_circle_distance(rect, np.array([0.0, 3.0, 0.0, 4.0]),
                                  np.array([0.0, 0.0, 5.0, 5.0]))
    assert d == pytest.approx([0.0, 2.0, 3.0, math.hypot(3.0, 3.0)])


def test_projection_on_polyline() -> None:
    x = np.array([0.0, 10.0, 10.0])
    y = np.array([0.0, 0.0, 10.0])
    s = polyline_lengths(x, y)
    assert s.tolist() == [0.0, 10.0, 20.0]
    foot, offset, seg = project_on_polyline(x, y, s, 4.0, 1.5)
    assert (foot, offset, seg) == pytest.approx((4.0, 1.5, 0))
    foot, offset, seg = project_on_polyline(x, y, s, 11.0, 5.0)
    assert (foot, offset, seg) == pytest.approx((15.0, -1.0, 1))


def test_cursor_does_not_jump_to_a_later_pass_over_the_same_place() -> None:
    # an out-and-back path: the same points at s = 5 and at s = 35
    x = np.concatenate([np.linspace(0, 20, 41), np.linspace(20, 0, 41)[1:]])
    y = np.concatenate([np.zeros(41), np.full(40, 0.2)])
    s = polyline_lengths(x, y)
    cursor = PolylineCursor(x, y, s, loop=False)
    foot, _ = cursor.locate(5.0, 0.1)
    assert foot == pytest.approx(5.0, abs=0.01)


def test_cursor_counts_laps_on_a_closed_path() -> None:
    angle = np.linspace(0.0, 2 * math.pi, 201)
    x, y = 10 * np.cos(angle), 10 * np.sin(angle)
    cursor = PolylineCursor(x, y, polyline_lengths(x, y), loop=True)
    for lap_fraction in np.linspace(0, 2.5, 400):
        a = 2 * math.pi * lap_fraction
        cursor.locate(10 * math.cos(a), 10 * math.sin(a))
    assert cursor.laps == 2
