"""The curved-path TTC (`cosim.metrics.ttc_curved`): against the straight-line TTC where
nothing turns, against a brute-force search along the exact arcs where things do, and on
the bends where the straight line is wrong."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cosim.footprints import Footprints, Outline, footprint_gaps
from cosim.metrics.truth import EgoTrack, as_neighbour_arrays
from cosim.metrics.ttc import time_to_collision_many
from cosim.metrics.ttc_curved import (
    MAX_TURN_RAD,
    curved_ttc_samples,
    ego_turns,
    road_user_turns,
    time_to_collision_curved_many,
)


def one(x: float, y: float, heading: float, speed: float, length: float = 4.0,
        width: float = 1.8, circle: bool = False) -> Footprints:
    return Footprints(np.array([x]), np.array([y]), np.array([heading]), np.array([speed]),
                      np.array([length]), np.array([width]), np.array([circle]))


def random_pairs(rng: np.random.Generator, n: int) -> tuple[Footprints, Footprints]:
    def side(circles: np.ndarray) -> Footprints:
        return Footprints(rng.uniform(-15, 15, n), rng.uniform(-15, 15, n),
                          rng.uniform(-math.pi, math.pi, n), rng.uniform(0, 8, n),
                          np.where(circles, 0.5, rng.uniform(1, 5, n)),
                          np.where(circles, 0.5, rng.uniform(0.5, 2, n)), circles)

    return side(rng.random(n) < 0.2), side(rng.random(n) < 0.5)


def arc_poses(x: float, y: float, heading: float, speed: float, rate: float, pivot: float,
              times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Footprint centre and heading along the exact arc (a quarter turn at most, then
    straight), the pivot `pivot` behind the centre."""
    turn = MAX_TURN_RAD / abs(rate) if rate else 0.0
    arc = np.minimum(times, turn)
    h_end = heading + rate * arc
    px, py = x - pivot * math.cos(heading), y - pivot * math.sin(heading)
    if rate:
        px = px + speed * (np.sin(h_end) - math.sin(heading)) / rate
        py = py + speed * (math.cos(heading) - np.cos(h_end)) / rate
    rest = times - arc
    px = px + speed * rest * np.cos(h_end)
    py = py + speed * rest * np.sin(h_end)
    return px + pivot * np.cos(h_end), py + pivot * np.sin(h_end), h_end


def test_without_turning_it_is_the_straight_line_ttc() -> None:
    a, b = random_pairs(np.random.default_rng(1), 3000)
    straight = time_to_collision_many(a, b)
    curved = time_to_collision_curved_many(a, 0.0, 0.0, b, 0.0)
    finite = np.isfinite(straight)
    assert finite.sum() > 100
    np.testing.assert_array_equal(np.isfinite(curved), finite)
    assert np.max(np.abs(curved[finite] - straight[finite])) < 1e-9


def test_it_agrees_with_a_search_along_the_exact_arcs() -> None:
    rng = np.random.default_rng(2)
    n = 300
    a, b = random_pairs(rng, n)
    rate_a, rate_b = rng.uniform(-0.8, 0.8, n), rng.uniform(-0.8, 0.8, n)
    pivot = rng.uniform(0.0, 1.5, n)
    curved = time_to_collision_curved_many(a, rate_a, pivot, b, rate_b)
    times = np.arange(0.0, 10.0 + 1e-9, 1e-3)
    m = len(times)
    found = 0
    for i in range(n):
        ra = 0.0 if a.circle[i] else rate_a[i]
        rb = 0.0 if b.circle[i] else rate_b[i]
        ax, ay, ah = arc_poses(a.x[i], a.y[i], a.heading[i], a.speed[i], ra, pivot[i], times)
        bx, by, bh = arc_poses(b.x[i], b.y[i], b.heading[i], b.speed[i], rb, 0.0, times)

        def along(x: np.ndarray, y: np.ndarray, h: np.ndarray, fp: Footprints,
                  i: int = i) -> Footprints:
            return Footprints(x, y, h, np.zeros(m), np.full(m, fp.length[i]),
                              np.full(m, fp.width[i]), np.full(m, fp.circle[i]))

        gaps = footprint_gaps(along(ax, ay, ah, a), along(bx, by, bh, b))
        touching = np.flatnonzero(gaps <= 1e-9)
        if len(touching) == 0:
            # no contact: at most a graze within the kernel's tolerance (2 x 1 cm)
            assert not np.isfinite(curved[i]) or gaps.min() < 0.02, i
            continue
        found += 1
        # the first sampled contact is within 1 ms of the true one; the kernel's 1 cm of
        # geometry is at most a few ms at these closing speeds
        assert np.isfinite(curved[i]), i
        assert abs(curved[i] - times[touching[0]]) < 0.012, (i, curved[i], times[touching[0]])
    assert found >= 20


