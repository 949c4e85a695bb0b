"""SUMO alone: the cybercars' stand-ins drive the cybercars' routes, with the same demand."""

import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from cosim.baseline import STAND_IN_TYPE, run_sumo_alone, write_stand_ins
from cosim.scenario import load_scenario
from tests.conftest import TINY_NET


@pytest.fixture
def tiny(tmp_path: Path) -> Path:
    path = tmp_path / "tiny.yaml"
    path.write_text(f"""\
name: tiny
network: {TINY_NET}
poles: {TINY_NET.parent / "poles.geojson"}
duration_s: 60
seed: 5
demand: {{pedestrians_per_hour: 600, vehicles_per_hour: 200}}
cybercars:
  - id: late
    route: {{edges: [w2c, c2e, e2x]}}
    depart_s: 12
    cruise_speed_mps: 3.0
  - id: early
    route: {{edges: [n2p, p2q, q2r, r2n], loop: true}}
    depart_s: 3
    vehicle: {{length_m: 3.1}}
""")
    return path


def test_stand_ins_take_the_cybercars_routes_sizes_and_departures(tiny: Path,
                                                                  tmp_path: Path) -> None:
    scenario = load_scenario(tiny)
    root = ET.parse(write_stand_ins(scenario, tmp_path / "si.rou.xml")).getroot()
    types = {t.get("id"): t for t in root.iter("vType")}
    assert len(types) == 2 and all(k.startswith(STAND_IN_TYPE) for k in types)
    vehicles = root.findall("vehicle")
    # sorted by departure, as SUMO wants its route files
    assert [v.get("id") for v in vehicles] == ["early", "late"]
    assert [float(v.get("depart", "nan")) for v in vehicles] == [3.0, 12.0]
    early, late = vehicles
    assert early.find("route").get("edges") == "n2p p2q q2r r2n"  # type: ignore[union-attr]
    # a looping cybercar's stand-in goes round for the whole run: 60 s at 4 m/s
    laps = int(early.find("route").get("repeat"))  # type: ignore[union-attr]
    assert laps >= 1
    assert late.find("route").get("repeat") is None  # type: ignore[union-attr]
    assert late.find("route").get("edges") == "w2c c2e e2x"  # type: ignore[union-attr]
    late_type = types[late.get("type")]
    assert float(late_type.get("maxSpeed", "nan")) == 3.0
    assert late_type.get("vClass") == "custom1"
    assert float(types[early.get("type")].get("length", "nan")) == pytest.approx(3.1)


def test_sumo_alone_runs_the_demand_with_the_stand_ins(tiny: Path, tmp_path: Path) -> None:
    scenario = load_scenario(tiny)
    run = run_sumo_alone(scenario, tmp_path / "alone")
    assert run.steps == 600
    ends_s = run.step_end_wall_s  # when each step ended, from the start of the run
    assert len(ends_s) == 600 and ends_s == sorted(ends_s)
    total_s = run.wall_s
    assert total_s == ends_s[-1] > 0.0  # the run's time is that of its last step
    assert run.max_persons > 0
    assert run.stand_ins_departed == ("early", "late")
    assert run.max_vehicles >= 2
    # the same demand as the co-simulation would generate: the same trip files
    assert (tmp_path / "alone" / "demand" / "pedestrians.rou.xml").is_file()
