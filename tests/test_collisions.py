"""Every collision explained, end to end (SUMO-backed): a pedestrian walks into a standing
cybercar; its `collision` event says where and what it was, the summary counts it by class,
`cosim analyse` derives the same summary from the records, and the report lists it."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from cosim.analysis import analyse
from cosim.metrics.collisions import COLLISION_CLASSES
from cosim.results.records import read_events
from cosim.results.report import collisions_table
from cosim.scenario import load_scenario
from cosim.simulation import WALL_CLOCK_FIELDS, run_scenario
from tests.conftest import STRAIGHT_NET

# The cybercar departs at 0 and stands still for its 5 s of calibration at the start of
# the straight road (M at x = 0, its front at 2.05 m). A scripted pedestrian, 4.17 m to its
# right at x = 1, walks across its path at 1.39 m/s from t = 0.5 s: it reaches the
# cybercar's right side (0.6 m off the path, its radius 0.24 m) after (4.17 - 0.84) / 1.39
# = 2.4 s, at t = 2.9 s, while the cybercar stands.
SCENARIO = f"""\
name: walked_into
network: {STRAIGHT_NET}
poles: {STRAIGHT_NET.parent / 'poles.geojson'}
duration_s: 8
seed: 1
cybercars:
  - id: cc
    route: {{edges: [road]}}
events:
  - type: pedestrian_crossing
    id: walker
    cybercar: cc
    at_path_distance_m: 1.0
    side: near
    speed_mps: 1.39
    trigger: {{time_s: 0.5}}
"""


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    directory = tmp_path_factory.mktemp("collisions")
    path = directory / "walked_into.yaml"
    path.write_text(SCENARIO)
    run_scenario(load_scenario(path), directory / "run", source=path)
    return directory / "run"


def collisions(run_dir: Path) -> list[dict[str, Any]]:
    return [e for e in read_events(run_dir) if e["type"] == "collision"]


def test_a_pedestrian_walking_into_a_standing_cybercar_is_explained(run_dir: Path) -> None:
    [event] = collisions(run_dir)
    assert event["other"] == "walker" and event["kind"] == "pedestrian"
    assert event["t"] == pytest.approx(2.9, abs=0.15)
    assert event["cybercar_speed_mps"] < 0.1 and event["cybercar_closing_mps"] < 0.1
    assert event["other_speed_mps"] == pytest.approx(1.39)
    assert event["collision_class"] == "pedestrian_into_standing"
    # SUMO has the scripted person on a lane of the straight road; cosim moves it, so SUMO
    # never jams it and its stand is no evidence
    assert event["lane"] in ("road_0", "road_1")
    assert event["lane_type"] == {"road_0": "sidewalk", "road_1": "lane"}[event["lane"]]
    assert event["jammed"] is False and event["other_stood_s"] is None


def test_the_summary_counts_it_by_class(run_dir: Path) -> None:
    safety = json.loads((run_dir / "summary.json").read_text())["cybercars"]["cc"]["safety"]
    assert safety["collisions"] == 1 and safety["collisions_at_fault"] == 0
    assert safety["collisions_by_class"] == {
        name: int(name == "pedestrian_into_standing") for name in COLLISION_CLASSES}


def test_analyse_derives_the_same_summary_from_the_records(run_dir: Path) -> None:
    written = json.loads((run_dir / "summary.json").read_text())
    derived = analyse(run_dir).summary.to_json()
    for key in WALL_CLOCK_FIELDS:
        written.pop(key)
        derived.pop(key)
    assert derived == written


def test_the_report_lists_it(run_dir: Path) -> None:
    events = read_events(run_dir)
    html = collisions_table(events, ["cc"])
    assert '<td class="text">walker</td>' in html
    assert '<td class="text">pedestrian_into_standing</td>' in html
    # the counts by class: one pedestrian into the standing cybercar, nothing else
    assert "<th>pedestrian into standing</th>" in html
    assert '<tr><td class="text">cc</td><td>0</td><td>0</td><td>0</td><td>0</td><td>1</td>' in html