def test_a_cybercar_turning_past_a_standing_car_is_no_conflict() -> None:
    # a cybercar on a 10 m left-hand arc at 4 m/s; a car stands 12 m ahead on its tangent,
    # outside the bend: the straight line drives into it, the arc passes it
    radius, speed = 10.0, 4.0
    ego = one(0.0, 0.0, 0.0, speed, 3.0, 1.6)
    car = one(12.0, -1.0, 0.0, 0.0)
    straight = time_to_collision_many(ego, car)[0]
    curved = time_to_collision_curved_many(ego, speed / radius, 0.0, car, 0.0)[0]
    assert 2.0 < straight < 2.5
    assert curved == math.inf


def test_a_bicycle_following_round_a_bend_is_seen() -> None:
    # both on a 15 m left-hand arc; the bicycle 8 m (arc length) behind the cybercar's
    # centre, riding 2 m/s faster: contact when the 8 m less the half lengths is made up
    radius = 15.0
    behind = 8.0 / radius
    ego = one(0.0, 0.0, 0.0, 3.0, 3.0, 1.6)
    bike = one(radius * math.sin(-behind), radius * (1 - math.cos(-behind)), -behind, 5.0,
               1.8, 0.65)
    gap = 8.0 - 1.5 - 0.9
    curved = time_to_collision_curved_many(ego, 3.0 / radius, 0.0, bike, 5.0 / radius)[0]
    straight = time_to_collision_many(ego, bike)[0]
    # along the arc the chord between the centres is shorter than the arc: within 2 %
    assert curved == pytest.approx(gap / 2.0, rel=0.02)
    assert straight == math.inf or straight > curved + 1.0


def test_a_turn_ends_after_what_is_left_of_it() -> None:
    # a car turning left at 0.5 rad/s, 5 m/s: after a quarter turn (pi s) it drives north
    # from (10, 10); a car standing on that line 20 m further on is met 4 s later
    rate, speed = 0.5, 5.0
    car = one(0.0, 0.0, 0.0, speed, 0.1, 0.1)
    target = one(10.0, 30.0, 0.0, 0.0, 1.0, 1.0)
    ttc = time_to_collision_curved_many(car, rate, 0.0, target, 0.0)[0]
    reach = 20.0 - 0.5 - 0.05  # the target's half side, the car's half length
    assert ttc == pytest.approx(math.pi + reach / speed, abs=0.01)
    # with no turn left it drives straight east, past the target
    assert time_to_collision_curved_many(car, rate, 0.0, target, 0.0,
                                         ego_turn_left_rad=0.0)[0] == math.inf


def test_a_pedestrian_walks_straight_whatever_its_yaw_rate() -> None:
    ego = one(0.0, 0.0, 0.0, 0.0, 3.0, 1.6)
    walker = one(0.0, -6.0, math.pi / 2, 1.5, 0.5, 0.5, circle=True)
    assert (time_to_collision_curved_many(ego, 0.0, 0.0, walker, 2.0)[0]
            == pytest.approx(time_to_collision_many(ego, walker)[0], abs=1e-9))


def test_the_pivot_swings_the_front_out() -> None:
    # a cybercar turning about its rear axle 1 m behind its centre: its front swings into
    # a post beside the arc that the centre would pass
    ego = one(0.0, 0.0, 0.0, 3.0, 3.0, 1.6)
    post = one(3.0, 1.45, 0.0, 0.0, 0.2, 0.2)
    about_centre = time_to_collision_curved_many(ego, 0.6, 0.0, post, 0.0)[0]
    about_axle = time_to_collision_curved_many(ego, 0.6, 1.0, post, 0.0)[0]
    assert about_axle < about_centre


def neighbour_rows(t: np.ndarray, headings: dict[str, np.ndarray]) -> dict[str, object]:
    n = len(t) * len(headings)
    return {"t": np.tile(t, len(headings)),
            "other": [name for name in headings for _ in t],
            "kind": ["passenger"] * n, "x": np.zeros(n), "y": np.zeros(n),
            "heading": np.concatenate(list(headings.values())), "speed": np.ones(n),
            "length": np.full(n, 4.0), "width": np.full(n, 1.8)}


