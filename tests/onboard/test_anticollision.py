"""The anticollision law: stopping-distance speed, corridor, moving obstacles, the stop."""

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from cosim.compile import vehicle_params
from cosim.footprints import Outline
from cosim.geometry import polyline_lengths
from cosim.messages import PathMessage, ProximityReading
from cosim.onboard.anticollision import (
    AnticollisionConfig,
    allowed_speed,
    clearance,
    nearest_echo,
    proximity_guard,
    stopping_deceleration,
)
from cosim.onboard.law import FREE as CLEAR
from cosim.onboard.laws import choose_law
from cosim.onboard.obstacles import Obstacle, ScanPoints
from cosim.scenario import CybercarSpec
from cosim.track import drive
from cosim.world.central import plan_path
from cosim.world.network import load_network
from cosim.world.road_users import RoadUsers
from tests.conftest import STRAIGHT_NET

CONFIG = AnticollisionConfig(enabled=True, law=choose_law("stop_in_corridor", {}),
                             outline=Outline(2.4, 1.2, 0.35), cruise_speed_mps=4.0,
                             max_braking_mps2=5.0, margin_m=0.4,
                             min_distance_m=1.5, reaction_time_s=0.3, braking_mps2=2.5,
                             range_m=20.0, prediction_s=3.0, restart_delay_s=1.0,
                             scan_timeout_s=0.35, proximity_groups=(), proximity_hold_m=0.4,
                             proximity_stop_m=0.25)


def straight(length: float = 100.0) -> PathMessage:
    x = np.linspace(0.0, length, int(length / 0.5) + 1)
    y = np.zeros_like(x)
    return PathMessage(0.0, polyline_lengths(x, y), x, y, np.zeros_like(x), np.zeros_like(x),
                       np.full_like(x, 4.0), False)


def obstacle(x: float, y: float, vx: float = 0.0, vy: float = 0.0, r: float = 0.25) -> Obstacle:
    return Obstacle(0, x, y, vx, vy, r, hits=10)


def points(*xy: tuple[float, float]) -> ScanPoints:
    a = np.array(xy, dtype=float).reshape(-1, 2)
    return ScanPoints(0.0, a[:, 0], a[:, 1], np.hypot(a[:, 0], a[:, 1]), np.arange(len(a)))


def test_the_stopping_distance_law() -> None:
    # v t_r + v^2 / (2 a) = d - d_min, solved for v
    for gap in (2.0, 5.0, 12.0, 20.0):
        v = allowed_speed(gap, CONFIG)
        assert v * 0.3 + v * v / (2 * 2.5) == pytest.approx(gap - 1.5)
    assert allowed_speed(1.5, CONFIG) == 0.0
    assert allowed_speed(0.2, CONFIG) == 0.0
    # the deceleration that stops 1.5 m short after the reaction time
    assert stopping_deceleration(10.0, 4.0, CONFIG) == pytest.approx(16 / (2 * (8.5 - 1.2)))
    assert stopping_deceleration(2.0, 4.0, CONFIG) == math.inf
    assert stopping_deceleration(2.0, 0.0, CONFIG) == 0.0


def test_only_returns_in_the_corridor_ahead_count() -> None:
    path = straight()
    # vehicle M at 10 m: its front at 12.05 m; corridor half-width 0.6 + 0.4 = 1.0 m
    inside = clearance(path, 10.0, [], points((20.0, 0.9), (20.3, 0.95)), CONFIG)
    assert inside.gap_m == pytest.approx(20.0 - 12.05, abs=0.01)
    assert inside.speed_mps == pytest.approx(allowed_speed(inside.gap_m, CONFIG), abs=0.01)
    assert clearance(path, 10.0, [], points((20.0, 1.1)), CONFIG) == CLEAR  # beside the lane
    assert clearance(path, 10.0, [], points((5.0, 0.0)), CONFIG) == CLEAR   # behind
    # by its side: a moving vehicle passes it, a standing one does not move off
    assert clearance(path, 10.0, [], points((11.0, 0.9)), CONFIG) == CLEAR
    beside = clearance(path, 10.0, [], points((11.0, 0.9)), CONFIG, standing=True)
    assert beside.gap_m == 0.0
    assert beside.speed_mps == 0.0
    assert clearance(path, 10.0, [], points((9.8, 0.9)), CONFIG, standing=True).gap_m == 0.0
    assert clearance(path, 10.0, [], points((9.8, 0.9)), CONFIG) == CLEAR
    assert clearance(path, 10.0, [], points((9.5, 0.9)), CONFIG, standing=True) == CLEAR
    assert clearance(path, 10.0, [], points((40.0, 0.0)), CONFIG) == CLEAR  # beyond 20 m
    nearest = clearance(path, 10.0, [], points((25.0, 0.0), (18.0, -0.5)), CONFIG)
    assert nearest.gap_m == pytest.approx(18.0 - 12.05, abs=0.01)
    # standing tracks do not count by themselves: their points do
    assert clearance(path, 10.0, [obstacle(20.0, 0.0)], None, CONFIG) == CLEAR


