"""Whole runs on the tiny network: outputs, arrival and removal, determinism."""

import json
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from cosim.scenario import load_scenario
from cosim.simulation import TRAJECTORY_SCHEMA, WALL_CLOCK_FIELDS, run_scenario


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    directory = tmp_path_factory.mktemp("scenario")
    from tests.conftest import TINY_NET

    path = directory / "tiny.yaml"
    path.write_text(f"""\
name: tiny
network: {TINY_NET}
poles: {TINY_NET.parent / "poles.geojson"}
duration_s: 90
seed: 3
demand: {{pedestrians_per_hour: 600, vehicles_per_hour: 200, bicycles_per_hour: 60}}
cybercars:
  - id: cc0
    route: {{edges: [w2c, c2e, e2x]}}
    depart_s: 2
  - id: cc1
    route: {{edges: [n2p, p2q, q2r, r2n], loop: true}}
    depart_s: 4
    cruise_speed_mps: 3.0
""")
    run_dir = directory / "run"
    run_scenario(load_scenario(path), run_dir, source=path)
    return run_dir


def test_run_directory_holds_the_outputs_and_no_temporary_files(tiny_run: Path) -> None:
    names = {p.name for p in tiny_run.iterdir()}
    assert {"summary.json", "trajectories.parquet", "events.jsonl", "paths.parquet",
            "poles.parquet", "sumo.log", "demand", "map.png", "localisation.png"} <= names
    assert not [p for p in tiny_run.rglob("*.tmp")]


def test_summary_fields(tiny_run: Path) -> None:
    summary = json.loads((tiny_run / "summary.json").read_text())
    assert summary["complete"] is True
    assert summary["scenario"] == "tiny"
    assert summary["sim_time_s"] == pytest.approx(90.0)
    assert summary["duration_s"] == 90.0
    assert summary["sumo"]["max_persons"] > 0
    assert summary["sumo"]["max_vehicles"] >= 2
    assert summary["sumo"]["collisions"] == 0  # SUMO's own traffic never overlapped
    cc0 = summary["cybercars"]["cc0"]
    assert cc0["completed"] is True
    assert cc0["distance_m"] == pytest.approx(cc0["path_length_m"], abs=0.5)
    assert cc0["path_lateral_error_rms_m"] < 0.05
    assert cc0["path_lateral_error_max_m"] < 0.15
    cc1 = summary["cybercars"]["cc1"]
    assert cc1["completed"] is False  # a loop never ends
    assert cc1["distance_m"] > 100.0


def test_localisation_summary_from_the_records(tiny_run: Path) -> None:
    summary = json.loads((tiny_run / "summary.json").read_text())
    events = [json.loads(line) for line in (tiny_run / "events.jsonl").read_text().splitlines()]
    for car in ("cc0", "cc1"):
        loc = summary["cybercars"][car]["localisation"]
        assert loc["mode"] == "ekf"
        assert loc["position_rmse_m"] < 0.25
        assert loc["position_p95_m"] <= loc["position_max_m"] < 1.0
        assert loc["heading_rmse_deg"] < 1.0
        assert 1.0 < loc["nees_mean"] < 6.0
        poles = [e for e in events if e["type"] == "pole" and e["cybercar"] == car]
        assert loc["poles_detected"] == len(poles) > 50
        assert loc["poles_matched"] == sum(e["verdict"] == "matched" for e in poles)
        assert loc["poles_matched"] + loc["poles_rejected"] == loc["poles_detected"]


def test_a_finished_cybercar_leaves_sumo_and_the_records(tiny_run: Path) -> None:
    events = [json.loads(line) for line in (tiny_run / "events.jsonl").read_text().splitlines()]
    arrivals = [e for e in events if e["type"] == "arrival"]
    assert [e["cybercar"] for e in arrivals] == ["cc0"]
    table = pq.read_table(tiny_run / "trajectories.parquet").to_pandas()
    cc0 = table[table.cybercar == "cc0"]
    assert cc0.t.max() < arrivals[0]["t"]
    assert cc0.speed.iloc[-1] < 0.1  # last row is the state one tick before it stood still
    assert table.t.max() > arrivals[0]["t"] + 5.0  # the run went on without it


def test_trajectory_columns_and_rates(tiny_run: Path) -> None:
    table = pq.read_table(tiny_run / "trajectories.parquet")
    assert table.schema.names == TRAJECTORY_SCHEMA.names
    cc1 = table.to_pandas().query("cybercar == 'cc1'")
    dt = cc1.t.diff().dropna()
    assert dt.min() == pytest.approx(1 / 30)
    assert dt.max() == pytest.approx(1 / 30)
    assert cc1.t.iloc[0] == pytest.approx(4.0)


