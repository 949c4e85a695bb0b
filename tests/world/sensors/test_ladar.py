"""The ray-cast laser scanner: exact distances, occlusion, and the pole detection limit."""

import math

import numpy as np
import pytest

from cosim.geometry import rectangle_corners
from cosim.world.raycast import NO_HIT, Scene, cast
from cosim.world.road_users import RoadUsers
from cosim.world.sensors.ladar import Ladar, LadarParams, TruePoles, build_scene
from tests import specs

EXACT = specs.ladar(range_noise_m=0.0, range_resolution_m=0.0, mount_x_m=0.0)


def users(persons: list[tuple[float, float, float]] = (),
          vehicles: list[tuple[float, float, float, float, float]] = ()) -> RoadUsers:
    p = np.array(persons, dtype=float).reshape(-1, 3)
    v = np.array(vehicles, dtype=float).reshape(-1, 5)
    return RoadUsers(vehicle_ids=tuple(f"v{i}" for i in range(len(v))), vehicle_x_m=v[:, 0],
                     vehicle_y_m=v[:, 1], vehicle_heading_rad=v[:, 2],
                     vehicle_length_m=v[:, 3], vehicle_width_m=v[:, 4],
                     vehicle_speed_mps=np.zeros(len(v)),
                     vehicle_class=tuple("passenger" for _ in v),
                     person_ids=tuple(f"p{i}" for i in range(len(p))), person_x_m=p[:, 0],
                     person_y_m=p[:, 1], person_heading_rad=np.zeros(len(p)),
                     person_radius_m=p[:, 2], person_speed_mps=np.zeros(len(p)))


def poles(*xy: tuple[float, float], radius: float = 0.025) -> TruePoles:
    a = np.array(xy, dtype=float).reshape(-1, 2)
    return TruePoles(a[:, 0], a[:, 1], np.full(len(a), radius))


def scan(params: LadarParams, pose: tuple[float, float, float], true_poles: TruePoles,
         road_users: RoadUsers, seed: int = 0):
    ladar = Ladar(params, np.random.default_rng(seed))
    scene = build_scene(pose[0], pose[1], params.max_range_m + 5.0, true_poles, road_users)
    return ladar.scan(0.0, *pose, scene)


def test_beam_layout() -> None:
    s = scan(EXACT, (0.0, 0.0, 0.0), poles(), users())
    assert len(s.ranges_m) == 721
    assert s.bearings_rad[0] == pytest.approx(-math.pi / 2)
    assert s.bearings_rad[-1] == pytest.approx(math.pi / 2)
    assert np.isnan(s.ranges_m).all()


def test_distance_to_a_circle_within_a_millimetre() -> None:
    # a pedestrian of radius 0.3 m, 8 m straight ahead of a scanner heading north-east
    h = math.radians(45.0)
    centre = (8.0 * math.cos(h), 8.0 * math.sin(h))
    s = scan(EXACT, (0.0, 0.0, h), poles(), users([(*centre, 0.3)]))
    centre_beam = int(np.argmin(np.abs(s.bearings_rad)))
    assert s.ranges_m[centre_beam] == pytest.approx(7.7, abs=1e-3)
    # an oblique beam: the chord geometry gives the exact distance
    k = centre_beam + 4
    a = s.bearings_rad[k]
    expected = 8.0 * math.cos(a) - math.sqrt(0.3**2 - (8.0 * math.sin(a)) ** 2)
    assert s.ranges_m[k] == pytest.approx(expected, abs=1e-3)
    assert not s.reflective[centre_beam]


