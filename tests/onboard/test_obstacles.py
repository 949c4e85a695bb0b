"""Obstacle perception: clusters of non-reflective returns, tracked from scan to scan."""

import math

import numpy as np
import pytest

from cosim.messages import LadarScan
from cosim.onboard.localisation import PoseEstimate
from cosim.onboard.obstacles import (
    Cluster,
    ObstacleTracker,
    ScanPoints,
    TrackerConfig,
    clusters,
    obstacle_points,
)
from cosim.world.road_users import RoadUsers
from cosim.world.sensors.ladar import Ladar, TruePoles, build_scene
from tests import specs
from tests.world.sensors.test_ladar import users

PARAMS = specs.ladar(mount_x_m=2.0)
POSE = PoseEstimate(0.0, 0.0, 0.0, 0.0)
NO_POLES = TruePoles(np.zeros(0), np.zeros(0), np.zeros(0))


def scan_of(t: float, road_users: RoadUsers, seed: int) -> LadarScan:
    ladar = Ladar(PARAMS, np.random.default_rng(seed))
    return ladar.scan(t, 0.0, 0.0, 0.0, build_scene(0.0, 0.0, 25.0, NO_POLES, road_users))


def test_two_objects_give_two_clusters_where_they_stand() -> None:
    scan = scan_of(0.0, users([(10.0, 2.0, 0.24)], [(14.0, -3.0, math.pi / 2, 4.0, 1.8)]), 0)
    found = sorted(clusters(obstacle_points(scan, POSE, 2.0, 0.0)), key=lambda c: -c.points)
    assert sum(c.points for c in found[2:]) <= 3  # stray returns at the car's grazing ends
    found = sorted(found[:2], key=lambda c: c.y_m)
    car, person = found
    assert math.hypot(person.x_m - 10.0, person.y_m - 2.0) < 0.06
    assert person.radius_m == pytest.approx(0.24, abs=0.06)
    # a car broadside: its near side x = 14 - 0.9, across 4 m
    assert car.x_m == pytest.approx(13.1, abs=0.1)
    assert car.radius_m == pytest.approx(2.0, abs=0.3)
    # the car is also its outline: its near side every 0.5 m (or a little more, the
    # spacing of the returns), not a circle 2 m round its centre
    assert person.outline is None
    assert car.outline is not None
    ox, oy = car.x_m + car.outline[0], car.y_m + car.outline[1]
    assert np.median(np.abs(ox - 13.1)) < 0.05 and np.all(np.abs(ox - 13.1) < 0.35)
    assert oy.min() == pytest.approx(-5.0, abs=0.2) and oy.max() == pytest.approx(-1.0, abs=0.2)
    spacing = np.diff(np.sort(oy))
    assert spacing.min() > 0.35 and spacing.max() < 0.75
    assert 7 <= len(oy) <= 11


@pytest.mark.parametrize("car", [(14.0, 2.5, 0.0, 4.5, 1.8), (12.0, 1.9, 0.0, 4.5, 1.8)])
def test_a_car_seen_at_a_grazing_angle_is_one_object(car: tuple[float, ...]) -> None:
    """A car beside the path ahead, its side seen at 4-8 deg: the range steps by 0.35-0.5 m
    from beam to beam along it, as much as between two objects, but step after step (a
    ramp); it is one cluster, not eight single returns (the rule of the range jump alone
    cut it so, and its track was lost)."""
    found = clusters(obstacle_points(scan_of(0.0, users([], [car]), 0), POSE, 2.0, 0.0))
    big = max(found, key=lambda c: c.points)
    assert sum(c.points for c in found) - big.points <= 3  # stray returns at its far end
    assert big.radius_m > 1.5


def test_a_pedestrian_before_a_car_is_cut_from_it() -> None:
    """A pedestrian 0.6 m in front of a car broadside: one range jump, standing out from the
    steps on either side of it: two objects."""
    scan = scan_of(0.0, users([(12.3, -3.0, 0.24)], [(14.0, -3.0, math.pi / 2, 4.0, 1.8)]), 0)
    found = clusters(obstacle_points(scan, POSE, 2.0, 0.0))
    person = [c for c in found if math.hypot(c.x_m - 12.3, c.y_m + 3.0) < 0.15]
    assert len(person) == 1 and person[0].radius_m == pytest.approx(0.24, abs=0.06)