def test_poles_parquet_holds_the_database_and_the_world(tiny_run: Path) -> None:
    import pyarrow.parquet as pq

    from tests.conftest import TINY_NET

    poles = pq.read_table(tiny_run / "poles.parquet").to_pydict()
    layout = json.loads((TINY_NET.parent / "poles.geojson").read_text())["features"]
    database = [k for k, source in enumerate(poles["source"]) if source == "database"]
    world = [k for k, source in enumerate(poles["source"]) if source == "world"]
    assert len(database) == len(world) == len(layout)  # no map fault in this scenario
    assert [poles["id"][k] for k in database] == [f["properties"]["id"] for f in layout]
    assert [poles["x"][k] for k in world] == [poles["x"][k] for k in database]


def test_same_scenario_and_seed_give_identical_outputs(tiny_run: Path, tmp_path: Path) -> None:
    scenario_file = tiny_run.parent / "tiny.yaml"
    again = tmp_path / "again"
    run_scenario(load_scenario(scenario_file), again, source=scenario_file)
    for name in ("trajectories.parquet", "events.jsonl", "paths.parquet", "poles.parquet",
                 "scenario.json"):
        assert (again / name).read_bytes() == (tiny_run / name).read_bytes(), name
    for demand in (tiny_run / "demand").iterdir():
        assert (again / "demand" / demand.name).read_bytes() == demand.read_bytes()
    first = json.loads((tiny_run / "summary.json").read_text())
    second = json.loads((again / "summary.json").read_text())
    for key in WALL_CLOCK_FIELDS:
        first.pop(key)
        second.pop(key)
    assert first == second


def records_before(table: pq.ParquetFile | Path, t_s: float) -> str:
    """The rows of a records file before `t_s`, as exact text (floats by repr, NaN kept)."""
    rows = pq.read_table(table).to_pylist()
    return json.dumps([r for r in rows if r["t"] < t_s - 1e-9])


def test_a_run_stopped_early_is_the_beginning_of_the_full_run(tiny_run: Path,
                                                              tmp_path: Path) -> None:
    scenario_file = tiny_run.parent / "tiny.yaml"
    stop = 60.0  # the road users come within the sensors' reach after 40 s
    cut = tmp_path / "cut"
    summary = run_scenario(load_scenario(scenario_file, {"stop_at_s": stop}), cut,
                           source=scenario_file)
    assert summary["complete"] is True
    assert (summary["sim_time_s"], summary["duration_s"]) == (pytest.approx(stop), 90.0)
    for demand in (tiny_run / "demand").iterdir():  # the demand of the whole 90 s
        assert (cut / "demand" / demand.name).read_bytes() == demand.read_bytes()
    for name, least in (("trajectories.parquet", 2000), ("neighbours.parquet", 50)):
        part = pq.read_table(cut / name)
        assert part.num_rows >= least, name
        assert max(part["t"].to_pylist()) < stop
        assert records_before(cut / name, stop) == records_before(tiny_run / name, stop), name
        assert pq.read_table(tiny_run / name).num_rows > part.num_rows  # the full run went on
    # events, line for line; a conflict still going on at the stop is measured up to it
    def kept(run_dir: Path) -> list[str]:
        lines = (run_dir / "events.jsonl").read_text().splitlines()
        return [line for line in lines if (e := json.loads(line))["t"] < stop
                and not (e["type"] == "conflict" and e["end_s"] >= stop - 0.1)]

    assert len(kept(cut)) > 20
    assert kept(cut) == kept(tiny_run)


def test_another_seed_gives_other_traffic(tiny_run: Path, tmp_path: Path) -> None:
    scenario_file = tiny_run.parent / "tiny.yaml"
    other = tmp_path / "other"
    run_scenario(load_scenario(scenario_file, {"seed": 4}), other, source=scenario_file)
    assert ((other / "demand" / "pedestrians.rou.xml").read_bytes()
            != (tiny_run / "demand" / "pedestrians.rou.xml").read_bytes())


