"""The `careful` anticollision law: what it allows for road users beside, ahead of and about
to cross the path (its decisions on made-up situations), and how it drives: a comfortable
stop short of a parked car, no limit cycle behind a walking pedestrian, a crossing
pedestrian passed behind without an emergency stop."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import cosim
from cosim.compile import anticollision_config
from cosim.errors import InputError
from cosim.geometry import polyline_lengths
from cosim.messages import PathMessage
from cosim.onboard.law import Decision, Situation, VehicleLimits
from cosim.onboard.laws import Careful
from cosim.onboard.localisation import PoseEstimate
from cosim.onboard.obstacles import Obstacle
from cosim.prepare import prepare
from cosim.scenario import CybercarSpec, Scenario
from cosim.track import drive
from cosim.world.road_users import RoadUsers
from tests.conftest import ROOT, STRAIGHT_NET

CRUISE = 4.0
SCENARIOS = ROOT / "scenarios" / "anticollision"


def spec(**params: object) -> CybercarSpec:
    return CybercarSpec.model_validate({
        "id": "cc", "route": {"edges": ["road"]}, "cruise_speed_mps": CRUISE,
        "anticollision": {"law": "careful", "params": params}})


def law(**params: object) -> Careful:
    config = anticollision_config(spec(**params))
    assert config is not None
    return Careful(config, **params)  # type: ignore[arg-type]


def straight(length: float = 100.0) -> PathMessage:
    x = np.linspace(0.0, length, int(length / 0.5) + 1)
    y = np.zeros_like(x)
    return PathMessage(0.0, polyline_lengths(x, y), x, y, np.zeros_like(x), np.zeros_like(x),
                       np.full_like(x, CRUISE), False)


def walker(x: float, y: float, vx: float = 0.0, vy: float = 0.0) -> Obstacle:
    return Obstacle(7, x, y, vx, vy, 0.25, hits=10)


def decide(careful: Careful, *obstacles: Obstacle, speed: float = CRUISE,
           t_s: float = 10.0) -> Decision:
    """The decision for a vehicle at x = 10 m on a straight path (its front at 12.05 m)."""
    config = careful.config
    situation = Situation(t_s, PoseEstimate(t_s, 10.0, 0.0, 0.0), speed, straight(), 10.0,
                          CRUISE, list(obstacles), None, None,
                          VehicleLimits(config.outline, CRUISE, config.max_braking_mps2))
    return careful.plan(situation)


def test_nobody_around_allows_any_speed() -> None:
    assert decide(law()) == Decision()


@pytest.mark.parametrize(("clearance_m", "expected"), [(0.45, 1.578), (1.2, 2.75), (2.0, CRUISE)])
def test_a_pedestrian_walking_beside_the_path_is_passed_at_a_speed_set_by_the_clearance(
        clearance_m: float, expected: float) -> None:
    """Walking the same way at 1 m/s beside the vehicle, its body `clearance_m` from the
    vehicle's side (the corridor's margin is 0.4 m): passed at 1.5 m/s at the corridor's
    edge, at cruise speed 2 m clear, in between in proportion (just outside the corridor
    at 0.45 m: 1.5 + 2.5 x 0.05 / 1.6 m/s)."""
    side_m = 0.6 + clearance_m + 0.25
    beside = decide(law(), walker(12.0, side_m, vx=1.0), speed=expected)
    assert min(beside.speed_mps, CRUISE) == pytest.approx(expected, abs=0.01)
    assert beside.gap_m == math.inf  # beside the path: nothing to stop for


def test_a_pedestrian_walking_beside_the_path_ahead_is_braked_for_in_time() -> None:
    """The same 0.4 m from the corridor's edge, 15 m ahead of the front bumper: the speed
    from which braking at 2 m/s^2 reaches the passing speed when the vehicle draws level,
    the passing speed lowered by the spread of the prediction by then (0.3 m/s x 5 s, at
    most the 3 s of the prediction)."""
    ahead = decide(law(), walker(12.05 + 15.0 + 0.25, 0.6 + 1.2 + 0.25, vx=1.0))
    clearance = 1.2 - 0.3 * 3.0
    passing = 1.5 + (CRUISE - 1.5) * (clearance - 0.4) / (2.0 - 0.4)
    assert ahead.speed_mps == pytest.approx(math.sqrt(max(passing, 1.5) ** 2 + 4.0 * 15.0),
                                            rel=1e-3)


def test_a_pedestrian_about_to_cross_is_passed_behind_not_stopped_for() -> None:
    """Walking at 1.4 m/s towards the path, 2.5 m to its side, 7 m ahead: it will be in the
    corridor from about 1 s to 3 s (with the spread of its prediction): the vehicle slows to
    the speed from which it can still stop short, but does not stop."""
    decision = decide(law(), walker(19.3, -2.5, vy=1.4))
    assert 1.0 < decision.speed_mps < CRUISE
    assert decision.gap_m == math.inf  # not in the way yet: no stop planned


def test_a_pedestrian_running_across_from_far_to_the_side_is_yielded_to_early() -> None:
    """Crossing at 2.2 m/s (8 km/h), 5.8 m to the side and 15 m ahead of the vehicle at
    6 m/s: in the corridor in 2 s, when the vehicle would be there. The vehicle takes the
    speed from which it could stop short braking at half the planned 2 m/s^2 (4.7 m/s),
    higher than the one that brings it there 1 s after the pedestrian has left."""
    decision = decide(law(), walker(27.2, 5.8, vy=-2.2), speed=1.0)
    assert decision.speed_mps == pytest.approx(law().stop_speed(
        27.2 - 0.25 - 12.05 - 0.3 * 2.0, braking_mps2=1.0), abs=0.1)
    assert decision.speed_mps < 5.0


def test_a_pedestrian_far_to_the_side_with_the_vehicle_long_past_is_ignored() -> None:
    """Walking towards the path from 12 m to its side: in the corridor after 8 s, when the
    vehicle, 12 m away at 4 m/s, is long past."""
    assert decide(law(), walker(24.3, -12.0, vy=1.4)).speed_mps == math.inf


def test_a_pedestrian_standing_in_the_way_is_stopped_for() -> None:
    """Standing (and not seen in this scan, so its track speaks for it) on the path 10 m
    ahead: the speed from which the vehicle stops 1.5 m short, braking at 2 m/s^2 after the
    reaction time and the jerk ramp."""
    decision = decide(law(), replace(walker(22.3, 0.0), seen=False))
    gap = 22.3 - 0.25 - 12.05
    tr = 0.3 + 0.5 * 2.0 / 2.0
    expected = math.sqrt((2.0 * tr) ** 2 + 2 * 2.0 * (gap - 1.5)) - 2.0 * tr
    assert decision.gap_m == pytest.approx(gap, abs=1e-6)
    assert decision.speed_mps == pytest.approx(expected, rel=1e-3)


@pytest.mark.parametrize("towards_mps", [0.8, 1.4])
def test_a_pedestrian_walking_towards_the_vehicle_is_stopped_for_short_of_where_it_will_be(
        towards_mps: float) -> None:
    """Walking on the path towards the vehicle, 10 m ahead: it comes w T nearer in the time
    T = t_r + v / a the vehicle takes to stop, so the speed allowed is the v with
    v t_r + v^2 / (2 a) + w (t_r + v / a) = gap - 1.5 m, lower than for a standing one."""
    gap = 22.3 - 0.25 - 12.05
    tr, a, w = 0.3 + 0.5 * 2.0 / 2.0, 2.0, towards_mps
    decision = decide(law(), walker(22.3, 0.0, vx=-w), speed=1.0)  # no fall to plan
    v = decision.speed_mps
    assert v * tr + v * v / (2 * a) + w * (tr + v / a) == pytest.approx(gap - 1.5, rel=1e-6)
    standing = decide(law(), replace(walker(22.3, 0.0), seen=False), speed=1.0)
    assert v < standing.speed_mps - 0.5
    assert decision.gap_m == pytest.approx(gap, abs=1e-6)


def car_beside(y: float, vx: float, x: float = 25.0) -> Obstacle:
    """A car's near side seen along the path: returns every 0.5 m over 4.5 m at `y`, its
    centre on that side, its circle (radius 2.25 m) reaching into the corridor."""
    dx = np.linspace(-2.25, 2.25, 10)
    return Obstacle(3, x, y, vx, 0.0, 2.25, hits=10, outline=(dx, np.zeros_like(dx)))


@pytest.mark.parametrize("vx", [-6.0, 6.0])
def test_a_car_passing_in_the_next_lane_is_not_braked_for(vx: float) -> None:
    """A car passing or overtaking in the next lane, its near side 2.3 m from the path
    (1.1 m from the vehicle's side): its outline is out of the corridor now and at every
    predicted instant, and its clearance needs no slowing; the circle round its centre
    alone would cross the corridor and stop the vehicle."""
    decision = decide(law(), car_beside(2.3, vx))
    assert decision.speed_mps == math.inf and decision.gap_m == math.inf
    round_car = decide(law(), replace(car_beside(2.3, vx), outline=None))
    assert round_car.obstacle_id == 3


def test_a_car_coming_out_of_a_side_street_is_taken_as_long_as_a_car() -> None:
    """Only the front of a car coming at 4 m/s from a side street is seen, 4 m to the side
    of the path and 12 m ahead of the front bumper: that face alone would leave the
    corridor soon enough for the vehicle to drive on at 4.3 m/s, above its cruise speed;
    continued behind to a car's 5 m, the car stays in the corridor longer and the vehicle
    slows to 3.8 m/s."""
    face = np.linspace(-0.9, 0.9, 5)
    car = Obstacle(4, 24.0, -4.0, 0.0, 4.0, 0.9, hits=10, outline=(face, np.zeros(5)))
    assert 3.5 < decide(law(), car, speed=1.0).speed_mps < 3.95


def test_a_car_whose_outline_reaches_into_the_corridor_is_stopped_for() -> None:
    """The same car standing, unseen in this scan, with its near side 0.5 m from the path:
    in the way, stopped for short of its rear end (its outline's nearest point)."""
    decision = decide(law(), replace(car_beside(0.5, 0.0, x=20.0), seen=False), speed=1.0)
    gap = 20.0 - 2.25 - 0.15 - 12.05
    assert decision.gap_m == pytest.approx(gap, abs=1e-6)
    assert decision.speed_mps == pytest.approx(law().stop_speed(gap), rel=1e-9)


def test_a_pedestrian_walking_ahead_is_followed_at_its_speed_plus_a_gap_term() -> None:
    """Walking the same way at 1.2 m/s, 6 m ahead of the front bumper: followed at 1.2 +
    0.5 x (6 - 1.5 - 1.0 x 1.2) m/s, bounded by the stopping speed."""
    careful = law()
    decision = decide(careful, walker(12.05 + 6.0 + 0.25, 0.2, vx=1.2), speed=1.2)
    assert decision.speed_mps == pytest.approx(1.2 + 0.5 * (6.0 - 1.5 - 1.2), rel=1e-3)


def test_the_allowed_speed_falls_at_most_at_the_planned_braking_and_is_ramped() -> None:
    """A pedestrian appears standing in the way: the allowed speed falls at a deceleration
    that grows by the jerk limit (2 m/s^3) to 2 m/s^2, and the law asks the controller for
    it."""
    careful = law()
    blocked = replace(walker(30.0, 0.0), seen=False)
    speeds, decels = [], []
    for i in range(15):
        d = decide(careful, blocked, speed=CRUISE, t_s=10.0 + 0.1 * i)
        speeds.append(d.speed_mps)
        decels.append(d.deceleration_mps2)
    falls = -np.diff(speeds) / 0.1
    assert falls.max() <= 2.0 + 1e-9
    assert np.all(np.diff(decels[:10]) <= 2.0 * 0.1 + 1e-9)  # ramped at 2 m/s^3
    assert max(decels) <= 2.5 + 1e-9  # never more than the scenario's planned braking


@pytest.mark.parametrize(("params", "field"), [({"braking_mps2": 9.0}, "braking_mps2"),
                                                ({"full_speed_clearance_m": 0.2}, "clearance"),
                                                ({"headway": 1.0}, "headway"),
                                                ({"behind_s": -1.0}, "behind_s")])
def test_bad_params_are_refused_before_the_run(params: dict[str, object], field: str) -> None:
    scenario = Scenario.model_validate({
        "name": "p", "network": STRAIGHT_NET, "poles": STRAIGHT_NET.parent / "poles.geojson",
        "duration_s": 10.0, "cybercars": [spec(**params).model_dump()]})
    with pytest.raises(InputError, match=rf"cybercars\[0\]\.anticollision\.params: .*{field}"):
        prepare(scenario)


def test_it_stops_comfortably_short_of_a_parked_car() -> None:
    """A car stands on the lane 60 m ahead (no SUMO): the cybercar stops 1.5 m +- 0.3 m
    short of it, never braking harder than 2.5 m/s^2."""
    users = replace(RoadUsers.empty(), vehicle_ids=("car",), vehicle_x_m=np.array([60.0]),
                    vehicle_y_m=np.array([-1.6]), vehicle_heading_rad=np.array([0.0]),
                    vehicle_length_m=np.array([4.5]), vehicle_width_m=np.array([1.8]),
                    vehicle_speed_mps=np.array([0.0]), vehicle_class=("passenger",))
    run = drive(spec(), Path(STRAIGHT_NET), STRAIGHT_NET.parent / "poles.geojson", 40.0, 2,
                road_users=users)
    table = run.trajectory.to_pandas()
    final = table.iloc[-1]
    front = final.x + 2.05 * math.cos(final.heading)
    assert final.speed < 0.01
    assert (60.0 - 2.25) - front == pytest.approx(1.5, abs=0.3)
    decel = -np.diff(table.speed.to_numpy()) * 30.0
    assert decel.max() < 2.6
    assert not table.emergency.any()


@pytest.fixture(scope="module")
def following(tmp_path_factory: pytest.TempPathFactory) -> cosim.Result:
    """CPLA with `careful`: an adult walking at 5 km/h along the lane ahead (SUMO)."""
    scenario = cosim.load_scenario(SCENARIOS / "cpla.yaml", {
        "cybercars.0.anticollision.law": "careful", "duration_s": 90.0})
    return cosim.run(scenario, tmp_path_factory.mktemp("cpla") / "run")


def test_it_follows_a_walking_pedestrian_without_a_limit_cycle(following: cosim.Result
                                                                ) -> None:
    """Once behind the walker (1.39 m/s), the speed stays within 0.1 m/s of it (the seed's
    law swings between 1.2 and 1.55 m/s there), with no emergency braking."""
    df = following.trajectories
    behind = df[(df.cybercar == "cc0") & (df.t > 50.0)]
    assert behind.speed.min() > 1.39 - 0.1 and behind.speed.max() < 1.39 + 0.1
    assert not behind.emergency.any()
    safety = following.summary.cybercars["cc0"].safety
    assert safety["collisions"] == 0 and safety["min_distance_pedestrian_m"] > 2.0