@pytest.mark.parametrize(("x", "y"), [(4.0, 0.0), (7.0, 1.5), (10.0, -3.0), (14.0, 4.0),
                                      (20.0, -2.0)])
def test_a_pedestrian_is_placed_at_its_centre_not_at_its_near_face(x: float,
                                                                    y: float) -> None:
    """The returns of a round body lie on its near side: their mean is set back by pi/4 of
    its radius, their spread narrowed, so the cluster is the body (a pedestrian passing
    0.5 m beside the vehicle is not read as 0.2 m nearer)."""
    scan = scan_of(0.0, users([(x, y, 0.24)]), 3)
    points = obstacle_points(scan, POSE, 2.0, 0.0)
    (person,) = clusters(points)
    # within 0.03-0.07 m (0.18-0.20 m for the returns' mean: the old estimate, when the
    # scanner's place is not known)
    assert math.hypot(person.x_m - x, person.y_m - y) < 0.08
    (mean,) = clusters(ScanPoints(points.t_s, points.x_m, points.y_m, points.range_m,
                                  points.beam))
    assert math.hypot(mean.x_m - x, mean.y_m - y) > 0.15
    # its extent a little short of the radius where the beams miss the tangents
    assert 0.15 <= person.radius_m <= 0.26


def test_the_velocity_of_a_walking_pedestrian_is_known_within_a_second() -> None:
    tracker = ObstacleTracker(TrackerConfig(mount_x_m=2.0, mount_y_m=0.0))
    speed = 1.39  # walking across from the right, 9 m ahead of the scanner
    obstacles = []
    for k in range(11):  # 10 Hz, 1 s
        t = 0.1 * k
        scan = scan_of(t, users([(11.0, -3.0 + speed * t, 0.24)]), k)
        obstacles = tracker.update(t, clusters(obstacle_points(scan, POSE, 2.0, 0.0)), POSE)
    (person,) = obstacles
    assert person.vx_mps == pytest.approx(0.0, abs=0.2)
    assert person.vy_mps == pytest.approx(speed, abs=0.2)
    assert person.hits == 11


def test_a_track_lost_for_a_few_scans_is_dropped_and_a_new_one_started() -> None:
    tracker = ObstacleTracker(TrackerConfig(mount_x_m=2.0, mount_y_m=0.0))
    standing = users([(8.0, 0.0, 0.24)])
    first = tracker.update(0.0, clusters(obstacle_points(scan_of(0.0, standing, 0), POSE, 2.0,
                                                         0.0)), POSE)
    for k in range(1, 8):
        tracker.update(0.1 * k, [], POSE)
    again = tracker.update(0.8, clusters(obstacle_points(scan_of(0.8, standing, 1), POSE,
                                                         2.0, 0.0)), POSE)
    assert [o.id for o in first] == [0]
    assert [o.id for o in again] == [1]


def test_a_track_gone_out_of_sight_beside_the_vehicle_is_kept_longer() -> None:
    # last seen 1 m behind the scanner (mounted 2 m ahead of M): by the vehicle's side, or 6 m
    # away from it; 1.4 s later the first is still tracked, the second long dropped
    for y, kept in ((1.0, True), (6.0, False)):
        tracker = ObstacleTracker(TrackerConfig(mount_x_m=2.0, mount_y_m=0.0))
        tracker.update(0.0, [Cluster(1.0, y, 0.24, 8)], POSE)
        for k in range(1, 15):
            tracks = tracker.update(0.1 * k, [], POSE)
        assert (len(tracks) == 1) is kept
        assert all(not t.seen for t in tracks)


def test_poles_are_not_obstacles() -> None:
    poles = TruePoles(np.array([9.0]), np.array([2.5]), np.array([0.025]))
    ladar = Ladar(PARAMS, np.random.default_rng(0))
    scan = ladar.scan(0.0, 0.0, 0.0, 0.0, build_scene(0.0, 0.0, 25.0, poles, users()))
    assert scan.reflective.any()
    assert clusters(obstacle_points(scan, POSE, 2.0, 0.0)) == []
