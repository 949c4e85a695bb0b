"""The default scenario: both cybercars cross the old town through the pedestrian zone."""

import json
from pathlib import Path
from typing import Any

import pytest

from cosim.scenario import load_scenario
from cosim.simulation import run_scenario
from cosim.world.network import CYBERCAR_VCLASS, load_network
from tests.conftest import SCENARIOS


@pytest.fixture(scope="module")
def demo_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = SCENARIOS / "demo.yaml"
    run_dir = tmp_path_factory.mktemp("demo")
    run_scenario(load_scenario(path), run_dir, source=path)
    return run_dir


def summary_of(run_dir: Path) -> dict[str, Any]:
    return json.loads((run_dir / "summary.json").read_text())


def test_demo_has_cybercars_among_pedestrians_cars_and_bicycles(demo_run: Path) -> None:
    summary = summary_of(demo_run)
    assert len(summary["cybercars"]) >= 2
    assert summary["sumo"]["max_persons"] > 100
    assert summary["sumo"]["max_vehicles"] > 10
    demand = {p.name for p in (demo_run / "demand").iterdir()}
    assert demand == {"pedestrians.rou.xml", "vehicles.rou.xml", "bicycles.rou.xml"}


def test_demo_cybercars_cross_the_pedestrian_zone_and_complete(demo_run: Path) -> None:
    net = load_network(load_scenario(SCENARIOS / "demo.yaml").network).net
    summary = summary_of(demo_run)
    events = [json.loads(line) for line in (demo_run / "events.jsonl").read_text().splitlines()]
    departures = {e["cybercar"]: e["route"] for e in events if e["type"] == "departure"}
    assert set(departures) == set(summary["cybercars"])
    for car, route in departures.items():
        shared = [e for e in route if net.getEdge(e).allows("pedestrian")
                  and net.getEdge(e).allows(CYBERCAR_VCLASS)
                  and not net.getEdge(e).allows("passenger")]
        assert shared, f"{car} does not go through the pedestrian zone"
        metrics = summary["cybercars"][car]
        assert metrics["completed"], car
        assert metrics["distance_m"] == pytest.approx(metrics["path_length_m"], abs=1.0)


@pytest.mark.parametrize("car", ["cc0", "cc1"])
def test_demo_path_tracking_with_ground_truth_pose(demo_run: Path, car: str) -> None:
    metrics = summary_of(demo_run)["cybercars"][car]
    assert metrics["path_lateral_error_rms_m"] <= 0.10
    assert metrics["path_lateral_error_max_m"] <= 0.30


def test_demo_conflicts_are_derived_apart_in_time_order(demo_run: Path) -> None:
    derived = [json.loads(line)
               for line in (demo_run / "conflicts.jsonl").read_text().splitlines()]
    assert {e["type"] for e in derived} == {"conflict"}
    assert [e["t"] for e in derived] == sorted(e["t"] for e in derived)
    counted = sum(c["safety"]["conflicts_ttc_below_1_5s"]
                  for c in summary_of(demo_run)["cybercars"].values())
    assert len(derived) == counted > 0
    assert all(e["min_ttc_s"] < 1.5 and e["end_s"] >= e["t"] for e in derived)


def test_the_readme_shows_what_the_demo_prints(demo_run: Path) -> None:
    """The Quick start's sample output is the demo's, as it runs now (its wall time apart)."""
    from tests.conftest import ROOT

    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    sample = readme.split("<!-- --8<-- [start:demo-output] -->")[1].split("<!-- --8<--")[0]
    summary = summary_of(demo_run)
    sumo = summary["sumo"]
    assert (f"up to {sumo['max_persons']} persons and {sumo['max_vehicles']} vehicles in "
            f"SUMO, {sumo['collisions']} collision(s)") in sample
    rows = {cells[0]: cells[1:] for line in sample.splitlines()
            if len(cells := [c.strip() for c in line.split("│")]) == 9}
    assert sorted(rows) == sorted(summary["cybercars"])
    for car, m in summary["cybercars"].items():
        loc, safety = m["localisation"], m["safety"]
        assert m["completed"]
        assert rows[car] == [
            "arrived", f"{m['distance_m']:.1f}", f"{m['mean_speed_mps']:.2f}",
            f"{m['path_lateral_error_rms_m']:.3f} / {m['path_lateral_error_max_m']:.3f}",
            loc["mode"], f"{loc['position_rmse_m']:.3f} / {loc['position_max_m']:.3f}",
            f"{safety['collisions']} / {safety['collisions_at_fault']}",
            f"{safety['min_ttc_s']:.2f}"]


def test_the_demo_never_drives_above_a_lanes_speed_limit(demo_run: Path) -> None:
    # the pedestrian zone is limited to 15 km/h (4.17 m/s), the cybercars cruise at 4 m/s:
    # the speed loop's overshoot (about 4 %) must stay under the limit
    for car, m in summary_of(demo_run)["cybercars"].items():
        assert m["safety"]["time_above_speed_limit_s"] == 0.0, car
        assert m["safety"]["speed_limit_excess_max_mps"] == 0.0, car
