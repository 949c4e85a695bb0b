"""Where a contact happened: the lane types of a network, and the site of a road user as
SUMO has it (a stand-in bridge: what the real one reads is tested in test_jams.py)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import pytest

from cosim.world.contact_sites import Site, SumoSites
from cosim.world.network import load_network
from tests.conftest import STRAIGHT_NET, TINY_NET


@pytest.mark.parametrize(("lane", "expected"), [
    ("zone_0", "shared_lane"),      # the pedestrian zone: pedestrians and cybercars
    ("w2c_0", "sidewalk"),
    ("w2c_1", "lane"),
    ("e2zs_1", "lane"),            # cybercars only
    (":C_c0_0", "crossing"),
    (":C_w0_0", "walking_area"),
    (":C_0_0", "lane"),             # a turn through the crossroads
    ("", None), ("nowhere_0", None), ("w2c_7", None), ("w2c", None),
])
def test_lane_types_of_the_tiny_network(lane: str, expected: str | None) -> None:
    assert load_network(TINY_NET).lane_type(lane) == expected


def test_the_straight_road_has_a_sidewalk_and_a_lane() -> None:
    net = load_network(STRAIGHT_NET)
    assert [net.lane_type(lane) for lane in ("road_0", "road_1", ":A_w0_0")] == [
        "sidewalk", "lane", "walking_area"]


@dataclass
class FakeBridge:
    """What SUMO would say: each road user's lane and waiting time."""

    lanes: dict[str, tuple[str, float | None]]
    jam_times: tuple[float, float] = (10.0, 10.0)
    asked_jam_times: int = field(default=0)

    def lane_of(self, road_user_id: str, *, person: bool) -> tuple[str, float | None]:
        return self.lanes[road_user_id]

    def jam_times_s(self) -> tuple[float, float]:
        self.asked_jam_times += 1
        return self.jam_times


def sites(**lanes: tuple[str, float | None]) -> tuple[SumoSites, FakeBridge]:
    bridge = FakeBridge(dict(lanes))
    return SumoSites(bridge, load_network(TINY_NET)), bridge  # type: ignore[arg-type]


def test_a_vehicle_has_a_lane_and_no_jam() -> None:
    lookup, _ = sites(car=("w2c_1", None))
    assert lookup.site("car", pedestrian=False, stood_s=0.0, speed_mps=8.0) == Site(
        "w2c_1", "lane", None, None)


def test_a_pedestrian_squeezing_on_after_a_long_stand_is_jammed() -> None:
    lookup, bridge = sites(p=(":C_w0_0", 0.0), q=("zone_0", 0.0))
    # seen standing 12 s before squeezing on at 0.3 m/s on a walking area: jammed
    assert lookup.site("p", pedestrian=True, stood_s=12.0, speed_mps=0.3) == Site(
        ":C_w0_0", "walking_area", True, 12.0)
    # not long enough, or walking freely at the contact
    assert lookup.site("q", pedestrian=True, stood_s=9.5, speed_mps=0.3).jammed is False
    assert lookup.site("q", pedestrian=True, stood_s=12.0, speed_mps=1.3).jammed is False
    assert bridge.asked_jam_times == 1  # asked once, when first needed


def test_sumos_waiting_time_counts_for_one_that_stood_out_of_sight() -> None:
    # the cybercar never saw it stand; SUMO has had it waiting 10.5 s on the zebra
    lookup, _ = sites(p=(":C_c0_0", 10.5))
    assert lookup.site("p", pedestrian=True, stood_s=0.0, speed_mps=0.0) == Site(
        ":C_c0_0", "crossing", True, 10.5)


def test_the_jam_time_is_sumos_for_the_lane() -> None:
    lookup, bridge = sites(p=(":C_c0_0", 0.0), q=("zone_0", 0.0))
    bridge.jam_times = (300.0, 10.0)  # the default outside crossings, 10 s on them
    assert lookup.site("p", pedestrian=True, stood_s=20.0, speed_mps=0.3).jammed is True
    assert lookup.site("q", pedestrian=True, stood_s=20.0, speed_mps=0.3).jammed is False
    off, bridge = sites(q=("zone_0", 0.0))
    bridge.jam_times = (math.inf, math.inf)  # squeezing switched off
    assert off.site("q", pedestrian=True, stood_s=1e4, speed_mps=0.3).jammed is False


def test_a_scripted_person_is_never_jammed_and_one_off_the_lanes_has_the_usual_jam_time(
        ) -> None:
    # SUMO gives no waiting time for a person it does not walk (cosim moves it)
    lookup, _ = sites(actor=("w2c_0", None), lost=("", 20.0))
    assert lookup.site("actor", pedestrian=True, stood_s=30.0, speed_mps=0.0) == Site(
        "w2c_0", "sidewalk", False, None)
    assert lookup.site("lost", pedestrian=True, stood_s=0.0, speed_mps=0.2) == Site(
        None, None, True, 20.0)
