"""Which pedestrians SUMO has jammed: the stand-in (`cosim.world.jams`) on made-up speeds,
and against SUMO's own jam warnings in a crowd held up by a standing vehicle (SUMO-backed)."""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from cosim.compile import vehicle_params
from cosim.metrics.collisions import classify
from cosim.scenario import VehicleSpec
from cosim.world.contact_sites import SumoSites
from cosim.world.contacts import ContactMonitor
from cosim.world.jams import FREE_WALK_S, JamWatch, is_jammed, jam_time_s
from cosim.world.network import load_network
from cosim.world.physics import VehicleState
from cosim.world.road_users import RoadUsers
from cosim.world.sumo_bridge import SumoBridge
from tests.conftest import TINY_NET

STEP_S = 0.1


def persons(speeds: dict[str, float]) -> RoadUsers:
    """Persons (anywhere) walking at these speeds [m/s]."""
    n = len(speeds)
    return replace(RoadUsers.empty(), person_ids=tuple(speeds), person_x_m=np.zeros(n),
                   person_y_m=np.zeros(n), person_heading_rad=np.zeros(n),
                   person_radius_m=np.full(n, 0.24),
                   person_speed_mps=np.array(list(speeds.values()), dtype=np.float64))


def watch_of(speeds: Sequence[float], pid: str = "p") -> JamWatch:
    """A watch that has seen `pid` walk at 1.3 m/s at t = 0.1 s, then at these speeds, one
    SUMO step each."""
    watch = JamWatch()
    for k, v in enumerate([1.3, *speeds], start=1):
        watch.update(k * STEP_S, persons({pid: v}))
    return watch


def test_a_stand_counts_from_the_step_before_the_first_still_one() -> None:
    # walking, then 25 still steps: SUMO's waiting time after them is 2.5 s
    watch = watch_of([1.3] * 2 + [0.0] * 25)
    assert watch.stood_s("p") == pytest.approx(2.5)
    assert watch.stood_s("nobody") == 0.0


def test_a_stand_that_ends_in_a_squeeze_is_remembered() -> None:
    # 10.2 s still, then squeezing on at a quarter of its speed (0.05-0.35 m/s) for 5 s
    watch = watch_of([0.0] * 102 + [0.3, 0.07, 0.2, 0.35] * 12)
    assert watch.stood_s("p") == pytest.approx(10.2)
    # a longer stand later counts, a shorter one does not shorten it
    assert watch_of([0.0] * 102 + [0.3] * 5 + [0.0] * 150 + [0.2]).stood_s("p") == \
        pytest.approx(15.0)
    assert watch_of([0.0] * 102 + [0.3] * 5 + [0.0] * 20 + [0.2]).stood_s("p") == \
        pytest.approx(10.2)


def test_walking_off_freely_forgets_the_stand() -> None:
    # the way clears: it walks off at 0.8 times its speed or more
    free_steps = round(FREE_WALK_S / STEP_S)
    assert watch_of([0.0] * 150 + [1.2] * free_steps).stood_s("p") == 0.0
    # a stand that ends by walking off freely never counted, even if it stops again soon
    assert watch_of([0.0] * 150 + [1.2] * 2 + [0.0] * 10).stood_s("p") == \
        pytest.approx(1.0)
    # a jammed pedestrian with a few centimetres of free way walks fast for a step or two,
    # and squeezes on: still remembered
    assert watch_of([0.0] * 150 + [0.3] + [1.3] * (free_steps - 1) + [0.3]).stood_s("p") == \
        pytest.approx(15.0)


def test_creeping_slower_than_the_halting_speed_is_standing() -> None:
    assert watch_of([0.0, 0.05, 0.09, 0.0] * 30).stood_s("p") == pytest.approx(12.0)


def test_a_person_out_of_sight_is_forgotten_and_others_are_kept_apart() -> None:
    watch = JamWatch()
    for k in range(1, 121):
        watch.update(k * STEP_S, persons({"a": 0.0, "b": 1.3 if k < 60 else 0.0}))
    # seen standing from its first sight: the stand counts from there
    assert watch.stood_s("a") == pytest.approx(11.9)
    assert watch.stood_s("b") == pytest.approx(6.1)
    watch.update(12.1, persons({"b": 0.0}))
    assert watch.stood_s("a") == 0.0 and watch.stood_s("b") == pytest.approx(6.2)


