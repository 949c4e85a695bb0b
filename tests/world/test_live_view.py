"""The live view draws what a cybercar's telemetry says it believes (no sumo-gui needed: the
drawing calls go to a recording stand-in for the traci API)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from cosim.compile import vehicle_params
from cosim.onboard.cybercar import Telemetry
from cosim.onboard.localisation import PoseEstimate
from cosim.onboard.obstacles import Obstacle
from cosim.scenario import VehicleSpec
from cosim.world.live_view import CarBelief, LiveView

PARAMS = vehicle_params(VehicleSpec())
"""2.4 m x 1.2 m, 0.35 m rear overhang: the footprint spans x = M - 0.35 .. M + 2.05."""


class Polygons:
    """The `polygon` domain of traci, remembering the shapes drawn."""

    def __init__(self) -> None:
        self.shapes: dict[str, list[tuple[float, float]]] = {}
        self.filled: dict[str, bool] = {}

    def add(self, name: str, shape: list[tuple[float, float]], colour: Any, *, fill: bool,
            layer: int, lineWidth: float) -> None:
        assert name not in self.shapes
        self.shapes[name], self.filled[name] = shape, fill

    def setShape(self, name: str, shape: list[tuple[float, float]]) -> None:  # noqa: N802
        self.shapes[name] = shape

    def setFilled(self, name: str, fill: bool) -> None:  # noqa: N802
        self.filled[name] = fill

    def remove(self, name: str) -> None:
        del self.shapes[name], self.filled[name]


class Api:
    def __init__(self) -> None:
        self.polygon = Polygons()


def telemetry(pose: PoseEstimate | None, obstacles: list[Obstacle]) -> Telemetry:
    return Telemetry(pose, None, 0.0, 0.0, False, obstacles)


def test_a_belief_is_taken_from_the_telemetry() -> None:
    pose = PoseEstimate(1.0, 2.0, 3.0, 0.5)
    walker = Obstacle(7, 5.0, 6.0, 0.0, 0.0, 0.3, 2)
    belief = CarBelief.of("cc", telemetry(pose, [walker]), PARAMS)
    assert belief == CarBelief("cc", pose, [walker], PARAMS)


def test_the_view_draws_the_believed_footprint_ellipse_and_obstacles() -> None:
    api = Api()
    view = LiveView(api, follow=None)
    covariance = np.diag([0.04, 0.01, 0.001])  # sigma 0.2 m east, 0.1 m north
    pose = PoseEstimate(0.0, 10.0, 5.0, 0.0, covariance)
    walker = Obstacle(1, 20.0, 5.0, 0.0, 0.0, 0.25, 3)
    coasting = Obstacle(2, 30.0, 8.0, 1.0, 0.0, 0.5, 4, seen=False)
    view.update([CarBelief("lost", None, [walker], PARAMS),
                 CarBelief("cc", pose, [walker, coasting], PARAMS)])
    shapes = api.polygon.shapes
    assert sorted(shapes) == ["cc 3 sigma", "cc belief", "cc obstacle 0", "cc obstacle 1"]
    xs, ys = zip(*shapes["cc belief"], strict=True)
    assert (min(xs), max(xs), min(ys), max(ys)) == pytest.approx((9.65, 12.05, 4.4, 5.6))
    xs, ys = zip(*shapes["cc 3 sigma"], strict=True)
    assert (min(xs), max(xs), min(ys), max(ys)) == pytest.approx((9.4, 10.6, 4.7, 5.3),
                                                                 abs=0.01)
    walker_disc = np.array(shapes["cc obstacle 0"])  # drawn at least 0.3 m wide
    assert np.hypot(walker_disc[:, 0] - 20.0, walker_disc[:, 1] - 5.0) == pytest.approx(0.3)
    assert api.polygon.filled["cc obstacle 0"] and not api.polygon.filled["cc obstacle 1"]
    # the next step: moved on, one obstacle left; the stale disc is taken away
    moved = PoseEstimate(0.1, 11.0, 5.0, math.pi / 2, covariance)
    view.update([CarBelief("cc", moved, [walker], PARAMS)])
    assert sorted(shapes) == ["cc 3 sigma", "cc belief", "cc obstacle 0"]
    xs, ys = zip(*shapes["cc belief"], strict=True)
    assert (min(xs), max(xs), min(ys), max(ys)) == pytest.approx((10.4, 11.6, 4.65, 7.05))
