"""Injected faults: each changes what it says it changes, and nothing else."""

import dataclasses
import math

import numpy as np
import pytest
from pydantic import TypeAdapter, ValidationError

from cosim.clock import Clock
from cosim.compile import body_config, gps_params, gyro_params
from cosim.scenario import CybercarSpec, Fault
from cosim.world.faults import NO_FAULTS, poles_in_the_world, sensor_faults
from cosim.world.physics import VehicleState
from cosim.world.sensors import sensor_rng
from cosim.world.sensors.gps import Gps
from cosim.world.sensors.gyro import Gyro
from cosim.world.sensors.ladar import TruePoles
from cosim.world.vehicle import CybercarBody
from tests import specs

FAULTS = TypeAdapter(list[Fault])


def faults(*items: dict) -> list:
    return FAULTS.validate_python(list(items))


def test_faults_apply_to_the_named_cybercar_or_to_all() -> None:
    given = faults({"type": "ladar_dropout", "cybercar": "a", "window": {"start_s": 1,
                                                                        "end_s": 2}},
                   {"type": "gyro_stuck", "window": {"start_s": 5, "end_s": 9}})
    a, b = sensor_faults(given, "a"), sensor_faults(given, "b")
    assert a.ladar_dropouts_s == ((1.0, 2.0),) and b.ladar_dropouts_s == ()
    assert a.gyro_stuck_s == b.gyro_stuck_s == ((5.0, 9.0),)
    assert sensor_faults([], "a") == NO_FAULTS


def test_a_gps_outage_needs_a_window_or_a_zone() -> None:
    with pytest.raises(ValidationError, match="either window or zone"):
        faults({"type": "gps_outage"})


def test_multipath_moves_every_fix_of_its_window_by_the_jump() -> None:
    multipath = sensor_faults(faults({"type": "gps_multipath", "window": {"start_s": 10,
                                                                           "end_s": 20},
                                      "jump_m": 15.0, "direction_deg": 90.0}), "cc")
    clean = Gps(gps_params(specs.cybercar()), np.random.default_rng(4))
    faulty = Gps(gps_params(specs.cybercar(), multipath), np.random.default_rng(4))
    for t in range(30):
        clean.measure(float(t), 100.0, 50.0)
        faulty.measure(float(t), 100.0, 50.0)
        a, b = clean.deliver(float(t)), faulty.deliver(float(t))
        assert len(a) == len(b) == 1
        dx, dy = b[0].x_m - a[0].x_m, b[0].y_m - a[0].y_m
        expected = (0.0, 15.0) if 10 <= t < 20 else (0.0, 0.0)
        assert (dx, dy) == pytest.approx(expected, abs=1e-9)


def test_a_stuck_gyro_repeats_its_last_reading_then_recovers() -> None:
    stuck_1_2 = sensor_faults(faults({"type": "gyro_stuck",
                                      "window": {"start_s": 1.0, "end_s": 2.0}}), "cc")
    assert stuck_1_2.gyro_stuck_s == ((1.0, 2.0),)
    clean = Gyro(gyro_params(specs.cybercar()), 1 / 30, np.random.default_rng(2))
    stuck = Gyro(gyro_params(specs.cybercar(), stuck_1_2), 1 / 30, np.random.default_rng(2))
    values = []
    for k in range(90):
        t = k / 30
        rate = 0.2 * math.sin(t)
        c, s = clean.read(t, rate).rate_radps, stuck.read(t, rate).rate_radps
        values.append((t, c, s))
    before = [s for t, _, s in values if t < 1.0][-1]
    assert all(s == before for t, _, s in values if 1.0 <= t < 2.0)
    # the same draws were taken: after the window the two gyros agree again
    assert all(c == s for t, c, s in values if t >= 2.0)
    assert all(c == s for t, c, s in values if t < 1.0)


def test_a_ladar_dropout_delivers_no_scan_in_its_window() -> None:
    from cosim.world.road_users import RoadUsers
    from cosim.world.sensors.ladar import ScanScene, build_scene

    spec = CybercarSpec.model_validate({"id": "cc", "route": {"edges": ["a"]}})
    dropout = sensor_faults(faults({"type": "ladar_dropout",
                                    "window": {"start_s": 1.0, "end_s": 2.0}}), "cc")
    body = CybercarBody(body_config(spec, dropout), VehicleState(0.0, 0.0, 0.0), 1,
                        Clock.for_step(0.1))
    scene: ScanScene = build_scene(0.0, 0.0, 25.0, TruePoles(np.zeros(0), np.zeros(0),
                                                               np.zeros(0)), RoadUsers.empty())
    scans = {}
    for tick in range(0, 90, 3):
        t = tick / 30
        kinds = [type(m).__name__ for m in body.sense(tick, t, lambda: scene)]
        scans[round(t, 3)] = "LadarScan" in kinds
    assert not any(seen for t, seen in scans.items() if 1.0 <= t < 2.0)
    assert all(seen for t, seen in scans.items() if t < 1.0 or t >= 2.0)


def poles(n: int) -> TruePoles:
    return TruePoles(np.arange(n, dtype=float) * 50.0, np.zeros(n), np.full(n, 0.025))


def test_missing_poles_are_a_seeded_fraction_of_the_layout() -> None:
    layout = poles(322)
    given = faults({"type": "poles_missing", "fraction": 0.2})
    world = poles_in_the_world(layout, given, seed=3)
    assert len(world.x_m) == 322 - 64
    assert set(world.x_m.tolist()) <= set(layout.x_m.tolist())
    again = poles_in_the_world(layout, given, seed=3)
    assert np.array_equal(world.x_m, again.x_m)
    other = poles_in_the_world(layout, given, seed=4)
    assert not np.array_equal(world.x_m, other.x_m)


