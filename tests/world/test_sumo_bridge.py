"""The SUMO bridge: poses written and read back, and SUMO's traffic reacting to cybercars
(SUMO-backed)."""

import math
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from cosim.compile import vehicle_params
from cosim.geometry import rectangle_corners, rectangles_overlap
from cosim.scenario import CybercarSpec, VehicleSpec
from cosim.world.central import PathFollower, plan_path
from cosim.world.network import load_network
from cosim.world.sumo_bridge import SumoBridge
from tests.conftest import TINY_NET

PARAMS = vehicle_params(VehicleSpec())


@pytest.fixture
def bridge(tmp_path: Path) -> Iterator[SumoBridge]:
    sumo = SumoBridge()
    sumo.start(TINY_NET, [], step_length_s=0.1, seed=1, log_file=tmp_path / "sumo.log")
    yield sumo
    sumo.close()


@pytest.mark.parametrize(("x", "y", "heading_deg"), [
    (150.0, 198.4, 0.0),      # on the eastbound lane of the main road
    (150.0, 198.1, 4.0),      # 30 cm off the lane centre, slanted
    (240.0, 201.6, 180.0),    # westbound
    (198.4, 150.0, 90.0),     # northbound on s2c
])
def test_a_cybercar_is_reported_where_it_was_put(bridge: SumoBridge, x: float, y: float,
                                                 heading_deg: float) -> None:
    heading = math.radians(heading_deg)
    route = {0.0: ["w2c"], 4.0: ["w2c"], 180.0: ["e2c"], 90.0: ["s2c"]}[heading_deg]
    bridge.insert("cc", route, x, y, heading, 0.0, PARAMS, 30.0)
    for k in range(5):
        bridge.place("cc", x + 0.2 * k * math.cos(heading), y + 0.2 * k * math.sin(heading),
                     heading, 2.0)
        bridge.step()
        rx, ry, rh, _ = bridge.reported_pose("cc")
        assert math.hypot(rx - (x + 0.2 * k * math.cos(heading)),
                          ry - (y + 0.2 * k * math.sin(heading))) < 0.01
        assert abs(math.degrees(math.remainder(rh - heading, 2 * math.pi))) < 0.1


def test_a_cybercar_far_off_its_lane_is_still_put_where_it_is(bridge: SumoBridge) -> None:
    # 9 m beside the eastbound lane: beyond the near lane search, found by the wide one
    bridge.insert("cc", ["w2c"], 150.0, 198.4, 0.0, 0.0, PARAMS, 30.0)
    bridge.step()
    bridge.place("cc", 150.0, 189.4, 0.0, 1.0)
    bridge.step()
    rx, ry, _, _ = bridge.reported_pose("cc")
    assert math.hypot(rx - 150.0, ry - 189.4) < 0.01


def planned_follower(*edges: str) -> PathFollower:
    """The path of a cybercar along `edges` of the tiny network, followed from its start."""
    spec = CybercarSpec.model_validate({"id": "cc", "route": {"edges": list(edges)}})
    return PathFollower(plan_path(spec, load_network(TINY_NET)))


def test_poses_through_a_junction_are_reported_on_the_right_internal_lane(
        bridge: SumoBridge) -> None:
    follower = planned_follower("s2c", "c2e")
    planned = follower.path
    path = planned.message
    bridge.insert("cc", follower.remaining_route(), float(path.x_m[0]), float(path.y_m[0]),
                  float(path.heading_rad[0]), 0.0, PARAMS, 30.0)
    internal_seen = set()
    for i in range(0, len(path.s_m), 4):
        x, y, h = float(path.x_m[i]), float(path.y_m[i]), float(path.heading_rad[i])
        follower.update(x, y)
        bridge.place("cc", x, y, h, 3.0, follower.lane_id)
        bridge.keep_route("cc", follower.remaining_route())
        bridge.step()
        rx, ry, rh, lane = bridge.reported_pose("cc")
        assert math.hypot(rx - x, ry - y) < 0.01
        assert abs(math.degrees(math.remainder(rh - h, 2 * math.pi))) < 0.1
        if lane.startswith(":C"):
            internal_seen.add(lane)
    # the front bumper went through the right-turn lane of C only
    assert internal_seen
    turn_lanes = {ln for ln in planned.lane_ids if ln.startswith(":C")}
    assert internal_seen <= turn_lanes
    assert bridge.route_of("cc")[-1] == "c2e"


