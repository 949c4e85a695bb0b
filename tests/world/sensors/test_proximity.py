"""The ultrasonic proximity ring: layout on the body, exact echoes, cones, range, blind zone."""

import math

import numpy as np
import pytest

from cosim.compile import vehicle_params
from cosim.scenario import VehicleSpec
from cosim.world.sensors.ladar import TruePoles, build_scene
from cosim.world.sensors.proximity import GROUPS, ProximityParams, ProximityRing, ring_layout
from tests import specs
from tests.world.sensors.test_ladar import users

PARAMS = vehicle_params(VehicleSpec())
EXACT = specs.proximity(noise_m=0.0)
NO_POLES = TruePoles(np.zeros(0), np.zeros(0), np.zeros(0))


def read(road_users, pose=(0.0, 0.0, 0.0), params: ProximityParams = EXACT, seed: int = 0,
         true_poles: TruePoles = NO_POLES) -> dict[str, np.ndarray]:
    ring = ProximityRing(ring_layout(PARAMS), params, np.random.default_rng(seed))
    scene = build_scene(pose[0], pose[1], 10.0, true_poles, road_users)
    reading = ring.read(0.0, *pose, scene)
    groups = np.array([t.group for t in ring.layout])
    return {g: reading.ranges_m[groups == g] for g in GROUPS}


def test_three_transducers_per_face_on_the_body_outline() -> None:
    layout = ring_layout(PARAMS)
    assert [t.group for t in layout].count("front") == 3
    assert all([t.group for t in layout].count(g) == 3 for g in GROUPS)
    half = 0.5 * PARAMS.width_m
    for t in layout:
        assert -PARAMS.rear_overhang_m - 1e-9 <= t.x_m <= PARAMS.rear_axle_to_front_m + 1e-9
        assert abs(t.y_m) <= half + 1e-9
        on_end = t.x_m in (PARAMS.rear_axle_to_front_m, -PARAMS.rear_overhang_m)
        assert on_end or abs(t.y_m) == pytest.approx(half)


def test_a_pedestrian_beside_the_body_is_read_by_that_side_only() -> None:
    # M at the origin heading east; a pedestrian (r 0.25) 0.3 m off the left side, mid-body
    mid = PARAMS.rear_axle_to_centre_m
    side = 0.5 * PARAMS.width_m + 0.3 + 0.25
    out = read(users([(mid, side, 0.25)]))
    assert np.nanmin(out["left"]) == pytest.approx(0.3, abs=1e-6)
    for g in ("front", "right", "rear"):
        assert np.isnan(out[g]).all()


def test_the_ring_turns_with_the_body() -> None:
    h = math.radians(120.0)
    mid = PARAMS.rear_axle_to_centre_m
    side = 0.5 * PARAMS.width_m + 0.6 + 0.25  # off the right side now
    x = mid * math.cos(h) + side * math.sin(h)
    y = mid * math.sin(h) - side * math.cos(h)
    out = read(users([(x, y, 0.25)]), pose=(0.0, 0.0, h))
    assert np.nanmin(out["right"]) == pytest.approx(0.6, abs=1e-6)
    assert np.isnan(out["left"]).all()


def test_vehicles_behind_and_poles_ahead_are_echoes_too() -> None:
    rear_gap, front_gap = 0.8, 1.2
    car_x = -PARAMS.rear_overhang_m - rear_gap - 2.25  # a 4.5 m car behind
    pole_x = PARAMS.rear_axle_to_front_m + front_gap + 0.025
    out = read(users(vehicles=[(car_x, 0.0, 0.0, 4.5, 1.8)]),
               true_poles=TruePoles(np.array([pole_x]), np.array([0.0]), np.array([0.025])))
    assert np.nanmin(out["rear"]) == pytest.approx(rear_gap, abs=1e-6)
    assert np.nanmin(out["front"]) == pytest.approx(front_gap, abs=1e-6)


def test_range_limit_and_blind_zone() -> None:
    mid = PARAMS.rear_axle_to_centre_m
    half = 0.5 * PARAMS.width_m
    far = read(users([(mid, half + 2.1 + 0.25, 0.25)]))
    assert np.isnan(far["left"]).all()  # beyond the 2 m range
    touching = read(users([(mid, half + 0.05 + 0.25, 0.25)]))
    assert np.nanmin(touching["left"]) == pytest.approx(EXACT.blind_m)


def test_noise_has_the_configured_spread_and_is_seeded() -> None:
    mid = PARAMS.rear_axle_to_centre_m
    scene = users([(mid, 0.5 * PARAMS.width_m + 1.0 + 0.25, 0.25)])
    noisy = specs.proximity(noise_m=0.02)
    draws = np.array([np.nanmin(read(scene, params=noisy, seed=s)["left"])
                      for s in range(300)])
    # the minimum of the side's three transducers, one of which sees exactly 1.0 m
    assert draws.mean() == pytest.approx(1.0, abs=0.02)
    assert 0.005 < draws.std() < 0.03
    again = read(scene, params=noisy, seed=7)["left"]
    np.testing.assert_array_equal(again, read(scene, params=noisy, seed=7)["left"])
