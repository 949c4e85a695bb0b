"""Scripted actors placed relative to a cybercar's path."""

import dataclasses
import math

import numpy as np
import pytest

from cosim.errors import InputError
from cosim.events.arrival import speed_plan, time_to_reach
from cosim.geometry import polyline_lengths
from cosim.messages import PathMessage
from cosim.scenario import Scenario
from cosim.world.actors import actors_of, with_truth
from tests.world.sensors.test_ladar import users

WIDTH = 1.2


def east(length: float = 200.0) -> PathMessage:
    x = np.linspace(0.0, length, int(length / 0.5) + 1)
    y = np.full_like(x, -1.6)
    return PathMessage(0.0, polyline_lengths(x, y), x, y, np.zeros_like(x), np.zeros_like(x),
                       np.full_like(x, 4.0), False)


def events(*specs: dict) -> list:
    scenario = Scenario.model_validate({
        "name": "t", "network": __file__, "cybercars": [{"id": "cc", "route": {"edges": ["a"]},
                                                          "localisation": {"mode": "odometry"}}],
        "events": [{"cybercar": "cc", **s} for s in specs]})
    return scenario.events


def place(*specs: dict) -> list:
    return actors_of(events(*specs), {"cc": east()}, {"cc": WIDTH})


@pytest.mark.parametrize(("side", "overlap", "lateral"), [
    ("near", 0.25, -0.3), ("near", 0.5, 0.0), ("near", 0.75, 0.3), ("far", 0.5, 0.0),
    ("far", 0.25, 0.3)])
def test_a_crossing_pedestrian_meets_the_cybercar_at_its_overlap(side: str, overlap: float,
                                                                lateral: float) -> None:
    (ped,) = place({"type": "pedestrian_crossing", "at_path_distance_m": 100.0, "side": side,
                    "overlap": overlap, "speed_mps": 1.39,
                    "trigger": {"time_to_arrival_s": 4.0}})
    sigma = -1.0 if side == "near" else 1.0
    # starts 4 s x 1.39 m/s from its impact point, on the entry side, walking across
    assert ped.start_x == pytest.approx(100.0)
    assert ped.start_y == pytest.approx(-1.6 + lateral + sigma * 4.0 * 1.39)
    assert math.sin(ped.heading_rad) == pytest.approx(-sigma)
    ped.update(10.0, 4.0)
    assert ped.started_s == 10.0
    at_impact = ped.state(14.0)
    assert (at_impact.x_m, at_impact.y_m) == pytest.approx((100.0, -1.6 + lateral))
    assert at_impact.speed_mps == pytest.approx(1.39)
    # it walks on to the far kerb, then stands
    assert ped.state(100.0).speed_mps == 0.0


def test_the_trigger_waits_for_the_time_to_arrival() -> None:
    (ped,) = place({"type": "pedestrian_crossing", "at_path_distance_m": 50.0,
                    "trigger": {"time_to_arrival_s": 3.0}})
    ped.update(1.0, 5.0)
    assert ped.started_s is None
    assert ped.state(2.0).speed_mps == 0.0
    ped.update(2.0, 2.9)
    assert ped.started_s == 2.0


def test_the_planned_time_to_arrival_starts_the_walker_to_meet_an_accelerating_cybercar(
        ) -> None:
    # a cybercar setting off at 1 m/s towards a crossing 12 m ahead, accelerating at
    # 0.8 m/s^2 to its 4 m/s profile: it gets there after 3.75 s + 2.625 m / 4 m/s
    (ped,) = place({"type": "pedestrian_crossing", "at_path_distance_m": 12.0,
                    "trigger": {"time_to_arrival_s": 4.0}})
    plan = speed_plan(east(), 0.8)
    arrival = 3.75 + 2.625 / 4.0
    for step in range(100):
        t = 0.1 * step
        speed = min(1.0 + 0.8 * t, 4.0)
        s = (speed * speed - 1.0) / 1.6 + 4.0 * max(t - 3.75, 0.0)
        ped.update(t, time_to_reach(plan, s, speed, ped.trigger_path_m))
    assert ped.started_s is not None
    # on its first 0.1 s step with at most 4 s to go: at the impact point within a step
    assert ped.started_s + 4.0 - arrival == pytest.approx(0.05, abs=0.05)
    # the estimate at the current speed (12 m / 1 m/s at the start) would have waited until
    # 1.7 s, and walked into the cybercar's path 1.3 s after it had passed


def test_an_occluded_child_starts_just_behind_two_parked_cars() -> None:
    first, second, child = place({"type": "pedestrian_crossing", "at_path_distance_m": 100.0,
                                  "pedestrian": "child", "occluded_by_parked": True})
    assert (first.kind, second.kind, child.kind) == ("vehicle", "vehicle", "person")
    # cars parked 0.5 m clear of the cybercar's side, nose 0.5 m before the crossing line
    assert first.start_y == pytest.approx(-1.6 - (0.6 + 0.5 + 0.9))
    assert first.start_x + first.length_m / 2 == pytest.approx(99.5)
    assert second.start_x + second.length_m / 2 == pytest.approx(99.5 - 4.5 - 1.0)
    # the child stands beyond the cars' outer side, and is timed to meet the cybercar
    assert child.width_m == pytest.approx(0.35)
    assert child.start_y < first.start_y - first.width_m / 2
    walk_to_impact = abs(child.start_y - (-1.6))
    assert child.trigger_tta_s == pytest.approx(walk_to_impact / 1.39)


def test_parked_and_stopped_vehicles_and_a_walker_along_the_lane() -> None:
    parked, stopped, walker = place(
        {"type": "parked_vehicle", "at_path_distance_m": 30.0, "side": "far"},
        {"type": "stopped_vehicle", "at_path_distance_m": 60.0},
        {"type": "pedestrian_along_path", "at_path_distance_m": 80.0, "speed_mps": 1.2,
         "lateral_offset_m": 0.3})
    assert (parked.start_x, parked.start_y) == pytest.approx((30.0, -1.6 + 2.0))
    assert (stopped.start_x, stopped.start_y) == pytest.approx((60.0, -1.6))
    assert walker.state(0.0).speed_mps == 0.0
    walker.update(0.0, math.inf)
    later = walker.state(10.0)
    assert (later.x_m, later.y_m) == pytest.approx((92.0, -1.3))


def test_an_event_beyond_the_end_of_its_path_is_refused() -> None:
    with pytest.raises(InputError, match=r"beyond the end of cc's path") as info:
        place({"type": "stopped_vehicle", "at_path_distance_m": 500.0})
    assert info.value.field == "events[0].at_path_distance_m"


def test_an_event_for_an_unknown_cybercar_is_refused() -> None:
    with pytest.raises(ValueError, match="no cybercar 'ghost'"):
        Scenario.model_validate({"name": "t", "network": __file__, "cybercars": [],
                                 "events": [{"type": "stopped_vehicle", "cybercar": "ghost",
                                             "at_path_distance_m": 5.0}]})


def test_true_speeds_replace_what_sumo_infers() -> None:
    (ped,) = place({"type": "pedestrian_crossing", "at_path_distance_m": 100.0})
    ped.update(0.0, 1.0)
    seen = users([(ped.start_x, ped.start_y, 0.24)])
    seen = dataclasses.replace(seen, person_ids=(ped.id,))
    fixed = with_truth(seen, {ped.id: ped.state(1.0)})
    assert fixed.person_speed_mps[0] == pytest.approx(1.39)
    assert fixed.person_heading_rad[0] == pytest.approx(math.pi / 2)
