"""Target planning along a path: lookahead, allowed speed, end of path, loops."""

import math

import numpy as np
import pytest

from cosim.geometry import polyline_lengths
from cosim.messages import PathMessage
from cosim.onboard.guidance import PlannerConfig, TargetPlanner
from cosim.onboard.localisation import PoseEstimate

CONFIG = PlannerConfig(lookahead_min_m=1.5, lookahead_time_s=0.5, lead_time_s=0.0,
                       anticollision=None)


def straight_path(length: float = 50.0, speed: float = 4.0) -> PathMessage:
    x = np.linspace(0.0, length, int(length / 0.5) + 1)
    y = np.zeros_like(x)
    s = polyline_lengths(x, y)
    v = np.minimum(speed, np.sqrt(2 * 1.0 * (length - s)))
    return PathMessage(0.0, s, x, y, np.zeros_like(x), np.zeros_like(x), v, False)


def test_target_is_one_lookahead_ahead_on_the_path() -> None:
    planner = TargetPlanner(straight_path(), CONFIG)
    target = planner.plan(0.0, PoseEstimate(0.0, 10.2, 0.3, 0.0), speed_mps=4.0)
    assert target.lookahead_m == pytest.approx(2.0)
    assert (target.x_m, target.y_m) == pytest.approx((12.2, 0.0))
    assert target.progress_m == pytest.approx(10.2)
    assert target.speed_mps == pytest.approx(4.0)
    slow = planner.plan(0.1, PoseEstimate(0.1, 10.2, 0.3, 0.0), speed_mps=1.0)
    assert slow.lookahead_m == pytest.approx(1.5)


def test_allowed_speed_falls_to_zero_at_the_end_and_the_target_extends_past_it() -> None:
    planner = TargetPlanner(straight_path(), CONFIG)
    near_end = planner.plan(0.0, PoseEstimate(0.0, 49.0, 0.0, 0.0), speed_mps=1.0)
    assert (near_end.x_m, near_end.y_m) == pytest.approx((50.5, 0.0))
    # profile sqrt(2 a (L - s)) read 0.5 m ahead (min of 0.5 s x 1 m/s and half the 1 m left)
    assert near_end.speed_mps == pytest.approx(math.sqrt(2 * 1.0 * 0.5))
    assert not near_end.finished
    at_end = planner.plan(0.1, PoseEstimate(0.1, 49.97, 0.0, 0.0), speed_mps=0.0)
    assert at_end.finished and at_end.speed_mps == 0.0


def test_speed_profile_is_read_ahead_before_a_slow_stretch() -> None:
    path = straight_path()
    speed = path.speed_mps.copy()
    speed[(path.s_m > 21.0) & (path.s_m < 30.0)] = 1.0
    slow = PathMessage(0.0, path.s_m, path.x_m, path.y_m, path.heading_rad,
                       path.curvature_1pm, speed, False)
    planner = TargetPlanner(slow, CONFIG)
    target = planner.plan(0.0, PoseEstimate(0.0, 19.5, 0.0, 0.0), speed_mps=4.0)
    assert target.speed_mps == pytest.approx(1.0)


def test_loop_wraps_around() -> None:
    angle = np.linspace(0.0, 2 * math.pi, 126)
    x, y = 10 * np.cos(angle), 10 * np.sin(angle)
    heading = angle + math.pi / 2
    s = polyline_lengths(x, y)
    path = PathMessage(0.0, s, x, y, heading, np.full_like(x, 0.1), np.full_like(x, 3.0), True)
    planner = TargetPlanner(path, CONFIG)
    for a in np.linspace(0.0, 2 * math.pi - 0.05, 120):
        target = planner.plan(0.0, PoseEstimate(0.0, 10 * math.cos(a), 10 * math.sin(a),
                                                a + math.pi / 2), speed_mps=3.0)
    assert not target.finished
    assert target.speed_mps == pytest.approx(3.0)
    # the target lies 1.5 m further round, past the seam
    expected = a + target.lookahead_m / 10.0
    assert (target.x_m, target.y_m) == pytest.approx(
        (10 * math.cos(expected), 10 * math.sin(expected)), abs=0.02)
