"""The true vehicle model: bicycle kinematics at the rear axle, actuators and their limits."""

import itertools
import math

import pytest

from cosim.compile import vehicle_params
from cosim.geometry import arc_move
from cosim.scenario import VehicleSpec
from cosim.world.physics import VehicleParams, VehicleState, step

DT = 1.0 / 30.0
PARAMS = vehicle_params(VehicleSpec())
"""The golf cart: 1.65 m wheelbase, 35 deg lock, 1.5 / 4.0 m/s^2, 5 m/s."""


def drive(state: VehicleState, seconds: float, steer_rate: float = 0.0, accel: float = 0.0,
          params: VehicleParams = PARAMS) -> tuple[VehicleState, float]:
    distance = 0.0
    for _ in range(round(seconds / DT)):
        result = step(state, steer_rate, accel, params, DT)
        state, distance = result.state, distance + result.distance_m
    return state, distance


def test_straight_line_two_seconds_at_two_mps_covers_four_metres() -> None:
    start = VehicleState(0.0, 0.0, 0.0, speed_mps=2.0)
    end, distance = drive(start, 2.0)
    assert end.x_m == pytest.approx(4.0, abs=1e-9)
    assert end.y_m == pytest.approx(0.0, abs=1e-12)
    assert distance == pytest.approx(4.0, abs=1e-9)


def test_straight_line_along_any_heading() -> None:
    heading = math.radians(120.0)
    end, _ = drive(VehicleState(10.0, -5.0, heading, speed_mps=2.0), 2.0)
    assert end.x_m == pytest.approx(10.0 + 4.0 * math.cos(heading), abs=1e-9)
    assert end.y_m == pytest.approx(-5.0 + 4.0 * math.sin(heading), abs=1e-9)


def test_full_circle_at_constant_steering_closes_within_a_millimetre() -> None:
    phi = math.radians(20.0)
    radius = PARAMS.wheelbase_m / math.tan(phi)
    speed = 3.0
    start = VehicleState(0.0, 0.0, 0.3, speed_mps=speed, steering_rad=phi)
    ticks = 2.0 * math.pi * radius / speed / DT
    state = start
    for _ in range(int(ticks)):
        state = step(state, 0.0, 0.0, PARAMS, DT).state
    # the last partial tick
    remainder = (ticks - int(ticks)) * DT
    state = step(state, 0.0, 0.0, PARAMS, remainder).state
    assert math.hypot(state.x_m - start.x_m, state.y_m - start.y_m) < 1e-3
    assert math.remainder(state.heading_rad - start.heading_rad, 2 * math.pi) == pytest.approx(
        0.0, abs=1e-6)


def test_circle_centre_is_at_the_turning_radius_to_the_left() -> None:
    phi = math.radians(15.0)
    radius = PARAMS.wheelbase_m / math.tan(phi)
    state = VehicleState(0.0, 0.0, 0.0, speed_mps=2.0, steering_rad=phi)
    for _ in range(200):
        state = step(state, 0.0, 0.0, PARAMS, DT).state
        assert math.hypot(state.x_m, state.y_m - radius) == pytest.approx(radius, abs=1e-9)


def test_arc_move_matches_chord_geometry() -> None:
    x, y, h = arc_move(0.0, 0.0, 0.0, math.pi * 5.0, 1.0 / 5.0)  # half a circle of radius 5
    assert (x, y) == pytest.approx((0.0, 10.0), abs=1e-12)
    assert h == pytest.approx(math.pi)


def test_steering_rate_limit_is_respected() -> None:
    state = VehicleState(0.0, 0.0, 0.0)
    angles = []
    for _ in range(60):
        state = step(state, 100.0, 0.0, PARAMS, DT).state
        angles.append(state.steering_rad)
        assert abs(state.steering_rate_radps) <= PARAMS.max_steer_rate_radps + 1e-12
    rates = [(b - a) / DT for a, b in itertools.pairwise(angles)]
    assert max(rates) <= PARAMS.max_steer_rate_radps + 1e-9
    # the lag lets it reach the limit rate after a few time constants
    assert max(rates) == pytest.approx(PARAMS.max_steer_rate_radps, rel=0.01)


def test_steering_angle_stops_at_the_mechanical_limit() -> None:
    state = VehicleState(0.0, 0.0, 0.0)
    for _ in range(300):
        state = step(state, -100.0, 0.0, PARAMS, DT).state
        assert abs(state.steering_rad) <= PARAMS.max_steer_rad + 1e-12
    assert state.steering_rad == pytest.approx(-PARAMS.max_steer_rad)
    assert state.steering_rate_radps == 0.0


def test_steering_lag_time_constant() -> None:
    """The actual rate reaches 1 - 1/e of a step command after one time constant."""
    tau = 0.1
    params = vehicle_params(VehicleSpec(steer_time_constant_s=tau))
    command = math.radians(20.0)
    state = step(VehicleState(0.0, 0.0, 0.0), command, 0.0, params, tau).state
    assert state.steering_rate_radps == pytest.approx(command * (1 - math.exp(-1)), rel=1e-9)


def test_traction_and_brake_limits_and_no_reverse() -> None:
    state = VehicleState(0.0, 0.0, 0.0)
    speeds = [0.0]
    for _ in range(150):
        state = step(state, 0.0, 50.0, PARAMS, DT).state
        speeds.append(state.speed_mps)
        assert state.accel_mps2 <= PARAMS.max_accel_mps2 + 1e-12
    accels = [(b - a) / DT for a, b in itertools.pairwise(speeds)]
    assert max(accels) <= PARAMS.max_accel_mps2 + 1e-9
    assert state.speed_mps == pytest.approx(PARAMS.max_speed_mps)  # top speed held
    for _ in range(150):
        state = step(state, 0.0, -50.0, PARAMS, DT).state
        speeds.append(state.speed_mps)
        assert state.accel_mps2 >= -PARAMS.max_brake_mps2 - 1e-12
        assert state.speed_mps >= 0.0
    decels = [(a - b) / DT for a, b in itertools.pairwise(speeds[151:])]
    assert max(decels) <= PARAMS.max_brake_mps2 + 1e-9
    assert state.speed_mps == 0.0


def test_braking_distance_from_speed_matches_the_kinematics() -> None:
    """With no actuator lag, braking at a from v stops in v^2 / (2 a)."""
    params = vehicle_params(VehicleSpec(accel_time_constant_s=0.0))
    state = VehicleState(0.0, 0.0, 0.0, speed_mps=4.0, accel_mps2=0.0)
    distance = 0.0
    for _ in range(200):
        result = step(state, 0.0, -2.0, params, DT)
        state, distance = result.state, distance + result.distance_m
    assert distance == pytest.approx(4.0**2 / (2 * 2.0), rel=1e-6)


def test_geometry_helpers() -> None:
    assert PARAMS.front_overhang_m == pytest.approx(0.4)
    assert PARAMS.rear_axle_to_front_m == pytest.approx(2.05)
    assert PARAMS.rear_axle_to_centre_m == pytest.approx(0.85)
    assert PARAMS.min_turn_radius_m == pytest.approx(1.65 / math.tan(math.radians(35)))
