"""The Python API: scenarios loaded and changed in code, runs returned as Python objects."""

import json
from pathlib import Path

import pandas as pd
import pytest

import cosim
from tests.conftest import write_tiny_scenario


@pytest.fixture(scope="module")
def scenario_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_tiny_scenario(tmp_path_factory.mktemp("api"), duration_s=20, seed=3)


@pytest.fixture(scope="module")
def result(scenario_file: Path, tmp_path_factory: pytest.TempPathFactory) -> cosim.Result:
    scenario = cosim.override(cosim.load_scenario(scenario_file),
                              {"cybercars.*.cruise_speed_mps": 3.0})
    return cosim.run(scenario, tmp_path_factory.mktemp("api_run") / "run")


def test_overrides_give_a_new_validated_scenario(scenario_file: Path) -> None:
    base = cosim.load_scenario(scenario_file, {"seed": 9})
    assert base.seed == 9
    changed = cosim.override(base, {"cybercars.*.localisation.mode": "odometry",
                                    "duration_s": 10})
    assert [c.localisation.mode for c in changed.cybercars] == ["odometry", "odometry"]
    assert changed.duration_s == 10.0
    assert [c.localisation.mode for c in base.cybercars] == ["ekf", "ekf"]  # untouched
    assert changed.network == base.network  # paths stay resolved


def test_an_override_stops_a_run_early_within_its_duration(scenario_file: Path) -> None:
    base = cosim.load_scenario(scenario_file)
    short = cosim.override(base, {"stop_at_s": 7.5})
    assert (short.stop_at_s, short.duration_s, short.end_s) == (7.5, 20.0, 7.5)
    with pytest.raises(cosim.InputError) as info:
        cosim.override(short, {"duration_s": 5.0})
    assert info.value.one_line().startswith(
        "stop_at_s: stop_at_s 7.5 s is after the end of the run (duration_s 5 s)")


def test_a_bad_override_names_the_field(scenario_file: Path) -> None:
    base = cosim.load_scenario(scenario_file)
    with pytest.raises(cosim.InputError, match=r"cybercars\.1\.cruise_speed_mps.*greater"):
        cosim.override(base, {"cybercars.1.cruise_speed_mps": -2})
    with pytest.raises(cosim.InputError, match="seed"):
        cosim.load_scenario(scenario_file, {"seed": "many"})


def test_the_result_is_the_run_directory_as_python_objects(result: cosim.Result) -> None:
    on_disk = json.loads((result.run_dir / "summary.json").read_text())
    summary = result.summary
    assert summary.complete and summary.reason is None
    assert summary.raw == on_disk
    assert (summary.scenario, summary.seed, summary.sim_time_s) == ("tiny", 3, 20.0)
    assert set(summary.cybercars) == {"cc0", "cc1"}
    cc0 = summary.cybercars["cc0"]
    assert cc0.distance_m == on_disk["cybercars"]["cc0"]["distance_m"] > 20.0
    assert cc0.localisation["mode"] == "ekf"
    assert cc0.safety["collisions"] == on_disk["cybercars"]["cc0"]["safety"]["collisions"]
    assert cc0.travel_time_s is None or cc0.travel_time_s > 0.0


def test_records_come_back_as_data_frames(result: cosim.Result) -> None:
    trajectories = result.trajectories
    assert isinstance(trajectories, pd.DataFrame)
    assert {"t", "cybercar", "x", "est_x", "var_x", "speed"} <= set(trajectories.columns)
    # every base tick of each cybercar from its departure (30 Hz)
    per_car = trajectories.groupby("cybercar").size()
    assert per_car["cc0"] == pytest.approx((20.0 - 2.0) * 30, abs=31)
    assert trajectories[trajectories.cybercar == "cc1"].speed.max() == pytest.approx(
        3.0, abs=0.15)  # the override reached the run
    assert set(result.events.type) >= {"departure", "pole"}
    assert set(result.paths.cybercar) == {"cc0", "cc1"}
    again = cosim.load_result(result.run_dir)
    assert again.summary == result.summary
    assert again.trajectories.equals(trajectories)


def test_a_scenario_file_can_be_run_directly(scenario_file: Path, tmp_path: Path) -> None:
    short = tmp_path / "short.yaml"
    short.write_text(scenario_file.read_text().replace("duration_s: 20", "duration_s: 8"))
    seen: list[float] = []
    result = cosim.run(short, tmp_path / "run", progress=lambda s, total: seen.append(s))
    assert result.summary.sim_time_s == 8.0
    assert seen and seen[-1] == pytest.approx(8.0)


def test_a_directory_without_a_summary_is_not_a_result(tmp_path: Path) -> None:
    with pytest.raises(cosim.InputError, match=r"no summary\.json"):
        cosim.load_result(tmp_path)
