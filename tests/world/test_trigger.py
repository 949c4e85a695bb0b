"""The time-to-arrival trigger: time to reach a point driving the planned speed profile."""

import json
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from cosim.compile import vehicle_params
from cosim.events import path_frame
from cosim.events.arrival import MOVING_MPS, speed_plan, time_to_reach
from cosim.geometry import polyline_lengths
from cosim.messages import PathMessage
from cosim.prepare import plan_cybercars
from cosim.scenario import load_scenario
from cosim.simulation import run_scenario
from cosim.world.network import load_network
from tests.conftest import LOOP, TINY_NET

ACCEL = 0.8
"""The default comfortable acceleration of the guidance [m/s^2]."""


def straight(speed_of_s: Callable[[float], float], length: float = 200.0,
             loop: bool = False) -> PathMessage:
    """A path along +x with speeds `speed_of_s(s)` at its poses, 0.5 m apart (as a loop, a
    lap of `length`: only arc lengths and speeds matter to a speed plan)."""
    x = np.linspace(0.0, length, int(length / 0.5) + 1)
    y = np.zeros_like(x)
    speed = np.array([speed_of_s(s) for s in x], dtype=np.float64)
    return PathMessage(0.0, polyline_lengths(x, y), x, y, np.zeros_like(x), np.zeros_like(x),
                       speed, loop)


def cruise(speed: float, length: float = 200.0) -> PathMessage:
    """An open straight at `speed`, stopping at its end."""
    return straight(lambda s: speed if s < length else 0.0, length)


def circle(circumference: float, speed: float) -> PathMessage:
    """A closed circle driven at `speed` (its last pose is its first)."""
    angle = np.linspace(0.0, 2.0 * math.pi, int(circumference / 0.5) + 1)
    radius = circumference / (2.0 * math.pi)
    x, y = radius * np.cos(angle), radius * np.sin(angle)
    x[-1], y[-1] = x[0], y[0]
    s = polyline_lengths(x, y)
    return PathMessage(0.0, s, x, y, angle + 0.5 * math.pi, np.full_like(x, 1.0 / radius),
                       np.full_like(x, speed), True)


@pytest.mark.parametrize("speed", [1.0, 2.0, 4.0, 6.0])
def test_on_a_straight_at_the_planned_speed_it_is_the_gap_over_the_speed(speed: float) -> None:
    plan = speed_plan(cruise(speed), ACCEL)
    assert time_to_reach(plan, 10.3, speed, 150.0) == pytest.approx(139.7 / speed, rel=1e-12)


def test_a_wheel_larger_than_nominal_drives_the_profile_that_much_faster() -> None:
    # the speed loop holds the measured speed on 4 m/s: with a 0.231 m wheel read as 0.23 m
    # the true speed is 4 x 0.231 / 0.23, and the time is still the gap over it
    scale = 0.231 / 0.23
    plan = speed_plan(cruise(4.0), ACCEL, scale)
    assert time_to_reach(plan, 20.0, 4.0 * scale, 120.0) == pytest.approx(100.0 / (4.0 * scale))


def test_a_slow_cybercar_accelerates_to_its_profile_first() -> None:
    plan = speed_plan(cruise(4.0), ACCEL)
    # 1 -> 4 m/s at 0.8 m/s^2: (16 - 1) / 1.6 = 9.375 m in 3 / 0.8 = 3.75 s; 40.625 m at 4 m/s
    assert time_to_reach(plan, 10.0, 1.0, 60.0) == pytest.approx(3.75 + 40.625 / 4.0)
    # a point within the launch: 5 m from 1 m/s reaches sqrt(1 + 2 x 0.8 x 5) = 3 m/s
    assert time_to_reach(plan, 10.0, 1.0, 15.0) == pytest.approx((3.0 - 1.0) / 0.8)
    # at 1.5 m/s^2 it joins after 15 / 3 = 5 m, in 2 s
    assert time_to_reach(speed_plan(cruise(4.0), 1.5), 10.0, 1.0, 60.0) == pytest.approx(
        2.0 + 45.0 / 4.0)


