"""How far around each cybercar SUMO's road users are read: as far as its sensors see,
whatever their range, and no farther for persons."""

import math
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from cosim.prepare import prepare
from cosim.scenario import load_scenario
from cosim.simulation import TTC_RADIUS_M, run_scenario, sensing_radii
from cosim.world.vehicle import sensor_reach_m
from tests.conftest import SCENARIOS, write_tiny_scenario

CPLA = SCENARIOS / "anticollision" / "cpla.yaml"


def test_the_radii_cover_the_reach_the_motion_and_the_largest_road_users() -> None:
    persons, vehicles = sensing_radii(20.1, 0.5, 0.24, 5.08)
    assert persons == pytest.approx(20.84)
    assert vehicles == TTC_RADIUS_M == 30.0  # a car's body is covered well within 30 m
    # a 12 m bus: its rear can be in the scanner's view while its front bumper is 32 m away
    assert sensing_radii(20.1, 0.5, 0.24, math.hypot(12.0, 1.25))[1] == pytest.approx(
        20.6 + math.hypot(12.0, 1.25))
    # a 50 m scanner: persons read to 50.8 m
    assert sensing_radii(50.1, 0.5, 0.24, 5.08) == pytest.approx((50.84, 55.68))


@pytest.mark.parametrize(("max_range", "reach"), [(20.0, 20.1), (50.0, 50.1), (1.5, 4.45)])
def test_the_sensors_reach_is_measured_from_sumos_position_of_the_cybercar(
        max_range: float, reach: float) -> None:
    # the default scanner sits 0.1 m behind the front bumper; with a short scanner the
    # proximity ring's rear corner transducers (2 m, 2.45 m behind the front bumper) reach
    # farthest
    scenario = load_scenario(CPLA, {"cybercars.0.sensors.ladar.max_range_m": max_range})
    body = prepare(scenario).cybercars[0].body
    assert sensor_reach_m(body) == pytest.approx(reach, abs=0.01)


def first_gap_m(tmp_path: Path, max_range: float) -> float:
    """The corridor's first finite gap to the walker ahead on cpla (anticollision and
    scanner ranges both `max_range`)."""
    scenario = load_scenario(CPLA, {"duration_s": 30.0,
                                    "cybercars.0.sensors.ladar.max_range_m": max_range,
                                    "cybercars.0.anticollision.range_m": max_range})
    out = tmp_path / f"range-{max_range:g}"
    run_scenario(scenario, out)
    gap = pq.read_table(out / "trajectories.parquet", columns=["obstacle_gap"])
    g = gap["obstacle_gap"].to_numpy()
    return float(g[np.isfinite(g)][0])


def test_a_long_range_scanner_sees_as_far_as_its_range(tmp_path: Path) -> None:
    # the walker starts 60 m ahead: a 50 m scanner sees it from 50 m, not from the 30 m
    # a fixed reading radius would cut at
    assert first_gap_m(tmp_path, 50.0) > 48.0
    assert 18.0 < first_gap_m(tmp_path, 20.0) <= 20.0


BUS_ROUTES = """<routes>
    <vType id="bus12" vClass="bus" length="15.0" width="2.5"/>
    <vehicle id="bus" type="bus12" depart="2" departSpeed="max">
        <route edges="w2c c2e e2x"/>
    </vehicle>
</routes>
"""


def test_a_bus_longer_than_any_before_widens_the_vehicles_radius(tmp_path: Path) -> None:
    # a 15 m bus comes up behind a standing cybercar: it is read from 20.6 m + its 15.2 m
    # (its rear can be in the scanner's view then), not from 30 m
    (tmp_path / "bus.rou.xml").write_text(BUS_ROUTES)
    scenario_file = write_tiny_scenario(tmp_path, duration_s=20,
                                        demand="route_files: [bus.rou.xml]",
                                        cybercars=(("cc0", "{edges: [c2e, e2x]}", 2),))
    scenario = load_scenario(scenario_file)
    run_scenario(scenario, tmp_path / "run")
    body = prepare(scenario).cybercars[0].body
    wanted = sensing_radii(sensor_reach_m(body), body.vehicle.max_speed_mps * 0.1, 0.24,
                           math.hypot(15.0, 1.25))[1]
    assert wanted == pytest.approx(35.65, abs=0.01)
    ego = pq.read_table(tmp_path / "run" / "trajectories.parquet").to_pandas()
    ego = ego[ego.cybercar == "cc0"].set_index("t")
    bus = pq.read_table(tmp_path / "run" / "neighbours.parquet").to_pandas()
    bus = bus[bus.other == "bus"]
    assert len(bus) > 0
    at = ego.reindex(bus.t, method="nearest")
    a = body.vehicle.rear_axle_to_front_m
    front_x = bus.x.to_numpy() + 0.5 * bus.length.to_numpy() * np.cos(bus.heading.to_numpy())
    front_y = bus.y.to_numpy() + 0.5 * bus.length.to_numpy() * np.sin(bus.heading.to_numpy())
    gap = np.hypot(front_x - (at.x.to_numpy() + a * np.cos(at.heading.to_numpy())),
                   front_y - (at.y.to_numpy() + a * np.sin(at.heading.to_numpy())))
    assert 30.5 < gap.max() <= wanted + 1e-6