def test_a_pedestrian_about_to_step_onto_the_path_counts_before_it_is_on_it() -> None:
    path = straight()
    walking_in = obstacle(22.0, -3.0, vy=1.39)      # 3 m to the right, walking left
    walking_away = obstacle(22.0, -3.0, vy=-1.39)   # walking off
    assert clearance(path, 10.0, [walking_in], None, CONFIG).gap_m == pytest.approx(
        22.0 - 0.25 - 12.05, abs=0.05)
    assert clearance(path, 10.0, [walking_away], None, CONFIG) == CLEAR
    # the same track before its velocity is trusted does not count
    unsure = Obstacle(0, 22.0, -3.0, 0.0, 1.39, 0.25, hits=1)
    assert clearance(path, 10.0, [unsure], None, CONFIG) == CLEAR


def test_a_track_out_of_sight_beside_a_standing_vehicle_holds_it() -> None:
    path = straight()
    gone = Obstacle(0, 11.0, 1.0, 0.0, 0.0, 0.25, hits=10, seen=False)  # beside, unseen
    held = clearance(path, 10.0, [gone], None, CONFIG, standing=True)
    assert held.gap_m == 0.0 and held.obstacle_id == 0
    assert clearance(path, 10.0, [gone], None, CONFIG) == CLEAR  # moving: it is passed
    seen = Obstacle(0, 11.0, 1.0, 0.0, 0.0, 0.25, hits=10)  # its points speak for it
    assert clearance(path, 10.0, [seen], None, CONFIG, standing=True) == CLEAR


def test_the_corridor_runs_on_past_the_seam_of_a_loop() -> None:
    angle = np.linspace(0.0, 2 * math.pi, 253)
    x, y = 20 * np.cos(angle), 20 * np.sin(angle)
    path = PathMessage(0.0, polyline_lengths(x, y), x, y, angle + math.pi / 2,
                       np.full_like(x, 0.05), np.full_like(x, 3.0), True)
    lap = float(path.s_m[-1])
    ahead = 5.0  # a return on the circle 5 m past the seam
    c = clearance(path, lap - 6.0, [], points((20 * math.cos(ahead / 20),
                                               20 * math.sin(ahead / 20))), CONFIG)
    assert c.gap_m == pytest.approx(6.0 + ahead - 2.05, abs=0.1)


@pytest.mark.parametrize("cruise", [2.0, 4.0, 5.0])
def test_the_cybercar_stops_min_distance_short_of_a_standing_obstacle(cruise: float) -> None:
    """A car stands on the lane 80 m ahead: the cybercar stops 1.5 m +- 0.2 m short of it."""
    spec = CybercarSpec.model_validate({"id": "cc", "route": {"edges": ["road"]},
                                        "cruise_speed_mps": cruise})
    car_x, car_length = 80.0, 4.5  # the lane runs along y = -1.6
    users = replace(RoadUsers.empty(), vehicle_ids=("car",), vehicle_x_m=np.array([car_x]),
                    vehicle_y_m=np.array([-1.6]), vehicle_heading_rad=np.array([0.0]),
                    vehicle_length_m=np.array([car_length]), vehicle_width_m=np.array([1.8]),
                    vehicle_speed_mps=np.array([0.0]), vehicle_class=("passenger",))
    run = drive(spec, Path(STRAIGHT_NET), STRAIGHT_NET.parent / "poles.geojson", 70.0, 2,
                road_users=users)
    table = run.trajectory.to_pandas()
    final = table.iloc[-1]
    front = final.x + 2.05 * math.cos(final.heading)
    assert final.speed < 0.01
    assert (car_x - car_length / 2) - front == pytest.approx(1.5, abs=0.2)
    assert not table.emergency.any()
    decel = -np.diff(table.speed.to_numpy()) * 30.0
    assert decel.max() < 3.0  # a comfortable stop, not an emergency one


