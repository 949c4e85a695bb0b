"""Scenario files: schema, defaults, path resolution and one-line errors with line numbers."""

import json
import math
from pathlib import Path

import pytest

from cosim.compile import vehicle_params
from cosim.errors import InputError
from cosim.scenario import Scenario, load_scenario, scenario_json_schema

MINIMAL = """\
name: demo
network: net.xml
duration_s: 600
seed: 1
step_length_s: 0.1
demand:
  pedestrians_per_hour: 1500
  vehicles_per_hour: 300
  bicycles_per_hour: 60
  route_files: []
cybercars:
  - id: cc0
    route: {from_edge: A, to_edge: B}
    depart_s: 5
    cruise_speed_mps: 4.0
    localisation: {mode: ground_truth}
"""


@pytest.fixture
def scenario_dir(tmp_path: Path) -> Path:
    (tmp_path / "net.xml").write_text("<net/>")
    return tmp_path


def write(directory: Path, text: str, name: str = "s.yaml") -> Path:
    path = directory / name
    path.write_text(text)
    return path


def error_of(directory: Path, text: str) -> InputError:
    with pytest.raises(InputError) as info:
        load_scenario(write(directory, text))
    return info.value


def test_the_documented_shape_loads_with_defaults(scenario_dir: Path) -> None:
    scenario = load_scenario(write(scenario_dir, MINIMAL))
    assert scenario.network == (scenario_dir / "net.xml").resolve()
    car = scenario.cybercars[0]
    assert car.route.from_edge == "A" and not car.route.loop
    assert car.vehicle.wheelbase_m == 1.65
    params = vehicle_params(car.vehicle)
    assert params.max_steer_rad == pytest.approx(math.radians(35))
    assert scenario.demand.pedestrians_per_hour == 1500