def test_jam_times_by_lane_type_and_the_jam_rule() -> None:
    assert jam_time_s("crossing", 300.0, 10.0) == 10.0
    assert jam_time_s("walking_area", 300.0, 10.0) == 10.0
    assert jam_time_s("walking_area", 5.0, 10.0) == 5.0
    for lane_type in ("shared_lane", "sidewalk", "lane", None):
        assert jam_time_s(lane_type, 300.0, 10.0) == 300.0
    # stood longer than the jam time (SUMO: strictly), squeezing on slowly: jammed
    assert is_jammed(10.1, 0.3, "shared_lane", 10.0, 10.0)
    assert not is_jammed(10.0, 0.3, "shared_lane", 10.0, 10.0)
    assert not is_jammed(20.0, 0.3, "shared_lane", 300.0, 10.0)
    assert is_jammed(20.0, 0.3, "crossing", 300.0, 10.0)
    # walking freely at the contact: freed, or walking where SUMO shows it nothing
    assert not is_jammed(20.0, 1.3, "crossing", 10.0, 10.0)
    # squeezing switched off (a jam time of 0 or less)
    assert not is_jammed(1e6, 0.3, "sidewalk", math.inf, math.inf)


# ---------------------------------------------------------------------- with SUMO

ZONE_X_M = 301.75
"""The shared lane `zone_0` of the tiny network runs north along x = 301.75 from y = 226.5
to 273.5; it is 3.5 m wide."""
JAM_TIME_S = 10.0
WARNING = re.compile(r"Person '([^']+)' is jammed on edge '[^']+', time=(\d+\.\d+)\.")


def crowd(path: Path) -> Path:
    """40 pedestrians walking the length of the zone, one a second, alternately north and
    south."""
    people = []
    for i in range(40):
        start, end = (1.0 + 0.5 * (i % 3), 46.0) if i % 2 == 0 else (46.0, 1.0)
        people.append(f'  <person id="p{i}" depart="{i:.1f}" departPos="{start}">'
                      f'<walk edges="zone" arrivalPos="{end}"/></person>')
    path.write_text("<routes>\n" + "\n".join(people) + "\n</routes>\n")
    return path


def test_the_watch_jams_whom_sumo_jams_when_it_does(tmp_path: Path) -> None:
    # A vehicle 3 m wide stands in the middle of the 3.5 m shared lane: nobody can pass it
    # but by squeezing through, once jammed. Every pedestrian SUMO warns is jammed is seen
    # squeezing on after a stand longer than the jam time, within 0.5 s of SUMO's warning,
    # and nobody else; every contact with the vehicle is a jammed pedestrian's.
    params = vehicle_params(VehicleSpec(width_m=3.0))
    log = tmp_path / "sumo.log"
    bridge = SumoBridge()
    bridge.start(TINY_NET, [crowd(tmp_path / "crowd.rou.xml")], step_length_s=STEP_S, seed=1,
                 log_file=log,
                 extra_args=("--pedestrian.striping.jamtime", repr(JAM_TIME_S)))
    x, y, heading = ZONE_X_M, 247.0, math.pi / 2
    state = VehicleState(x, y, heading, speed_mps=0.0)
    watch, monitor = JamWatch(), ContactMonitor()
    sites = SumoSites(bridge, load_network(TINY_NET))
    seen: dict[str, float] = {}
    classes: list[str] = []
    try:
        bridge.insert("cc", ["e2zs", "zone", "zn2p"], x, y, heading, 0.0, params, 40.0)
        for _ in range(1500):
            bridge.place("cc", x, y, heading, 0.0)
            bridge.step()
            t, users = bridge.time_s, bridge.neighbours("cc")
            watch.update(t, users)
            for pid, v in zip(users.person_ids, users.person_speed_mps, strict=True):
                if pid not in seen and is_jammed(watch.stood_s(pid), v, "shared_lane",
                                                 JAM_TIME_S, JAM_TIME_S) and v >= 0.1:
                    seen[pid] = t
            for c in monitor.update(state, params, users):
                site = sites.site(c.other_id, pedestrian=True,
                                  stood_s=watch.stood_s(c.other_id), speed_mps=c.other_speed_mps)
                assert (site.lane, site.lane_type) == ("zone_0", "shared_lane")
                classes.append(classify({"kind": c.kind, "cybercar_speed_mps": 0.0,
                                         "cybercar_closing_mps": c.cybercar_closing_mps,
                                         "lane_type": site.lane_type,
                                         "jammed": site.jammed}))
    finally:
        bridge.close()
    warned = {m.group(1): float(m.group(2)) for m in WARNING.finditer(log.read_text())}
    assert len(warned) >= 30  # the crowd does jam
    assert set(seen) == set(warned)
    # SUMO stamps the warning with the step's start; the watch sees the step's end
    assert all(0.0 < seen[p] - warned[p] <= 0.5 + 1e-9 for p in warned)
    assert len(classes) >= 20 and set(classes) == {"jammed_pedestrian"}