RING = ("front",) * 3 + ("left",) * 3 + ("right",) * 3 + ("rear",) * 3
RING_CONFIG = AnticollisionConfig(**{**{f: getattr(CONFIG, f) for f in CONFIG.__slots__},
                                     "proximity_groups": RING})


def echoes(**nearest: float) -> ProximityReading:
    ranges = np.full(len(RING), np.nan)
    for group, value in nearest.items():
        ranges[RING.index(group)] = value
    return ProximityReading(0.0, ranges)


def test_the_nearest_echo_ahead_or_beside_ignores_the_rear() -> None:
    assert nearest_echo(echoes(left=0.7, front=1.1), RING_CONFIG) == pytest.approx(0.7)
    assert nearest_echo(echoes(rear=0.2), RING_CONFIG) == math.inf
    assert nearest_echo(None, RING_CONFIG) == math.inf
    assert nearest_echo(echoes(left=0.2), CONFIG) == math.inf  # no ring fitted


def test_the_ring_holds_a_standing_vehicle_and_stops_a_moving_one() -> None:
    free = CLEAR
    hold, stop = RING_CONFIG.proximity_hold_m, RING_CONFIG.proximity_stop_m
    between = 0.5 * (hold + stop)
    for group in ("front", "left", "right"):
        assert proximity_guard(free, echoes(**{group: between}), 0.0, RING_CONFIG
                               ).speed_mps == 0.0
    assert proximity_guard(free, echoes(rear=0.5 * stop), 0.0, RING_CONFIG) is free
    assert proximity_guard(free, echoes(left=hold + 0.01), 0.0, RING_CONFIG) is free
    # moving: passing by something is fine, nearing something ahead is not
    assert proximity_guard(free, echoes(front=between), 1.0, RING_CONFIG) is free
    assert proximity_guard(free, echoes(left=0.5 * stop), 1.0, RING_CONFIG) is free
    stopped = proximity_guard(free, echoes(front=0.5 * stop), 1.0, RING_CONFIG)
    assert stopped.speed_mps == 0.0 and stopped.gap_m == 0.0
    # gap zero at speed: beyond the planned braking, the emergency brake
    assert stopping_deceleration(stopped.gap_m, 1.0, RING_CONFIG) == math.inf
    assert proximity_guard(free, None, 0.0, RING_CONFIG) is free


@pytest.mark.parametrize("ring", [True, False])
def test_a_pedestrian_beside_the_standing_cybercar_keeps_it_standing(ring: bool) -> None:
    """A pedestrian 0.3 m off the cybercar's left side, behind the scanner: only the ring
    sees it. With the ring the cybercar stays put; without, it drives off (into it)."""
    spec = CybercarSpec.model_validate({"id": "cc", "route": {"edges": ["road"]},
                                        "sensors": {"proximity": {"enabled": ring}}})
    start = plan_path(spec, load_network(STRAIGHT_NET)).message
    x0, y0 = float(start.x_m[0]), float(start.y_m[0])  # heading east, along the lane
    params = vehicle_params(spec.vehicle)
    side = 0.5 * params.width_m + 0.3 + 0.25
    users = replace(RoadUsers.empty(), person_ids=("walker",),
                    person_x_m=np.array([x0 + params.rear_axle_to_centre_m]),
                    person_y_m=np.array([y0 + side]), person_heading_rad=np.zeros(1),
                    person_radius_m=np.array([0.25]), person_speed_mps=np.zeros(1))
    run = drive(spec, Path(STRAIGHT_NET), STRAIGHT_NET.parent / "poles.geojson", 20.0, 3,
                road_users=users)
    travelled = float(run.trajectory.column("odometer")[-1].as_py())
    if ring:
        assert travelled < 0.05
    else:
        assert travelled > 10.0