def bend_profile(s: float) -> float:
    """4 m/s, braking at 1 m/s^2 from s = 54 m to 2 m/s through a bend on [60, 70] m; the
    profile allows 4 m/s at once after it (the cybercar's acceleration is the plan's)."""
    if 60.0 <= s <= 70.0:
        return 2.0
    if 54.0 <= s < 60.0:
        return math.sqrt(4.0 + 2.0 * 1.0 * (60.0 - s))
    return 4.0 if s < 200.0 else 0.0


def test_a_profile_slowing_for_a_bend_before_the_crossing_takes_longer() -> None:
    plan = speed_plan(straight(bend_profile), ACCEL)
    # crossing at 80 m, cybercar at 30 m at 4 m/s: 24 m at 4 (6 s), braking 4 -> 2 (2 s),
    # the bend at 2 (5 s), 2 -> 4 at 0.8 m/s^2 over 7.5 m (2.5 s), 2.5 m at 4 (0.625 s)
    expected = 6.0 + 2.0 + 5.0 + 2.5 + 0.625
    assert time_to_reach(plan, 30.0, 4.0, 80.0) == pytest.approx(expected, rel=1e-9)
    assert expected > (80.0 - 30.0) / 4.0
    # in the bend at 2 m/s it will speed up: shorter than the constant-speed 15 / 2 = 7.5 s
    assert time_to_reach(plan, 65.0, 2.0, 80.0) == pytest.approx(2.5 + 2.5 + 0.625)


def test_a_cybercar_above_its_profile_is_taken_to_be_on_it() -> None:
    plan = speed_plan(straight(bend_profile), ACCEL)
    assert time_to_reach(plan, 65.0, 3.0, 80.0) == pytest.approx(2.5 + 2.5 + 0.625)


def test_on_a_loop_the_point_is_always_ahead_within_a_lap() -> None:
    path = circle(100.0, 3.0)
    lap = path.length_m
    plan = speed_plan(path, ACCEL)
    assert time_to_reach(plan, 90.0, 3.0, 10.0) == pytest.approx((lap - 90.0 + 10.0) / 3.0)
    # just passed: the next lap
    assert time_to_reach(plan, 50.0, 3.0, 49.0) == pytest.approx((lap - 1.0) / 3.0)
    # a path distance counted on from an earlier lap is the same point
    assert time_to_reach(plan, 90.0 + lap, 3.0, 10.0) == pytest.approx((lap - 80.0) / 3.0)
    # a launch across the end of the lap: 1 -> 3 m/s over (9 - 1) / 1.6 = 5 m in 2.5 s
    assert time_to_reach(plan, lap - 2.0, 1.0, 20.0) == pytest.approx(2.5 + 17.0 / 3.0)


def test_on_a_loop_the_profile_of_the_lap_before_carries_over() -> None:
    # slow (1 m/s) on the last 10 m of each lap, up to its last pose at 99.5 m: at the start
    # of the next lap the cybercar is still accelerating (1 -> 3 m/s over 5 m), whatever the
    # profile allows there
    path = straight(lambda s: 1.0 if 90.0 <= s < 100.0 else 3.0, 100.0, loop=True)
    plan = speed_plan(path, ACCEL)
    assert plan.speed_mps[0] == pytest.approx(math.sqrt(1.0 + 2.0 * ACCEL * 0.5))
    assert time_to_reach(plan, 95.0, 1.0, 20.0) == pytest.approx(4.5 + 2.5 + 15.5 / 3.0)


