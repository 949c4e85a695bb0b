"""The cybercar alone (no SUMO): onboard software driving the true physics along a path."""

import math

import numpy as np
import pytest

from cosim.agent import EMPTY_ROAD
from cosim.clock import Clock
from cosim.compile import body_config, onboard_config
from cosim.geometry import PolylineCursor, polyline_lengths, wrap_angles
from cosim.messages import PathMessage
from cosim.onboard.cybercar import STALLED, OnboardComputer
from cosim.scenario import CybercarSpec
from cosim.track import follow, step_response
from cosim.world.physics import VehicleState
from cosim.world.sensors.ladar import TruePoles, build_scene
from cosim.world.vehicle import CybercarBody

NO_POLES = TruePoles(np.zeros(0), np.zeros(0), np.zeros(0))

CLOCK = Clock.for_step(0.1)


def corner_path(radius: float, straight: float = 30.0, cruise: float = 4.0,
                lateral_accel: float = 1.0, decel: float = 1.0) -> PathMessage:
    """Straight, a left quarter circle of `radius`, straight; 0.5 m spacing, feasible speeds."""
    a = np.linspace(0.0, straight, int(straight / 0.5) + 1)
    arc = np.linspace(0.0, math.pi / 2, int(radius * math.pi / 2 / 0.5) + 1)[1:]
    x = np.concatenate([a, straight + radius * np.sin(arc), np.full(len(a) - 1,
                                                                      straight + radius)])
    y = np.concatenate([np.zeros_like(a), radius * (1 - np.cos(arc)), radius + a[1:]])
    s = polyline_lengths(x, y)
    heading = np.unwrap(np.arctan2(np.gradient(y), np.gradient(x)))
    curvature = np.gradient(heading, s)
    limit = np.minimum(cruise, np.sqrt(lateral_accel / np.maximum(np.abs(curvature), 1e-6)))
    limit[-1] = 0.0
    for i in range(len(limit) - 2, -1, -1):
        limit[i] = min(limit[i], math.sqrt(limit[i + 1] ** 2 + 2 * decel * (s[i + 1] - s[i])))
    return PathMessage(0.0, s, x, y, wrap_angles(heading), curvature, limit, False)


def drive(path: PathMessage, seconds: float, start: VehicleState | None = None,
          **spec_fields: object) -> tuple[np.ndarray, CybercarBody]:
    spec = CybercarSpec.model_validate({"id": "cc", "route": {"edges": ["x"]},
                                        "localisation": {"mode": "ground_truth"},
                                        **spec_fields})
    body = CybercarBody(body_config(spec), start or VehicleState(0.0, 0.0, 0.0), 7, CLOCK)
    onboard = OnboardComputer(onboard_config(spec, CLOCK))

    def scene() -> object:
        return build_scene(body.state.x_m, body.state.y_m, 25.0, NO_POLES, EMPTY_ROAD)

    onboard.receive(path)
    cursor = PolylineCursor(path.x_m, path.y_m, path.s_m, path.loop)
    offsets = []
    for tick in range(round(seconds * CLOCK.base_rate_hz)):
        for message in body.sense(tick, CLOCK.time_s(tick), scene):
            onboard.receive(message)
        command = onboard.tick(tick)
        offsets.append(cursor.locate(body.state.x_m, body.state.y_m)[1])
        body.actuate(command)
    return np.abs(np.array(offsets)), body


@pytest.mark.parametrize("radius", [5.0, 8.0, 15.0])
def test_tracks_a_corner_and_stops_at_the_end(radius: float) -> None:
    path = corner_path(radius)
    offsets, body = drive(path, 60.0)
    assert math.sqrt(np.mean(offsets**2)) < 0.02
    assert offsets.max() < 0.08
    end = math.hypot(body.state.x_m - path.x_m[-1], body.state.y_m - path.y_m[-1])
    assert end < 0.1
    assert body.state.speed_mps == 0.0
    assert body.odometer_m == pytest.approx(path.length_m, abs=0.2)


@pytest.mark.parametrize("cruise", [2.0, 3.5, 5.0])
def test_lands_on_the_end_of_the_path_without_overshooting(cruise: float) -> None:
    """The speed loop lags its braking profile; the end braking takes the stop over."""
    path = corner_path(8.0, straight=40.0, cruise=cruise)
    _, body = drive(path, 60.0, cruise_speed_mps=cruise)
    cursor = PolylineCursor(path.x_m, path.y_m, path.s_m, path.loop)
    s_end, _ = cursor.locate(body.state.x_m, body.state.y_m)
    past = (body.state.y_m - path.y_m[-1])  # the path ends heading north
    assert body.state.speed_mps == 0.0
    assert path.length_m - s_end < 0.06
    assert past < 0.02


def test_reaches_the_cruise_speed_on_the_straight() -> None:
    path = corner_path(8.0, straight=60.0)
    spec_speed = 4.0
    _, body = drive(path, 12.0, cruise_speed_mps=spec_speed)
    assert body.state.speed_mps == pytest.approx(spec_speed, abs=0.1)