def footprint_gap(bridge: SumoBridge, vehicle: str, x: float, y: float, heading: float
                  ) -> tuple[bool, float]:
    """(overlap, distance between centres) of a SUMO vehicle and the cybercar at (x, y)."""
    cx, cy, h, _, length = bridge.vehicle_footprint(vehicle)
    car = rectangle_corners(np.array([cx]), np.array([cy]), np.array([h]), np.array([length]),
                            np.array([1.8]))
    c = PARAMS.rear_axle_to_centre_m
    ours = rectangle_corners(np.array([x + c * math.cos(heading)]),
                             np.array([y + c * math.sin(heading)]), np.array([heading]),
                             np.array([PARAMS.length_m]), np.array([PARAMS.width_m]))[0]
    return bool(rectangles_overlap(ours, car)[0]), math.hypot(cx - x, cy - y)


def test_a_sumo_car_following_a_cybercar_that_stops_stops_behind_it(
        bridge: SumoBridge) -> None:
    # the cybercar drives east at 4 m/s from x = 150 and brakes at 1 m/s2 to stop 7.8 m further
    x, v, heading = 150.0, 4.0, 0.0
    bridge.insert("cc", ["w2c", "c2e", "e2x"], x, 198.4, heading, v, PARAMS, 30.0)
    bridge.add_vehicle("car", ["w2c", "c2e", "e2x"], depart_pos_m=5.0, depart_speed_mps=13.0)
    speeds = []
    gaps = []
    for _ in range(300):
        v = max(v - 0.1, 0.0)
        x += v * 0.1
        bridge.place("cc", x, 198.4, heading, v)
        bridge.step()
        overlap, _ = footprint_gap(bridge, "car", x, 198.4, heading)
        assert not overlap
        car_x, _, _, car_speed, length = bridge.vehicle_footprint("car")
        gaps.append((x - PARAMS.rear_overhang_m) - (car_x + 0.5 * length))
        speeds.append(car_speed)
    assert x == pytest.approx(150.0 + 0.1 * sum(0.1 * k for k in range(40)))
    assert speeds[-1] == 0.0
    assert min(gaps) > 2.0
    assert gaps[-1] == pytest.approx(2.5, abs=0.2)  # queued at SUMO's default minGap


def test_a_sumo_car_does_not_drive_through_a_cybercar_standing_in_a_junction(
        bridge: SumoBridge) -> None:
    follower = planned_follower("s2c", "c2n")
    path = follower.path.message
    # the pose where M stands in the middle of the crossroads, on the main road's lanes
    i = int(np.argmin(np.hypot(path.x_m - 198.5, path.y_m - 198.0)))
    x, y, h = float(path.x_m[i]), float(path.y_m[i]), float(path.heading_rad[i])
    follower.update(x, y)
    bridge.insert("cc", follower.remaining_route(), x, y, h, 0.0, PARAMS, 30.0)
    bridge.add_vehicle("car", ["w2c", "c2e", "e2x"], depart_pos_m=20.0, depart_speed_mps=13.0)
    passed = False
    for _ in range(200):
        bridge.place("cc", x, y, h, 0.0, follower.lane_id)
        bridge.step()
        overlap, _ = footprint_gap(bridge, "car", x, y, h)
        assert not overlap
        car_x, _, _, car_speed, _ = bridge.vehicle_footprint("car")
        passed = passed or car_x > 200.0
    assert not passed
    assert car_speed == 0.0
    # once the cybercar has left the junction, the car goes on
    bridge.remove("cc")
    for _ in range(100):
        bridge.step()
    assert "car" not in bridge.vehicle_ids() or bridge.vehicle_footprint("car")[0] > 200.0


