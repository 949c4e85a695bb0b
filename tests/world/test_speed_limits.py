"""Legal speed limits: the path's speed keeps headroom under them, and a cybercar told to
cruise faster than a lane allows never drives above its limit."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

import cosim
from cosim.messages import PathMessage
from cosim.metrics.safety import speed_limits_along
from cosim.scenario import CybercarSpec
from cosim.world.central import SPEED_LIMIT_HEADROOM, SPEED_LIMIT_LEAD_S, plan_path
from cosim.world.network import load_network
from tests.conftest import NETWORKS, TINY_NET

# into the tiny network's pedestrian zone (15 km/h) from a 20 km/h street off a 50 km/h one
ZONE_ROUTE = ["x2e", "e2zs", "zone", "zn2p", "p2q"]


def planned_at_6_mps(route: dict[str, object]) -> tuple[PathMessage, np.ndarray]:
    """The path of a cybercar told to cruise at 6 m/s along `route` of the tiny network,
    and the legal limit at each of its poses [m/s]."""
    spec = CybercarSpec.model_validate({"id": "cc", "route": route, "cruise_speed_mps": 6.0,
                                        "vehicle": {"max_speed_mps": 6.5}})
    network = load_network(TINY_NET)
    planned = plan_path(spec, network)
    legal = np.array([network.net.getLane(planned.lane_ids[k]).getSpeed()
                      for k in planned.lane_index])
    return planned.message, legal


def test_the_path_keeps_headroom_under_each_limit_and_meets_a_lower_one_early() -> None:
    path, legal = planned_at_6_mps({"edges": ZONE_ROUTE})
    assert np.all(path.speed_mps <= legal * (1.0 - SPEED_LIMIT_HEADROOM) + 1e-9)
    # the zone's 4.17 m/s holds from SPEED_LIMIT_LEAD_S at the cruise speed before it
    zone = np.flatnonzero(legal < 4.2)
    lead = SPEED_LIMIT_LEAD_S * 6.0
    before = (path.s_m >= path.s_m[zone[0]] - lead + 0.5) & (path.s_m < path.s_m[zone[0]])
    assert before.sum() >= 10
    assert np.all(path.speed_mps[before] <= 4.17 * (1.0 - SPEED_LIMIT_HEADROOM) + 1e-9)


def test_a_cybercar_cruising_above_the_limit_never_drives_above_it(tmp_path: Path) -> None:
    scenario = tmp_path / "zone.yaml"
    scenario.write_text(
        f"name: zone\nnetwork: {TINY_NET}\npoles: {NETWORKS / 'tiny' / 'poles.geojson'}\n"
        "duration_s: 90\nseed: 1\ncybercars:\n"
        f"  - id: cc0\n    route: {{edges: [{', '.join(ZONE_ROUTE)}]}}\n"
        "    cruise_speed_mps: 6.0\n    vehicle: {max_speed_mps: 6.5}\n", encoding="utf-8")
    result = cosim.run(cosim.load_scenario(scenario), tmp_path / "run")
    car = result.summary.cybercars["cc0"]
    assert car.completed
    assert car.safety["time_above_speed_limit_s"] == 0.0
    assert car.safety["speed_limit_excess_max_mps"] == 0.0
    # and it drives close to the limits where it may: within 10 % of 4.17 in the zone
    track = pq.read_table(tmp_path / "run" / "trajectories.parquet").to_pandas()
    paths = pq.read_table(tmp_path / "run" / "paths.parquet").to_pandas()
    limit = speed_limits_along(track.x.to_numpy(), track.y.to_numpy(), paths.x.to_numpy(),
                               paths.y.to_numpy(), paths.s.to_numpy(),
                               paths.speed_limit.to_numpy(), False)
    in_zone = limit < 4.2
    assert track.speed.to_numpy()[in_zone].max() > 0.9 * 4.17
    assert json.loads((tmp_path / "run" / "summary.json").read_text())["cybercars"]["cc0"][
        "safety"]["speed_limit_excess_max_mps"] == 0.0


def test_a_loop_keeps_the_headroom_round_its_join() -> None:
    path, legal = planned_at_6_mps({"edges": ["n2p", "p2q", "q2r", "r2n"], "loop": True})
    assert len(path.speed_mps) == len(path.x_m)
    assert np.all(path.speed_mps <= legal * (1.0 - SPEED_LIMIT_HEADROOM) + 1e-9)
    # the join: the last pose is the first again, at the same speed
    assert path.speed_mps[-1] == pytest.approx(path.speed_mps[0])
