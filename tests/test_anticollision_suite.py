"""The Euro NCAP-style scenarios of scenarios/anticollision: anticollision on avoids the
pedestrian, off strikes it (so these tests can fail)."""

import json
from pathlib import Path
from typing import Any

import pytest

from cosim.scenario import load_scenario
from cosim.simulation import run_scenario
from tests.conftest import SCENARIOS

SUITE = SCENARIOS / "anticollision"


def run(tmp_path: Path, name: str, speed: float, enabled: bool) -> dict[str, Any]:
    scenario = load_scenario(SUITE / f"{name}.yaml", {
        "cybercars.0.cruise_speed_mps": speed,
        "cybercars.0.anticollision.enabled": enabled})
    out = tmp_path / f"{name}-{speed}-{enabled}"
    run_scenario(scenario, out)
    return json.loads((out / "summary.json").read_text())["cybercars"]["cc0"]["safety"]


@pytest.mark.parametrize(("name", "speed"), [("cpna50", 4.0), ("cpfa50", 6.0), ("cpla", 4.0)])
def test_anticollision_avoids_what_it_would_otherwise_strike(tmp_path: Path, name: str,
                                                             speed: float) -> None:
    on = run(tmp_path, name, speed, True)
    off = run(tmp_path, name, speed, False)
    assert off["collisions_at_fault"] == 1
    assert off["min_distance_pedestrian_m"] == 0.0
    assert on["collisions_at_fault"] == 0
    assert on["min_distance_pedestrian_m"] > 0.5
    assert on["min_ttc_s"] > 1.0


@pytest.mark.slow
@pytest.mark.parametrize("name", ["cpna25", "cpna50", "cpna75", "cpfa50", "cpnc50", "cpla"])
@pytest.mark.parametrize("speed", [2.0, 3.0, 4.0, 5.0, 6.0])
def test_the_whole_suite(tmp_path: Path, name: str, speed: float) -> None:
    on = run(tmp_path, name, speed, True)
    off = run(tmp_path, name, speed, False)
    assert off["collisions_at_fault"] == 1
    assert on["collisions_at_fault"] == 0
