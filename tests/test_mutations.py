"""Mutated scenarios: whatever a file says, `cosim run` ends with 0 or 2, never a traceback.

A valid scenario (with faults and integrity settings) is mutated at random (a value
replaced by one of another type or out of range, a key removed, a key added) and run. The
run either completes (exit 0, a complete summary.json) or is refused (exit 2, one line on
stderr, and no run directory that claims to be complete).
"""

import json
import os
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cosim.cli import main
from tests.conftest import TINY_NET

VALID: dict[str, Any] = {
    "name": "mutant",
    "network": str(TINY_NET),
    "poles": str(TINY_NET.parent / "poles.geojson"),
    "duration_s": 4,
    "seed": 1,
    "demand": {"pedestrians_per_hour": 0},
    "cybercars": [{"id": "cc0", "route": {"edges": ["w2c", "c2e"]}, "depart_s": 0.5,
                   "cruise_speed_mps": 3.0,
                   "localisation": {"mode": "ekf", "calibration_s": 1.0,
                                    "integrity": {"caution_position_std_m": 0.2}}}],
    "events": [{"type": "stopped_vehicle", "cybercar": "cc0", "at_path_distance_m": 60}],
    "faults": [{"type": "reflective_jackets", "fraction": 0.2},
               {"type": "poles_missing", "zone": {"x_m": 0.0, "y_m": 0.0, "radius_m": 30.0}},
               {"type": "gps_outage", "cybercar": "cc0", "window": {"start_s": 1, "end_s": 3}}],
}
EXAMPLES = int(os.environ.get("COSIM_MUTATIONS", "40"))
"""How many mutants (COSIM_MUTATIONS: more, for a longer search)."""

ODD_VALUES = st.one_of(
    st.none(), st.booleans(), st.integers(-10**12, 10**12),
    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=12),
    st.lists(st.integers(-3, 3), max_size=3), st.dictionaries(st.text(max_size=5),
                                                               st.integers(), max_size=2),
    st.sampled_from(["w2c", "nowhere", "../x.xml", str(TINY_NET), "-1", "1e400", ""]))


def _paths(node: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    out = [prefix] if prefix else []
    if isinstance(node, dict):
        for key, value in node.items():
            out += _paths(value, (*prefix, key))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            out += _paths(value, (*prefix, i))
    return out


def _mutate(data: dict[str, Any], path: tuple[Any, ...], action: str, value: Any) -> None:
    parent: Any = data
    for key in path[:-1]:
        parent = parent[key]
    key = path[-1]
    if action == "replace":
        parent[key] = value
    elif action == "remove":
        del parent[key]
    elif isinstance(parent, dict):  # add a key beside it
        parent[f"{key}_x"] = value


@settings(max_examples=EXAMPLES, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(data=st.data())
def test_a_mutated_scenario_runs_or_is_refused_in_one_line(
        data: st.DataObject, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    scenario = json.loads(json.dumps(VALID))
    paths = _paths(scenario)
    for _ in range(data.draw(st.integers(1, 2), label="mutations")):
        paths = _paths(scenario)
        if not paths:
            break
        path = data.draw(st.sampled_from(paths), label="where")
        action = data.draw(st.sampled_from(["replace", "remove", "add"]), label="action")
        _mutate(scenario, path, action, data.draw(ODD_VALUES, label="value"))
    case = tmp_path / f"case{len(list(tmp_path.iterdir()))}"
    case.mkdir()
    file = case / "mutant.yaml"
    file.write_text(yaml.safe_dump(scenario, allow_unicode=True))
    out = case / "run"
    capsys.readouterr()
    code = main(["run", str(file), "--out", str(out), "--quiet"])
    _, err = capsys.readouterr()
    assert "Traceback" not in err
    summary_file = out / "summary.json"
    if code == 0:
        assert json.loads(summary_file.read_text())["complete"] is True
    else:
        assert code == 2, err
        assert err.count("\n") == 1 and err.startswith("error: "), err
        assert not summary_file.exists() or json.loads(
            summary_file.read_text())["complete"] is False