def test_no_arrival_for_a_standing_cybercar_a_passed_point_or_a_stop_before_it() -> None:
    plan = speed_plan(cruise(4.0), ACCEL)
    # standing (at its departure, behind an obstacle, in degraded mode): no time to arrival
    assert time_to_reach(plan, 10.0, 0.0, 60.0) == math.inf
    assert time_to_reach(plan, 10.0, 0.5 * MOVING_MPS, 60.0) == math.inf
    assert math.isfinite(time_to_reach(plan, 10.0, MOVING_MPS, 60.0))
    # an open path: behind it, or beyond the path's end
    assert time_to_reach(plan, 60.5, 4.0, 60.0) == math.inf
    assert time_to_reach(plan, 10.0, 4.0, 200.5) == math.inf
    assert time_to_reach(plan, 60.0, 4.0, 60.0) == 0.0
    # the end of the path, where the profile falls to 0: braking from 4 at 1 m/s^2 over 8 m
    ends = speed_plan(straight(lambda s: min(4.0, math.sqrt(2.0 * max(200.0 - s, 0.0)))),
                      ACCEL)
    assert time_to_reach(ends, 100.0, 4.0, 200.0) == pytest.approx(92.0 / 4.0 + 4.0)
    # a profile that stands still on the way never gets there
    halted = speed_plan(straight(lambda s: 0.0 if 50.0 <= s <= 51.0 else 4.0), ACCEL)
    assert time_to_reach(halted, 10.0, 4.0, 49.0) == pytest.approx(39.0 / 4.0)
    assert time_to_reach(halted, 10.0, 4.0, 60.0) == math.inf


def test_impossible_plans_are_refused() -> None:
    with pytest.raises(ValueError, match="must be > 0"):
        speed_plan(cruise(4.0), 0.0)
    with pytest.raises(ValueError, match="must be > 0"):
        speed_plan(cruise(4.0), ACCEL, -1.0)


def front_arrival_s(run: Path, path: PathMessage, at_m: float, front_m: float) -> float:
    """When the cybercar's front first reaches the path's normal at `at_m` [s]."""
    table = pq.read_table(run / "trajectories.parquet").to_pandas()
    frame = path_frame(path, at_m)
    fx = table.x + front_m * np.cos(table.heading)
    fy = table.y + front_m * np.sin(table.heading)
    along = ((fx - frame.x_m) * frame.ux + (fy - frame.y_m) * frame.uy).to_numpy()
    near = np.hypot(fx - frame.x_m, fy - frame.y_m).to_numpy() < 10.0
    i = int(np.flatnonzero(near & (along >= 0.0))[0])
    t = table.t.to_numpy()
    return float(t[i - 1] + (t[i] - t[i - 1]) * -along[i - 1] / (along[i] - along[i - 1]))


def test_a_pedestrian_crossing_after_a_bend_meets_the_cybercar(tmp_path: Path) -> None:
    # tiny's block, counter-clockwise from N: bends at P (about 86-98 m, down to 2.2 m/s)
    # and at Q (167-180 m, 1.7 m/s); crossings 12 m and 10 m after them, where the cybercar
    # is still accelerating when its pedestrian must start. The constant-speed estimate
    # started both more than 1.1 s late (the cybercar passed first).
    crossings = {"after_p": 110.0, "after_q": 190.0}
    events = "".join(
        f"  - {{type: pedestrian_crossing, id: {name}, cybercar: cc0, at_path_distance_m: {at},"
        " side: near, speed_mps: 1.39, overlap: 0.5, trigger: {time_to_arrival_s: 4.0}}\n"
        for name, at in crossings.items())
    source = tmp_path / "bend.yaml"
    source.write_text(
        f"name: bend\nnetwork: {TINY_NET}\npoles: {TINY_NET.parent / 'poles.geojson'}\n"
        f"duration_s: 60\nseed: 1\ncybercars:\n  - id: cc0\n    route: {LOOP}\n"
        "    cruise_speed_mps: 4.0\n    localisation: {mode: ground_truth}\n"
        f"    anticollision: {{enabled: false}}\nevents:\n{events}")
    scenario = load_scenario(source)
    run = tmp_path / "run"
    run_scenario(scenario, run)
    (planned,) = plan_cybercars(scenario, load_network(scenario.network), source)
    front = vehicle_params(scenario.cybercars[0].vehicle).rear_axle_to_front_m
    records = [json.loads(line) for line in (run / "events.jsonl").read_text().splitlines()]
    started = {e["actor"]: e["t"] for e in records if e["type"] == "actor_start"}
    for name, at in crossings.items():
        # the pedestrian walks 4 s to its impact point; the cybercar's front gets there
        # within 0.35 s of it (the trigger fires on a 0.1 s step, and the cybercar drives
        # the bend a little slower than its profile)
        meets = front_arrival_s(run, planned.message, at, front)
        assert meets - (started[name] + 4.0) == pytest.approx(0.0, abs=0.35), name