def test_recovers_from_an_initial_lateral_offset_without_overshooting_much() -> None:
    path = corner_path(8.0, straight=80.0)
    offsets, _ = drive(path, 15.0, start=VehicleState(0.0, 0.6, 0.0))
    assert offsets[0] == pytest.approx(0.6)
    settled = offsets[round(8.0 * 30):]  # after 8 s
    assert settled.max() < 0.05
    crossing = np.argmax(offsets < 0.02)
    assert offsets[crossing:round(8.0 * 30)].max() < 0.15  # overshoot below 25 %


def ground_truth_cybercar(cruise: float) -> CybercarSpec:
    return CybercarSpec.model_validate({"id": "cc", "route": {"edges": ["x"]},
                                        "localisation": {"mode": "ground_truth"},
                                        "cruise_speed_mps": cruise})


LARGE_ERRORS = [(2.0, 0.0), (-2.0, 0.0), (2.0, 45.0), (2.0, -45.0), (0.0, 45.0),
                (1.0, 20.0)]
"""(lateral offset [m], heading error [deg]): 2 m off, turned 45 deg away from or towards
the path, or only turned."""


@pytest.mark.parametrize("cruise", [1.0, 2.0, 3.0, 4.0, 5.0])
def test_pushed_off_its_path_while_cruising_it_returns_without_overshoot(cruise: float
                                                                         ) -> None:
    """Without delay compensation and the speed bound this swung +-1.4-1.7 m for good at
    3-5 m/s (a limit cycle of the rate-limited steering)."""
    spec = ground_truth_cybercar(cruise)
    for offset, heading_deg in LARGE_ERRORS:
        heading = math.radians(heading_deg)
        response = step_response(spec, offset, heading, moving=True)
        assert response.overshoot_m(offset, heading) <= 0.2, (offset, heading_deg)
        assert response.swing_m(after_s=15.0) < 0.05, (offset, heading_deg)


@pytest.mark.parametrize("cruise", [1.0, 3.0, 5.0])
def test_starting_off_its_path_it_joins_it_without_overshoot(cruise: float) -> None:
    spec = ground_truth_cybercar(cruise)
    for offset, heading_deg in [(2.0, 45.0), (2.0, -45.0), (-2.0, 45.0)]:
        heading = math.radians(heading_deg)
        response = step_response(spec, offset, heading, moving=False)
        assert response.overshoot_m(offset, heading) <= 0.2, (offset, heading_deg)
        assert response.swing_m(after_s=20.0) < 0.05, (offset, heading_deg)


def test_no_limit_cycle_even_where_the_steering_cannot_avoid_overshooting() -> None:
    """Heading 45 deg towards the path from 0.3-1 m at 5 m/s, the path is crossed before
    full lock can turn the vehicle (full lock and full braking from the push still cross it
    by 0.8-1.6 m): it overshoots, but settles."""
    spec = ground_truth_cybercar(5.0)
    for offset in (0.3, 1.0):
        response = step_response(spec, offset, math.radians(-45.0), moving=True)
        assert response.overshoot_m(offset, -1.0) < 1.7
        assert response.swing_m(after_s=15.0) < 0.05


def hairpin_path(radius: float, leg: float = 30.0) -> PathMessage:
    """Out along a straight, back round a half circle of `radius`, sent as it is (central
    management would refuse it: the vehicle turns no tighter than 2.36 m)."""
    a = np.arange(0.0, leg, 0.5)
    arc = np.linspace(-math.pi / 2, math.pi / 2, 9)[1:-1]
    x = np.concatenate([a, leg + radius * np.cos(arc), a[::-1]])
    y = np.concatenate([np.zeros_like(a), radius * (1 + np.sin(arc)), np.full(len(a),
                                                                               2 * radius)])
    s = polyline_lengths(x, y)
    heading = np.unwrap(np.arctan2(np.gradient(y), np.gradient(x)))
    curvature = np.gradient(heading, s)
    limit = np.minimum(4.0, np.sqrt(1.0 / np.maximum(np.abs(curvature), 1e-6)))
    limit[-1] = 0.0
    for i in range(len(limit) - 2, -1, -1):
        limit[i] = min(limit[i], math.sqrt(limit[i + 1] ** 2 + 2 * 1.0 * (s[i + 1] - s[i])))
    return PathMessage(0.0, s, x, y, wrap_angles(heading), curvature, limit, False)


def test_on_a_path_it_cannot_follow_it_stops_and_says_it_has_stalled() -> None:
    spec = CybercarSpec.model_validate({"id": "cc", "route": {"edges": ["x"]},
                                        "localisation": {"mode": "ground_truth"},
                                        "anticollision": {"enabled": False},
                                        "guidance": {"stall_timeout_s": 10.0}})
    run = follow(spec, hairpin_path(0.6), 60.0)
    stalled = [t for t, why in zip(run.t_s, run.degraded, strict=True) if why == STALLED]
    assert stalled, "never reported a stall"
    at = stalled[0]
    stuck_from = run.t_s[np.argmax(run.progress_m >= run.progress_m.max() - 0.5)]
    assert 10.0 <= at - stuck_from <= 10.5  # the timeout after its last headway
    assert len(stalled) == len(run.t_s) - int(np.searchsorted(run.t_s, at))  # for good
    assert run.speed_mps[run.t_s > at + 3.0].max() == 0.0  # standing
    assert np.abs(run.offset_m).max() < 0.2  # it stopped rather than swing round
    assert run.progress_m.max() < 31.0  # at the tip of the hairpin