def test_distance_to_a_rectangle_within_a_millimetre() -> None:
    # a car 4 m x 1.8 m centred 10 m ahead, broadside: its near side is at 10 - 0.9 m
    s = scan(EXACT, (0.0, 0.0, 0.0), poles(), users(vehicles=[(10.0, 0.0, math.pi / 2, 4.0,
                                                                1.8)]))
    ahead = int(np.argmin(np.abs(s.bearings_rad)))
    assert s.ranges_m[ahead] == pytest.approx(9.1, abs=1e-3)
    k = ahead + 20  # 5 deg to the left still meets the near side
    assert s.ranges_m[k] == pytest.approx(9.1 / math.cos(s.bearings_rad[k]), abs=1e-3)
    hits = ~np.isnan(s.ranges_m)
    # the side spans +-2 m at 9.1 m: +-12.4 deg
    assert math.degrees(np.abs(s.bearings_rad[hits]).max()) == pytest.approx(
        math.degrees(math.atan(2.0 / 9.1)), abs=0.3)


def test_the_nearest_object_occludes_the_rest() -> None:
    true_poles = poles((10.0, 0.0))
    alone = scan(EXACT, (0.0, 0.0, 0.0), true_poles, users())
    ahead = int(np.argmin(np.abs(alone.bearings_rad)))
    assert alone.ranges_m[ahead] == pytest.approx(9.975, abs=1e-3)
    assert alone.reflective[ahead]
    hidden = scan(EXACT, (0.0, 0.0, 0.0), true_poles, users([(5.0, 0.0, 0.25)]))
    assert hidden.ranges_m[ahead] == pytest.approx(4.75, abs=1e-3)
    assert not hidden.reflective.any()


def test_a_pole_behind_the_scanner_or_out_of_range_is_not_seen() -> None:
    s = scan(EXACT, (0.0, 0.0, 0.0), poles((-5.0, 0.0), (25.0, 0.0)), users())
    assert np.isnan(s.ranges_m).all()


def test_the_scanner_is_mounted_ahead_of_the_rear_axle() -> None:
    params = specs.ladar(range_noise_m=0.0, range_resolution_m=0.0, mount_x_m=2.0)
    s = scan(params, (0.0, 0.0, 0.0), poles((10.0, 0.0)), users())
    ahead = int(np.argmin(np.abs(s.bearings_rad)))
    assert s.ranges_m[ahead] == pytest.approx(8.0 - 0.025, abs=1e-3)


def pole_hit_at(range_m: float, offset_fraction: float) -> bool:
    """Is a 5 cm pole at `range_m` hit when it sits `offset_fraction` of a beam step off a beam?"""
    step = math.radians(0.25)
    a = offset_fraction * step
    s = scan(EXACT, (0.0, 0.0, 0.0), poles((range_m * math.cos(a), range_m * math.sin(a))),
             users())
    return bool(s.reflective.any())


@pytest.mark.parametrize("range_m", [2.0, 6.0, 10.0, 11.0, 11.4])
def test_a_pole_is_hit_at_every_bearing_offset_up_to_11_4_m(range_m: float) -> None:
    assert all(pole_hit_at(range_m, f) for f in np.linspace(0.0, 1.0, 41))


@pytest.mark.parametrize("range_m", [11.6, 12.5, 15.0])
def test_a_pole_can_fall_between_two_beams_beyond_11_5_m(range_m: float) -> None:
    assert not pole_hit_at(range_m, 0.5)   # half-way between two beams
    assert pole_hit_at(range_m, 0.0)       # still seen when it lies on a beam


def test_the_limit_is_where_beam_spacing_equals_the_pole_diameter() -> None:
    limit = 0.025 / math.sin(math.radians(0.125))
    assert limit == pytest.approx(11.46, abs=0.01)
    assert pole_hit_at(limit - 0.01, 0.5)
    assert not pole_hit_at(limit + 0.01, 0.5)


def test_range_noise_and_quantisation() -> None:
    params = specs.ladar(mount_x_m=0.0)
    wall = users(vehicles=[(10.0, 0.0, math.pi / 2, 40.0, 0.2)])
    ranges = np.concatenate([scan(params, (0.0, 0.0, 0.0), poles(), wall, seed)
                             .ranges_m for seed in range(20)])
    ranges = ranges[~np.isnan(ranges)]
    steps = ranges / 0.0039
    assert np.allclose(steps, np.round(steps), atol=1e-6)
    ahead = scan(params, (0.0, 0.0, 0.0), poles(), wall, 0)
    centre = int(np.argmin(np.abs(ahead.bearings_rad)))
    errors = [scan(params, (0.0, 0.0, 0.0), poles(), wall, seed).ranges_m[centre] - 9.9
              for seed in range(400)]
    assert np.std(errors) == pytest.approx(math.sqrt(0.02**2 + 0.0039**2 / 12), rel=0.1)
    assert abs(np.mean(errors)) < 0.004


