"""SUMO's frames and cosim's: angles, front bumper and rear axle, footprint centre."""

import math

import numpy as np
import pytest

from cosim.compile import vehicle_params
from cosim.scenario import VehicleSpec
from cosim.world.frames import (
    compass_deg,
    footprint_centre,
    front_bumper,
    front_of_footprint,
    heading_rad,
    rear_axle,
)

PARAMS = vehicle_params(VehicleSpec())
"""2.4 m long, 0.35 m rear overhang: the front bumper is 2.05 m ahead of M."""


def test_angle_conversions() -> None:
    assert compass_deg(0.0) == pytest.approx(90.0)  # east
    assert compass_deg(math.pi / 2) == pytest.approx(0.0)  # north
    assert compass_deg(math.pi) == pytest.approx(270.0)  # west
    assert compass_deg(-math.pi / 2) == pytest.approx(180.0)  # south
    for h in np.linspace(-math.pi, math.pi, 37)[:-1]:
        assert heading_rad(compass_deg(h)) == pytest.approx(h, abs=1e-12)


def test_the_front_bumper_is_ahead_of_the_rear_axle() -> None:
    assert front_bumper(0.0, 0.0, math.pi / 2, PARAMS) == pytest.approx((0.0, 2.05))
    assert front_bumper(10.0, 5.0, math.pi, PARAMS) == pytest.approx((7.95, 5.0))
    for h in np.linspace(-math.pi, math.pi, 13):
        xf, yf = front_bumper(3.0, -4.0, h, PARAMS)
        assert rear_axle(xf, yf, h, PARAMS) == pytest.approx((3.0, -4.0), abs=1e-12)


def test_a_footprint_centre_is_half_a_length_behind_the_front() -> None:
    assert front_of_footprint(0.0, 0.0, 0.0, 4.5) == pytest.approx((2.25, 0.0))
    assert footprint_centre(0.0, 0.0, -math.pi / 2, 4.0) == pytest.approx((0.0, 2.0))
    for h in np.linspace(-math.pi, math.pi, 13):
        xf, yf = front_of_footprint(1.0, 2.0, h, 4.5)
        assert footprint_centre(xf, yf, h, 4.5) == pytest.approx((1.0, 2.0), abs=1e-12)