def test_a_removed_cybercar_is_gone_and_others_carry_on(bridge: SumoBridge) -> None:
    bridge.insert("cc", ["w2c"], 150.0, 198.4, 0.0, 0.0, PARAMS, 30.0)
    bridge.insert("cc2", ["e2c"], 250.0, 201.6, math.pi, 0.0, PARAMS, 30.0)
    bridge.step()
    assert {"cc", "cc2"} <= set(bridge.vehicle_ids())
    bridge.remove("cc")
    for _ in range(3):
        bridge.place("cc2", 250.0, 201.6, math.pi, 0.0)
        bridge.step()
    assert "cc" not in bridge.vehicle_ids()
    assert "cc2" in bridge.vehicle_ids()
    bridge.remove("cc")  # idempotent


def test_sumo_is_told_that_only_an_overlap_is_a_collision(bridge: SumoBridge) -> None:
    options = bridge.api.simulation.getOption
    assert options("collision.mingap-factor") == "0"
    assert options("collision.action") == "warn"
    assert options("collision.check-junctions") == "true"


def behind(bridge: SumoBridge, follower: str, leader: str, gap_m: float) -> None:
    """Put `follower` on w2c `gap_m` behind the rear of `leader`."""
    api = bridge.api
    rear = api.vehicle.getLanePosition(leader) - api.vehicle.getLength(leader)
    api.vehicle.moveTo(follower, "w2c_1", rear - gap_m)


def test_collisions_among_sumos_own_road_users_are_counted_once_each(
        bridge: SumoBridge) -> None:
    api = bridge.api
    bridge.add_vehicle("lead", ["w2c", "c2e"], depart_pos_m=50.0)
    bridge.add_vehicle("follow", ["w2c", "c2e"], depart_pos_m=5.0)
    bridge.step()
    for car in ("lead", "follow"):  # SUMO's own cars, told to ignore their safe speed
        api.vehicle.setSpeedMode(car, 0)
        api.vehicle.setSpeed(car, 0.0)
    # 1 m apart: less than SUMO's minGap (a "collision" by SUMO's default), no overlap
    assert api.vehicle.getMinGap("follow") == pytest.approx(2.5)
    behind(bridge, "follow", "lead", 1.0)
    for _ in range(20):
        bridge.step()
    assert bridge.sumo_collisions == 0
    # the follower rams the leader and keeps pushing: one collision, reported every step
    api.vehicle.setSpeed("follow", 2.0)
    steps_reported = 0
    for _ in range(30):
        bridge.step()
        steps_reported += bool(api.simulation.getCollisions())
    assert steps_reported > 10
    assert bridge.sumo_collisions == 1
    # pulled apart and rammed again: a second one
    api.vehicle.setSpeed("follow", 0.0)
    behind(bridge, "follow", "lead", 5.0)
    for _ in range(5):
        bridge.step()
    api.vehicle.setSpeed("follow", 3.0)
    for _ in range(30):
        bridge.step()
    assert bridge.sumo_collisions == 2


def test_collisions_of_a_cybercar_are_not_sumos_own(bridge: SumoBridge) -> None:
    api = bridge.api
    bridge.add_vehicle("car", ["w2c", "c2e"], depart_pos_m=50.0)
    bridge.step()
    api.vehicle.setSpeedMode("car", 0)
    api.vehicle.setSpeed("car", 0.0)
    car_x, _, _, _, length = bridge.vehicle_footprint("car")
    # the cybercar's front 1 m into the car's rear, on the same lane
    x = car_x - 0.5 * length - PARAMS.rear_axle_to_front_m + 1.0
    bridge.insert("cc", ["w2c", "c2e"], x, 198.4, 0.0, 0.0, PARAMS, 30.0)
    reported = 0
    for _ in range(10):
        bridge.place("cc", x, 198.4, 0.0, 0.0)
        bridge.step()
        reported += len(api.simulation.getCollisions())
    assert reported > 0
    assert bridge.sumo_collisions == 0