def test_cast_reports_the_owner_of_each_hit() -> None:
    # a circle straight up and a segment across the way east, which hides a circle behind it
    scene = Scene(np.array([0.0, 5.0]), np.array([5.0, 0.0]), np.array([0.5, 0.5]),
                  np.array([7, 8]), np.array([3.0]), np.array([-1.0]), np.array([3.0]),
                  np.array([1.0]), np.array([2]))
    ranges, owner = cast(0.0, 0.0, np.array([0.0, math.pi / 2, math.pi]), scene, 20.0)
    assert ranges[0] == pytest.approx(3.0)
    assert ranges[1] == pytest.approx(4.5)
    assert owner.tolist() == [2, 7, NO_HIT]
    assert np.isnan(ranges[2])


@pytest.mark.parametrize("seed", range(3))
def test_the_scene_holds_the_poles_in_reach_then_the_persons_then_the_vehicles_sides(
        seed: int) -> None:
    rng = np.random.default_rng(seed)
    for k in range(50):
        n_poles, n_persons, n_vehicles = rng.integers(0, 30), rng.integers(0, 12), k % 6
        true_poles = TruePoles(rng.uniform(-40, 40, n_poles), rng.uniform(-40, 40, n_poles),
                               rng.uniform(0.02, 0.1, n_poles))
        persons = rng.uniform([-20, -20, 0.2], [20, 20, 0.4], (n_persons, 3))
        vehicles = rng.uniform([-20, -20, -4, 3, 1.5], [20, 20, 4, 6, 2.2], (n_vehicles, 5))
        around = users([tuple(p) for p in persons], [tuple(v) for v in vehicles])
        jackets = rng.random(n_persons) < 0.5
        seen = build_scene(1.0, -2.0, 25.0, true_poles, around, jackets)
        s = seen.scene
        kept = np.flatnonzero(np.hypot(true_poles.x_m - 1.0, true_poles.y_m + 2.0) <= 25.0)
        assert np.array_equal(s.circle_x, np.concatenate([true_poles.x_m[kept], persons[:, 0]]))
        assert np.array_equal(s.circle_y, np.concatenate([true_poles.y_m[kept], persons[:, 1]]))
        assert np.array_equal(s.circle_r, np.concatenate([true_poles.radius_m[kept],
                                                          persons[:, 2]]))
        assert np.array_equal(s.circle_owner, np.arange(len(kept) + n_persons))
        # each vehicle's four sides, corner k to corner k + 1 of its rectangle
        corners = rectangle_corners(vehicles[:, 0], vehicles[:, 1], vehicles[:, 2],
                                    vehicles[:, 3], vehicles[:, 4]).reshape(-1, 4, 2)
        ends = np.roll(corners, -1, axis=1)
        assert np.allclose(s.segment_ax, corners[:, :, 0].ravel(), rtol=0, atol=1e-12)
        assert np.allclose(s.segment_ay, corners[:, :, 1].ravel(), rtol=0, atol=1e-12)
        assert np.allclose(s.segment_bx, ends[:, :, 0].ravel(), rtol=0, atol=1e-12)
        assert np.allclose(s.segment_by, ends[:, :, 1].ravel(), rtol=0, atol=1e-12)
        assert np.array_equal(s.segment_owner,
                              len(kept) + n_persons + np.repeat(np.arange(n_vehicles), 4))
        assert np.array_equal(seen.reflective, np.concatenate(
            [np.ones(len(kept), bool), jackets, np.zeros(n_vehicles, bool)]))
