"""Degenerate shapes in the world's geometry: the LADAR's scene and the footprint contacts.

A SUMO vehicle seen edge-on or reduced to a point gives zero-length sides, a person may have
no radius, two poles may stand on the same spot, a road user may stand exactly on the
cybercar's reference point: nothing of it may give NaN ranges, a crash, or a contact missed.
"""

import math

import numpy as np
import pytest

from cosim.compile import vehicle_params
from cosim.scenario import VehicleSpec
from cosim.world.contacts import ContactMonitor
from cosim.world.physics import VehicleState
from cosim.world.raycast import NO_HIT, cast, cast_fan
from cosim.world.sensors.ladar import build_scene
from tests import specs
from tests.world.sensors.test_ladar import poles, scan, users

PARAMS = vehicle_params(VehicleSpec())
EXACT = specs.ladar(range_noise_m=0.0, range_resolution_m=0.0)

DEGENERATE = users(
    persons=[(6.0, 2.0, 0.0), (8.0, -1.0, 0.25), (8.0, -1.0, 0.25)],
    vehicles=[(10.0, 0.0, math.pi / 2, 4.0, 0.0),   # zero width, across the beams
              (5.0, -3.0, 0.3, 0.0, 0.0),            # a point
              (12.0, 4.0, 0.0, 0.0, 1.8)])           # zero length, edge-on
"""Road users of no width, no length or no radius, and two persons on the same spot."""


def test_the_fan_and_the_reference_caster_agree_on_a_degenerate_scene() -> None:
    scene = build_scene(0.0, 0.0, 30.0, poles((4.0, 1.0), (4.0, 1.0), (7.0, 3.0)),
                        DEGENERATE).scene
    angles = np.linspace(-math.pi / 2, math.pi / 2, 721)
    fan = cast_fan(0.0, 0.0, float(angles[0]), float(angles[1] - angles[0]), np.cos(angles),
                   np.sin(angles), scene, 20.0)
    reference = cast(0.0, 0.0, angles, scene, 20.0)
    np.testing.assert_array_equal(fan[0], reference[0])
    np.testing.assert_array_equal(fan[1], reference[1])
    hit = fan[1] != NO_HIT
    assert np.isfinite(fan[0][hit]).all() and np.isnan(fan[0][~hit]).all()


def test_a_vehicle_of_no_width_still_hides_what_is_behind_it() -> None:
    """The 4 m vehicle across the beams at 10 m, seen as a line: the beam straight ahead
    stops at it, not at the pole 5 m behind it."""
    s = scan(EXACT, (-1.95, 0.0, 0.0), poles((15.0, 0.0)),
             users(vehicles=[(10.0, 0.0, math.pi / 2, 4.0, 0.0)]))
    ahead = int(np.argmin(np.abs(s.bearings_rad)))
    assert s.ranges_m[ahead] == pytest.approx(10.0, abs=1e-9)
    assert not s.reflective[ahead]


def test_a_point_and_a_person_of_no_radius_are_seen_by_no_beam_but_break_nothing() -> None:
    s = scan(EXACT, (-1.95, 0.0, 0.0), poles(), users(
        persons=[(6.0, 0.1, 0.0)], vehicles=[(5.0, -0.1, 0.3, 0.0, 0.0)]))
    assert np.isnan(s.ranges_m).all()


def test_contacts_with_degenerate_road_users() -> None:
    state = VehicleState(0.0, 0.0, 0.0, speed_mps=1.0)
    centre = PARAMS.rear_axle_to_centre_m
    beside = 0.5 * PARAMS.width_m + 0.5
    contacts = ContactMonitor().update(state, PARAMS, users(
        persons=[(centre, 0.0, 0.0), (0.0, 0.0, 0.25), (centre, beside, 0.0)],
        vehicles=[(centre, 0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 1.0, 0.0, 1.8),
                  (centre, beside, 0.0, 0.0, 0.0)]))
    assert sorted(c.other_id for c in contacts) == ["p0", "p1", "v0", "v1"]
    assert all(math.isfinite(c.cybercar_closing_mps) for c in contacts)
    at_centre = next(c for c in contacts if c.other_id == "p0")
    assert at_centre.cybercar_closing_mps == pytest.approx(0.0, abs=1e-9)