def test_moved_poles_stand_their_distance_away() -> None:
    layout = poles(100)
    world = poles_in_the_world(layout, faults({"type": "poles_moved", "fraction": 0.3,
                                               "distance_m": 2.0}), seed=1)
    moved = np.hypot(world.x_m - layout.x_m, world.y_m - layout.y_m)
    assert int((moved > 1e-9).sum()) == 30
    assert moved[moved > 1e-9] == pytest.approx(2.0)


def test_sensor_streams_of_the_world_are_their_own() -> None:
    # the poles' faults draw from their own stream, not from any cybercar's
    assert sensor_rng(1, "world", "poles").random() != sensor_rng(1, "world", "gps").random()


def test_encoder_slip_adds_counts_only_on_the_wet_patch() -> None:
    spec = CybercarSpec.model_validate({"id": "cc", "route": {"edges": ["a"]}})
    wet = sensor_faults(faults({"type": "encoder_slip", "zone": {"x_m": 0.0, "y_m": 0.0,
                                                                  "radius_m": 5.0},
                                "slip": 0.1}), "cc")
    assert wet.slip(1.0, 1.0) == 0.1 and wet.slip(10.0, 0.0) == 0.0
    from cosim.messages import ActuatorCommand

    counts = {}
    for name, f in (("dry", NO_FAULTS), ("wet", wet)):
        body = CybercarBody(body_config(spec, f), VehicleState(-2.0, 0.0, 0.0, 2.0), 1,
                            Clock.for_step(0.1))
        for _ in range(30):  # 1 s at 2 m/s, all on the patch
            body.actuate(ActuatorCommand(0.0, 0.0, 0.0))
        counts[name] = body.encoder.read(1.0).count
    assert counts["wet"] == pytest.approx(1.1 * counts["dry"], rel=0.01)


def test_spurious_reflectors_stand_beside_the_paths_and_not_in_the_layout() -> None:
    from cosim.messages import PathMessage

    s = np.linspace(0.0, 1000.0, 2001)
    zero = np.zeros_like(s)
    path = PathMessage(0.0, s, s.copy(), zero, zero, zero, np.full_like(s, 4.0), False)
    layout = poles(3)
    world = poles_in_the_world(layout, faults({"type": "spurious_reflectors", "per_km": 5,
                                               "offset_m": 2.0}), seed=1, paths=(path,))
    extra = len(world.x_m) - 3
    assert extra == 5
    assert np.abs(world.y_m[3:]) == pytest.approx(2.0)
    assert np.all((world.x_m[3:] >= 0.0) & (world.x_m[3:] <= 1000.0))


def test_poles_missing_in_a_zone_are_all_those_inside_it() -> None:
    layout = poles(20)  # x = 0, 50, ..., 950
    world = poles_in_the_world(layout, faults({
        "type": "poles_missing", "zone": {"x_m": 500.0, "y_m": 0.0, "radius_m": 120.0}}),
        seed=1)
    assert sorted(set(layout.x_m.tolist()) - set(world.x_m.tolist())) == [
        400.0, 450.0, 500.0, 550.0, 600.0]
    half = poles_in_the_world(layout, faults({
        "type": "poles_missing", "fraction": 0.4,
        "zone": {"x_m": 500.0, "y_m": 0.0, "radius_m": 120.0}}), seed=1)
    gone = set(layout.x_m.tolist()) - set(half.x_m.tolist())
    assert len(gone) == 2 and gone <= {400.0, 450.0, 500.0, 550.0, 600.0}


def test_reflective_jackets_are_worn_by_a_seeded_fraction_of_the_pedestrians() -> None:
    given = faults({"type": "reflective_jackets", "fraction": 0.2})
    ids = [f"ped{k}" for k in range(20_000)]
    wearing = [sensor_faults(given, "cc", seed=7).wears_jacket(p) for p in ids]
    assert abs(np.mean(wearing) - 0.2) < 0.01
    # the same pedestrians for every cybercar and every run of the seed, others for others
    assert wearing == [sensor_faults(given, "other", seed=7).wears_jacket(p) for p in ids]
    other_seed = [sensor_faults(given, "cc", seed=8).wears_jacket(p) for p in ids]
    assert np.mean(np.array(wearing) != np.array(other_seed)) > 0.2
    assert not any(NO_FAULTS.wears_jacket(p) for p in ids[:100])


def test_the_scanner_sees_a_reflective_jacket_as_it_sees_a_pole() -> None:
    from cosim.agent import EMPTY_ROAD
    from cosim.world.sensors.ladar import Ladar, build_scene

    people = dataclasses.replace(
        EMPTY_ROAD, person_ids=("a", "b"), person_x_m=np.array([8.0, 8.0]),
        person_y_m=np.array([2.0, -2.0]), person_heading_rad=np.zeros(2),
        person_radius_m=np.array([0.25, 0.25]), person_speed_mps=np.zeros(2))
    pole = TruePoles(np.array([8.0]), np.array([6.0]), np.array([0.025]))
    scene = build_scene(0.0, 0.0, 30.0, pole, people, np.array([True, False]))
    assert scene.reflective.tolist() == [True, True, False]
    ladar = Ladar(specs.ladar(mount_x_m=0.0), np.random.default_rng(1))
    scan = ladar.scan(0.0, 0.0, 0.0, 0.0, scene)
    bearings = scan.angle_min_rad + scan.angle_step_rad * np.flatnonzero(scan.reflective)
    # returns from the pole (36.9 deg) and from the jacket of a (14.0 deg), not from b
    assert np.degrees(bearings).min() > 10.0
    assert np.any(np.abs(np.degrees(bearings) - 14.0) < 2.0)
    assert np.any(np.abs(np.degrees(bearings) - 36.9) < 1.0)