def test_paths_resolve_against_the_scenario_file_not_the_working_directory(
        scenario_dir: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    sub = scenario_dir / "scenarios"
    sub.mkdir()
    path = write(sub, MINIMAL.replace("network: net.xml", "network: ../net.xml"))
    monkeypatch.chdir("/")
    assert load_scenario(path).network == (scenario_dir / "net.xml").resolve()


def test_overrides_replace_fields_and_are_validated(scenario_dir: Path) -> None:
    path = write(scenario_dir, MINIMAL)
    assert load_scenario(path, {"seed": 42}).seed == 42
    with pytest.raises(InputError, match="seed"):
        load_scenario(path, {"seed": -1})


@pytest.mark.parametrize(("replace", "by", "field", "line", "message"), [
    ("duration_s: 600", "duration_s: -5", "duration_s", 3, "greater than 0"),
    ("duration_s: 600", "duration_s: '600'", "duration_s", 3, "valid number"),
    ("seed: 1", "seed: 1.5", "seed", 4, "valid integer"),
    ("step_length_s: 0.1", "step_length_s: 0.05", "step_length_s", 5, "whole number"),
    ("  vehicles_per_hour: 300", "  vehicle_per_hour: 300", "demand.vehicle_per_hour", 8,
     "did you mean 'vehicles_per_hour'"),
    ("    depart_s: 5", "    depart_s: 700", "cybercars[0].depart_s", 14,
     "it would never drive"),
    ("    depart_s: 5", "    depart_s: 599.95", "cybercars[0].depart_s", 14,
     "after the last step of the run has begun (599.9 s; duration_s 600 s)"),
    ("duration_s: 600", "duration_s: 0.01", "duration_s", 3, "shorter than one SUMO step"),
    ("duration_s: 600", "duration_s: 600.05", "duration_s", 3,
     "not a whole number of SUMO steps of 0.1 s (say 600 s)"),
    ("duration_s: 600", "duration_s: .inf", "duration_s", 3, "finite number"),
    ("duration_s: 600", "duration_s: 604799.95", "duration_s", 3,
     "not a whole number of SUMO steps"),  # half a step off, near the 7-day limit
    ("duration_s: 600", "duration_s: 600\nstop_at_s: 12.34", "stop_at_s", 4,
     "not a whole number of SUMO steps"),
    ("duration_s: 600", "duration_s: 600\nstop_at_s: 601", "stop_at_s", 4,
     "stop_at_s 601 s is after the end of the run (duration_s 600 s)"),
    ("duration_s: 600", "duration_s: 600\nstop_at_s: 0", "stop_at_s", 4, "greater than 0"),
    ("    cruise_speed_mps: 4.0", "    cruise_speed_mps: 9.0", "cybercars[0]", 12,
     "exceeds the vehicle's max_speed_mps"),
    ("    localisation: {mode: ground_truth}", "    localisation: {mode: magic}",
     "cybercars[0].localisation.mode", 16, "ground_truth"),
    ("    route: {from_edge: A, to_edge: B}", "    route: {from_edge: A}",
     "cybercars[0].route", 13, "go together"),
    ("    route: {from_edge: A, to_edge: B}", "    route: {from_edge: A, to_edge: B, edges: [C]}",
     "cybercars[0].route", 13, "not both"),
    ("  - id: cc0", "  - id: 'c c'", "cybercars[0].id", 12, "pattern"),
    ("network: net.xml", "network: missing.xml", "network", 2, "file not found"),
    ("name: demo", "nme: demo", "nme", 1, "did you mean 'name'"),
    ("    localisation: {mode: ground_truth}",
     "    localisation: {mode: ground_truth}\n    anticollision: {proximity_stop_m: 0.6}",
     "cybercars[0].anticollision", 17, "must not exceed proximity_hold_m"),
])
def test_bad_fields_name_the_file_line_and_field(scenario_dir: Path, replace: str, by: str,
                                                 field: str, line: int, message: str) -> None:
    assert replace in MINIMAL
    error = error_of(scenario_dir, MINIMAL.replace(replace, by))
    assert error.field == field
    assert error.line == line
    assert message in error.message
    text = error.one_line()
    assert "\n" not in text
    assert text.startswith(f"{scenario_dir / 's.yaml'}:{line}: {field}: ")


def test_stop_at_is_when_the_run_ends(scenario_dir: Path) -> None:
    path = write(scenario_dir, MINIMAL)
    assert load_scenario(path).end_s == 600.0
    stopped = load_scenario(path, {"stop_at_s": 250})
    assert (stopped.stop_at_s, stopped.duration_s, stopped.end_s) == (250, 600.0, 250)
    assert load_scenario(path, {"stop_at_s": 600.0}).end_s == 600.0


def test_yaml_syntax_error_gives_the_line(scenario_dir: Path) -> None:
    error = error_of(scenario_dir, MINIMAL.replace("seed: 1", "seed: [1"))
    assert "YAML syntax error" in error.message and error.line is not None


def test_a_key_given_twice_is_refused(scenario_dir: Path) -> None:
    error = error_of(scenario_dir, MINIMAL + "seed: 2\n")
    assert "given twice" in error.message and error.line == 17


def test_a_file_that_is_not_a_mapping_is_refused(scenario_dir: Path) -> None:
    assert "YAML mapping" in error_of(scenario_dir, "- a\n- b\n").message


def test_a_missing_scenario_file(scenario_dir: Path) -> None:
    with pytest.raises(InputError, match="file not found"):
        load_scenario(scenario_dir / "nope.yaml")


def test_duplicate_cybercar_ids(scenario_dir: Path) -> None:
    text = MINIMAL + "  - id: cc0\n    route: {edges: [A]}\n"
    assert "used twice" in error_of(scenario_dir, text).message


def test_json_schema_lists_the_sections() -> None:
    schema = scenario_json_schema()
    json.dumps(schema)
    assert {"name", "network", "cybercars", "demand"} <= set(schema["properties"])
    assert schema["additionalProperties"] is False
    assert Scenario.model_fields["step_length_s"].default == 0.1