def test_the_vehicles_around_a_cybercar_have_sumos_size_class_and_pose(
        bridge: SumoBridge) -> None:
    # a standing cybercar; a car and a scripted van (5.5 x 2.2 m) come by, seen every step
    bridge.insert("cc", ["w2c"], 150.0, 198.4, 0.0, 0.0, PARAMS, 30.0)
    bridge.add_vehicle("car", ["w2c", "c2e", "e2x"], depart_pos_m=10.0, depart_speed_mps=5.0)
    bridge.add_scripted_vehicle("van", "e2c", 160.0, 201.6, math.pi, 5.5, 2.2)
    api = bridge.api
    seen = set()
    for _ in range(40):
        bridge.place("cc", 150.0, 198.4, 0.0, 0.0)
        bridge.step()
        users = bridge.neighbours("cc")
        assert "cc" not in users.vehicle_ids
        for k, vid in enumerate(users.vehicle_ids):
            seen.add(vid)
            assert users.vehicle_length_m[k] == api.vehicle.getLength(vid)
            assert users.vehicle_width_m[k] == api.vehicle.getWidth(vid)
            assert users.vehicle_class[k] == api.vehicle.getVehicleClass(vid)
            assert users.vehicle_speed_mps[k] == api.vehicle.getSpeed(vid)
            cx, cy, heading, _, _ = bridge.vehicle_footprint(vid)
            assert (users.vehicle_x_m[k], users.vehicle_y_m[k]) == pytest.approx((cx, cy),
                                                                                  abs=1e-9)
            assert users.vehicle_heading_rad[k] == pytest.approx(heading, abs=1e-12)
    assert seen == {"car", "van"}
    users = bridge.neighbours("cc")
    k = users.vehicle_ids.index("van")
    assert (users.vehicle_length_m[k], users.vehicle_width_m[k]) == (5.5, 2.2)


def test_persons_and_vehicles_are_read_within_their_own_radii(bridge: SumoBridge) -> None:
    # a standing cybercar, a person 15 m ahead of its front bumper, a van 25 m ahead
    front_x = 150.0 + PARAMS.rear_axle_to_front_m
    bridge.insert("cc", ["w2c"], 150.0, 198.4, 0.0, 0.0, PARAMS, 10.0, 30.0)
    bridge.add_person("walker", "w2c", front_x + 15.0, 196.0, 0.0, 0.6)
    bridge.add_scripted_vehicle("van", "w2c", front_x + 25.0 - 2.75, 198.4, 0.0, 5.5, 2.2)

    def seen() -> tuple[set[str], set[str]]:
        bridge.place("cc", 150.0, 198.4, 0.0, 0.0)
        bridge.move_person("walker", front_x + 15.0, 196.0, 0.0)
        bridge.move_vehicle("van", front_x + 25.0 - 2.75, 198.4, 0.0, 0.0, 5.5)
        bridge.step()
        users = bridge.neighbours("cc")
        return set(users.person_ids), set(users.vehicle_ids)

    for _ in range(3):
        persons, vehicles = seen()
    assert (persons, vehicles) == (set(), {"van"})
    # every road user inserted so far counts towards the largest sizes
    assert bridge.largest_vehicle_m == pytest.approx(math.hypot(5.5, 1.1))
    assert bridge.largest_person_m == pytest.approx(0.3)
    bridge.subscribe("cc", 20.0, 20.0)  # replaces the radii
    assert seen() == ({"walker"}, set())
    bridge.subscribe("cc", 14.0, 26.0)
    assert seen() == (set(), {"van"})