def test_a_held_turn_gives_its_yaw_rate_and_what_is_left_of_a_quarter_turn() -> None:
    t = np.round(np.arange(0.0, 4.01, 0.1), 10)
    # one turning left at 0.2 rad/s, one right at 0.2 rad/s across +-pi
    users = as_neighbour_arrays(neighbour_rows(t, {
        "car": 0.2 * t, "bus": np.angle(np.exp(1j * (math.pi - 0.1 - 0.2 * t)))}))
    rate, left = road_user_turns(users, window_s=0.5, history_s=3.0)
    car, bus = users.other == "car", users.other == "bus"
    assert rate[car][0] == 0.0 and left[car][0] == pytest.approx(MAX_TURN_RAD)
    held = users.t >= 1.0 - 1e-9  # both windows within the run
    np.testing.assert_allclose(rate[car & held], 0.2, atol=1e-9)
    np.testing.assert_allclose(rate[bus & held], -0.2, atol=1e-9)
    # 0.2 rad/s for 3 s is 0.6 rad turned: a quarter turn less that is left
    late = users.t >= 3.0 - 1e-9
    np.testing.assert_allclose(left[car & late], MAX_TURN_RAD - 0.6, atol=1e-9)


def test_a_kink_of_a_lane_is_no_turn() -> None:
    # the heading steps by 20 degrees in one sample, then stays: no window pair holds it
    t = np.round(np.arange(0.0, 3.01, 0.1), 10)
    users = as_neighbour_arrays(neighbour_rows(t, {"car": np.where(t < 1.5, 0.0, 0.35)}))
    rate, _ = road_user_turns(users, window_s=0.5)
    assert np.all(rate == 0.0)


def test_ego_yaw_rate_and_the_samples_of_a_run() -> None:
    t = np.arange(0.0, 10.0, 1 / 30)
    radius, speed = 12.0, 3.0
    angle = speed / radius * t
    outline = Outline(3.0, 1.6, 0.5)
    ego = EgoTrack(t, radius * np.sin(angle), radius * (1 - np.cos(angle)), angle,
                   np.full(len(t), speed), outline)
    rate, left = ego_turns(ego, [1.0, 5.0])
    np.testing.assert_allclose(rate, speed / radius, rtol=1e-9)
    # 0.25 rad/s: 0.25 rad turned in the first second, 0.75 rad in the 3 s before 5 s
    np.testing.assert_allclose(left, [MAX_TURN_RAD - 0.25, MAX_TURN_RAD - 0.75], atol=1e-6)
    # a car standing on the tangent of the circle at t = 2 s, 8 m ahead, outside it
    h = speed / radius * 2.0
    ex, ey = radius * math.sin(h), radius * (1 - math.cos(h))
    cx, cy = ex + 8.0 * math.cos(h) + 1.2 * math.sin(h), ey + 8.0 * math.sin(h) - 1.2 * math.cos(h)
    rows = {"t": [2.0], "other": ["car"], "kind": ["passenger"], "x": [cx], "y": [cy],
            "heading": [h], "speed": [0.0], "length": [4.0], "width": [1.8]}
    samples = curved_ttc_samples(ego, rows)
    assert samples.ttc[0] == math.inf
    assert samples.ego_speed[0] == pytest.approx(speed)


def test_edge_cases_a_yaw_rate_of_almost_nothing_an_endless_horizon_touching_now() -> None:
    ego = one(0.0, 0.0, 1.0, 10.0)
    car = one(60.0 * math.cos(1.0), 60.0 * math.sin(1.0), 1.0, 0.0)
    straight = time_to_collision_many(ego, car)[0]
    for rate in (1e-9, 1e-13, 1e-17, 1e-300):  # no cancellation in the arc's chord
        assert time_to_collision_curved_many(ego, rate, 0.0, car, 0.0)[0] == pytest.approx(
            straight, abs=1e-6)
    oncoming = one(30.0, 0.0, math.pi, 10.0)
    ahead = one(0.0, 0.0, 0.0, 15.0)
    assert time_to_collision_curved_many(ahead, 0.2, 0.0, oncoming, 0.0, math.inf)[0] < 2.0
    assert time_to_collision_curved_many(ahead, 0.0, 0.0, oncoming, 0.0, math.inf)[0] == (
        pytest.approx(time_to_collision_many(ahead, oncoming, math.inf)[0], abs=1e-9))
    # a corner 2 mm inside a standing car, while spinning: touching now is 0
    spinning = one(0.0, 0.0, 0.0, 0.0, 4.0, 2.0)
    beside = one(0.0, 1.0 + 0.9 - 0.002, 0.0, 0.0, 4.0, 1.8)
    assert footprint_gaps(spinning, beside)[0] == 0.0
    assert time_to_collision_curved_many(spinning, 1.0, 0.0, beside, 0.0)[0] == 0.0
    assert time_to_collision_curved_many(spinning, 1.0, 0.0, beside, 0.0, 0.0)[0] == 0.0
    with pytest.raises(ValueError, match="finite"):
        time_to_collision_curved_many(ego, math.nan, 0.0, car, 0.0)