def test_a_stopped_vehicle_stays_for_longer_than_sumos_teleport_time(tmp_path: Path) -> None:
    # SUMO teleports a vehicle that has waited 300 s; a scripted one must stay put
    from tests.conftest import TINY_NET

    path = tmp_path / "long.yaml"
    path.write_text(f"""\
name: long_stop
network: {TINY_NET}
duration_s: 400
demand: {{vehicles_per_hour: 300}}
cybercars:
  - id: cc0
    route: {{edges: [w2c, c2e]}}
    localisation: {{mode: ground_truth}}
events:
  - {{type: stopped_vehicle, cybercar: cc0, at_path_distance_m: 60}}
""")
    summary = run_scenario(load_scenario(path), tmp_path / "run", source=path)
    assert summary["complete"] is True
    assert summary["cybercars"]["cc0"]["completed"] is False  # it waits behind the car
    log = (tmp_path / "run" / "sumo.log").read_text()
    assert "Teleporting vehicle 'stopped_vehicle0'" not in log
    # nor the cybercar that waits behind it for more than 300 s
    assert "Teleporting vehicle 'cc0'" not in log


def test_faults_reach_the_sensors_of_a_run(tmp_path: Path) -> None:
    from tests.conftest import TINY_NET

    path = tmp_path / "faulty.yaml"
    path.write_text(f"""\
name: faulty
network: {TINY_NET}
poles: {TINY_NET.parent / "poles.geojson"}
duration_s: 40
cybercars:
  - id: cc0
    route: {{edges: [n2p, p2q, q2r, r2n], loop: true}}
    cruise_speed_mps: 3.0
faults:
  - {{type: ladar_dropout, window: {{start_s: 15, end_s: 25}}}}
  - {{type: gps_outage, cybercar: cc0, window: {{start_s: 0, end_s: 40}}}}
""")
    run_dir = tmp_path / "run"
    summary = run_scenario(load_scenario(path), run_dir, source=path)
    assert summary["complete"] is True
    events = [json.loads(line) for line in (run_dir / "events.jsonl").read_text().splitlines()]
    pole_times = [e["t"] for e in events if e["type"] == "pole"]
    assert pole_times, "poles are seen outside the dropout"
    assert not [t for t in pole_times if 15.0 <= t < 25.0]
    assert [t for t in pole_times if t >= 25.0], "and again after it"


def test_the_metrics_come_from_the_records_alone(tiny_run: Path, tmp_path: Path) -> None:
    """`cosim analyse` derives summary.json and conflicts.jsonl again from the records:
    the same bytes as the run wrote (its run-level facts are read back)."""
    import shutil

    from cosim import cli

    copy = tmp_path / "again"
    shutil.copytree(tiny_run, copy)
    written = (tiny_run / "summary.json").read_bytes()
    summary = json.loads(written)
    for car in summary["cybercars"].values():  # spoil the metrics: analyse must redo them
        car["distance_m"] = -1.0
        car["safety"]["min_ttc_s"] = -1.0
    (copy / "summary.json").write_text(json.dumps(summary))
    (copy / "conflicts.jsonl").unlink()
    assert cli.main(["analyse", str(copy)]) == 0
    assert (copy / "summary.json").read_bytes() == written
    assert (copy / "conflicts.jsonl").read_bytes() == (tiny_run / "conflicts.jsonl").read_bytes()


def test_events_are_in_time_order_and_the_derived_conflicts_apart(tiny_run: Path) -> None:
    events = [json.loads(line) for line in (tiny_run / "events.jsonl").read_text().splitlines()]
    times = [e["t"] for e in events]
    assert times == sorted(times)
    assert {e["type"] for e in events} >= {"departure", "arrival", "pole"}
    assert not [e for e in events if e["type"] == "conflict"]
    assert (tiny_run / "conflicts.jsonl").is_file()


def test_every_metric_of_the_summary_has_a_unit_and_an_aggregation(tiny_run: Path) -> None:
    from cosim.results.summary import Summary, metric_info

    summary = json.loads((tiny_run / "summary.json").read_text())
    assert Summary.from_json(summary).to_json() == summary

    def leaves(block: dict, prefix: str = "") -> list[str]:
        names = []
        for key, value in block.items():
            names += (leaves(value, f"{prefix}{key}.") if isinstance(value, dict)
                      else [f"{prefix}{key}"])
        return names

    for car in summary["cybercars"].values():
        for name in leaves(car):
            info = metric_info(name)
            assert info is not None, name
            assert info.over in ("sum", "min", "max", "mean", "none")
    assert metric_info("safety.min_ttc_s").unit == "s"
    assert metric_info("safety.collisions_at_fault").over == "sum"
    assert metric_info("localisation.position_max_m").over == "max"
    assert metric_info("sumo.collisions").over == "sum"
