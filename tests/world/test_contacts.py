"""True footprint contacts: onset once, and who moved into whom (the closing speed)."""

import math

import numpy as np
import pytest

from cosim.compile import vehicle_params
from cosim.scenario import VehicleSpec
from cosim.world.contacts import ContactMonitor
from cosim.world.physics import VehicleState
from tests.world.sensors.test_ladar import users

PARAMS = vehicle_params(VehicleSpec())
MID = PARAMS.rear_axle_to_centre_m
HALF = 0.5 * PARAMS.width_m


def test_a_contact_is_reported_once_when_it_begins() -> None:
    monitor = ContactMonitor()
    state = VehicleState(0.0, 0.0, 0.0, speed_mps=1.0)
    touching = users([(MID, HALF + 0.2, 0.25)])
    assert len(monitor.update(state, PARAMS, touching)) == 1
    assert monitor.update(state, PARAMS, touching) == []
    assert monitor.update(state, PARAMS, users([(MID, HALF + 1.0, 0.25)])) == []
    assert len(monitor.update(state, PARAMS, touching)) == 1
    assert monitor.total == 2


@pytest.mark.parametrize("heading_deg", [0.0, 75.0, -140.0])
def test_driving_into_a_pedestrian_closes_at_full_speed(heading_deg: float) -> None:
    h = math.radians(heading_deg)
    ahead = PARAMS.rear_axle_to_front_m + 0.2  # overlapping the front bumper
    state = VehicleState(3.0, -2.0, h, speed_mps=1.5)
    [c] = ContactMonitor().update(state, PARAMS, users(
        [(3.0 + ahead * math.cos(h), -2.0 + ahead * math.sin(h), 0.25)]))
    assert c.kind == "pedestrian"
    assert c.cybercar_speed_mps == pytest.approx(1.5)
    assert c.cybercar_closing_mps == pytest.approx(1.5, abs=1e-9)


def test_a_pedestrian_walking_into_the_side_is_not_driven_into() -> None:
    state = VehicleState(0.0, 0.0, 0.0, speed_mps=1.5)
    [c] = ContactMonitor().update(state, PARAMS, users([(MID, HALF + 0.2, 0.25)]))
    assert c.cybercar_closing_mps == pytest.approx(0.0, abs=1e-9)


def test_a_front_corner_contact_closes_at_the_cosine() -> None:
    # a pedestrian 45 degrees off the front-left corner
    state = VehicleState(0.0, 0.0, 0.0, speed_mps=2.0)
    d = 0.2 / math.sqrt(2.0)
    [c] = ContactMonitor().update(state, PARAMS, users(
        [(PARAMS.rear_axle_to_front_m + d, HALF + d, 0.25)]))
    assert c.cybercar_closing_mps == pytest.approx(2.0 / math.sqrt(2.0), abs=1e-9)


def test_rear_ending_a_car_ahead_and_being_rear_ended() -> None:
    car_ahead = (PARAMS.rear_axle_to_front_m + 2.25 - 0.1, 0.0, 0.0, 4.5, 1.8)
    car_behind = (-PARAMS.rear_overhang_m - 2.25 + 0.1, 0.0, 0.0, 4.5, 1.8)
    state = VehicleState(0.0, 0.0, 0.0, speed_mps=2.0)
    [ahead] = ContactMonitor().update(state, PARAMS, users(vehicles=[car_ahead]))
    [behind] = ContactMonitor().update(state, PARAMS, users(vehicles=[car_behind]))
    assert ahead.cybercar_closing_mps == pytest.approx(2.0, abs=1e-9)
    assert behind.cybercar_closing_mps == pytest.approx(-2.0, abs=1e-9)
    assert np.isfinite([ahead.other_speed_mps, behind.other_speed_mps]).all()
