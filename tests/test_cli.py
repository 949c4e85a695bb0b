"""The command line: exit codes 0/1/2 and one-line errors naming the file and the field."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import NETWORKS, OLD_TOWN_NET, SCENARIOS, TINY_NET


def cosim(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "cosim.cli", *args], capture_output=True,
                          text=True, cwd=cwd, check=False, timeout=300)


def one_error_line(done: subprocess.CompletedProcess[str]) -> str:
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, done.stderr
    assert "Traceback" not in done.stderr
    assert lines[0].startswith("error: ")
    return lines[0]


def scenario(tmp_path: Path, body: str, network: Path = TINY_NET) -> Path:
    path = tmp_path / "s.yaml"
    poles = network.parent / "poles.geojson"
    layout = f"poles: {poles}\n" if poles.exists() else ""
    path.write_text(f"name: t\nnetwork: {network}\n{layout}duration_s: 30\n{body}")
    return path


def test_validate_the_demo() -> None:
    done = cosim("validate", str(SCENARIOS / "demo.yaml"))
    assert done.returncode == 0, done.stderr
    assert "valid; 2 cybercar(s)" in done.stdout


def test_schema_is_json_schema() -> None:
    done = cosim("schema")
    assert done.returncode == 0
    schema = json.loads(done.stdout)
    assert schema["title"] == "Scenario"
    assert "cybercars" in schema["properties"]


@pytest.mark.parametrize(("body", "network", "expected"), [
    ("cybercars:\n  - id: a\n    route: {edges: [w2c, nowhere]}\n", TINY_NET,
     "cybercars[0].route.edges[1]: edge 'nowhere' does not exist in tiny.net.xml"),
    ("cybercars:\n  - id: a\n    route: {edges: [w2cc]}\n", TINY_NET, "did you mean 'w2c'"),
    ("cybercars:\n  - id: a\n    route: {edges: [w2c, n2p]}\n", TINY_NET,
     "cybercars[0].route.edges[0]: edge 'w2c' does not lead into 'n2p'"),
    ("cybercars:\n  - id: a\n    route: {edges: [w2c, c2e], loop: true}\n", TINY_NET,
     "cybercars[0].route.loop: edge 'c2e' does not lead into 'w2c'"),
    ("cybercars:\n  - id: a\n    route: {from_edge: allee_Marceau_NE, to_edge: rue_Muret}\n",
     OLD_TOWN_NET, "cybercars[0].route.from_edge: edge 'allee_Marceau_NE' does not allow the "
     "vehicle class 'custom1'"),
    ("cybercars:\n  - id: a\n    route: {edges: [w2c]}\n    sped: 3\n", TINY_NET,
     "cybercars[0].sped: unknown key (did you mean 'cruise_speed_mps'?)"),
])
def test_bad_routes_and_keys_exit_2_with_one_line(tmp_path: Path, body: str, network: Path,
                                                   expected: str) -> None:
    line = one_error_line(cosim("validate", str(scenario(tmp_path, body, network))))
    assert str(tmp_path / "s.yaml") in line
    assert expected in line


def test_a_network_that_is_not_a_sumo_network(tmp_path: Path) -> None:
    fake = tmp_path / "fake.net.xml"
    fake.write_text("<routes/>")
    line = one_error_line(cosim("validate", str(scenario(tmp_path, "", fake))))
    assert "fake.net.xml" in line
    assert "not a SUMO network" in line


@pytest.mark.parametrize("damage", ["truncated", "flipped"])
def test_a_damaged_gzipped_network(tmp_path: Path, damage: str) -> None:
    """A .net.xml.gz cut short, or with bytes flipped inside its compressed stream."""
    import gzip

    data = gzip.compress(TINY_NET.read_bytes())
    if damage == "truncated":
        data = data[: len(data) // 2]
    else:
        middle = len(data) // 2
        data = data[:middle] + bytes(b ^ 0xFF for b in data[middle:middle + 64]) + \
            data[middle + 64:]
    net = tmp_path / "tiny.net.xml.gz"
    net.write_bytes(data)
    line = one_error_line(cosim("validate", str(scenario(tmp_path, "", net))))
    assert "tiny.net.xml.gz" in line and "not a readable SUMO network" in line


def test_a_network_that_is_not_xml(tmp_path: Path) -> None:
    fake = tmp_path / "fake.net.xml"
    fake.write_text("this is not xml")
    assert "not a readable SUMO network" in one_error_line(
        cosim("validate", str(scenario(tmp_path, "", fake))))


@pytest.mark.parametrize(("args", "expected"), [
    (("run", "missing.yaml"), "missing.yaml: file not found"),
    (("run", "x.yaml", "--duration", "-5"), "argument --duration: expected a number > 0"),
    (("run", "x.yaml", "--seed", "abc"), "expected an integer seed"),
    (("frobnicate",), "invalid choice"),
    ((), "required"),
    # numbers out of what a command can work with are refused before anything is done
    (("poles", "generate", "n.net.xml", "--out", "p.geojson", "--spacing", "1e-6"),
     "--spacing: expected a number from 0.5 to 10000 m"),
    (("poles", "generate", "n.net.xml", "--out", "p.geojson", "--seed", "-1"),
     "seed must be in [0, 2^31)"),
    (("poles", "generate", "n.net.xml", "--out", "p.geojson", "--jitter", "1e308"),
     "--jitter: expected a number from 0 to 10 m"),
    (("poles", "generate", "n.net.xml", "--out", "p.geojson", "--offset", "1e9"),
     "--offset: expected a number from 0.05 to 50 m"),
    (("poles", "generate", "n.net.xml", "--out", "p.geojson", "--spacing=--"),
     "argument --spacing: expected a value, got '--'"),
    (("replay", "run", "--out", "r.mp4", "--speed", "1e-9"),
     "--speed: expected a number from 0.01 to 10000"),
    (("replay", "run", "--out", "r.mp4", "--fps", "1000000000"),
     "--fps: expected an integer from 1 to 120"),
    # an output that cannot be written is the user's to change (exit 2), not a failure
    (("report", "run", "--out", "."), "--out: . is a directory: give the name of the file"),
    (("replay", "run", "--out", "."), "--out: . is a directory: give the name of the file"),
    (("report", "run", "--out", "bad\udcff.html"), "--out: 'bad\\udcff.html' is not valid UTF-8"),
])
def test_bad_command_lines(tmp_path: Path, args: tuple[str, ...], expected: str) -> None:
    assert expected in one_error_line(cosim(*args, cwd=tmp_path))


def test_run_quiet_prints_nothing_and_writes_the_run(tmp_path: Path) -> None:
    body = "cybercars:\n  - id: a\n    route: {edges: [w2c, c2e]}\n"
    out = tmp_path / "run"
    done = cosim("run", str(scenario(tmp_path, body)), "--out", str(out), "--quiet",
                 "--duration", "10")
    assert done.returncode == 0, done.stderr
    assert done.stdout == ""
    assert done.stderr == ""
    summary = json.loads((out / "summary.json").read_text())
    assert summary["sim_time_s"] == pytest.approx(10.0)


def test_run_duration_stops_early_and_never_lengthens_the_run(tmp_path: Path) -> None:
    body = "cybercars:\n  - id: a\n    route: {edges: [w2c, c2e]}\n"
    path = scenario(tmp_path, body)
    done = cosim("run", str(path), "--duration", "31", "--out", str(tmp_path / "r"))
    assert one_error_line(done) == (
        "error: --duration: 31 s is longer than the scenario's duration_s (30 s): --duration "
        "stops a run early; to make it longer, change duration_s")
    assert not (tmp_path / "r").exists()
    # a bad --duration is the command line's, not the scenario file's
    done = cosim("run", str(path), "--duration", "12.34", "--out", str(tmp_path / "r"))
    assert one_error_line(done) == (
        "error: --duration: 12.34 s is not a whole number of SUMO steps of 0.1 s (say 12.3 s)")


def test_run_stopped_before_a_cybercar_departs(tmp_path: Path) -> None:
    body = "cybercars:\n  - id: a\n    route: {edges: [w2c, c2e]}\n    depart_s: 5\n"
    out = tmp_path / "r"
    done = cosim("run", str(scenario(tmp_path, body)), "--duration", "2.5", "--out", str(out))
    assert done.returncode == 0, done.stderr
    assert done.stderr == ""  # no warning from the plots of a cybercar that did not drive
    assert "t seed 1: 2.5 of 30 s simulated" in done.stdout
    car = json.loads((out / "summary.json").read_text())["cybercars"]["a"]
    assert (car["departed"], car["completed"], car["distance_m"], car["depart_time_s"]) == (
        False, False, None, None)
    assert car["stop_reason"] == "not departed"


def test_run_into_a_directory_whose_name_sumo_would_split(tmp_path: Path) -> None:
    body = ("demand: {pedestrians_per_hour: 600, vehicles_per_hour: 1800}\n"
            "cybercars:\n  - id: a\n    route: {edges: [w2c, c2e]}\n")
    out = tmp_path / "runs" / "a,b c"
    done = cosim("run", str(scenario(tmp_path, body)), "--out", str(out), "--duration", "6")
    assert done.returncode == 0, done.stderr
    assert "t seed 1: 6 of 30 s simulated" in done.stdout
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is True
    assert summary["sumo"]["max_persons"] + summary["sumo"]["max_vehicles"] >= 3
    assert "Loading route-files" in (out / "sumo.log").read_text()


@pytest.mark.parametrize(("out", "expected"), [
    ("a\nb", "has control characters"),
    ("file/run", "is a file, not a directory"),
    ("run\udcff", "is not valid UTF-8"),  # a byte that is not UTF-8 (0xff)
    ("file", "is a file, not a directory"),
])
def test_run_refuses_an_output_directory_it_cannot_use(tmp_path: Path, out: str,
                                                       expected: str) -> None:
    (tmp_path / "file").write_text("")
    body = "cybercars:\n  - id: a\n    route: {edges: [w2c, c2e]}\n"
    done = cosim("run", str(scenario(tmp_path, body)), "--out", out, cwd=tmp_path)
    line = one_error_line(done)
    assert line.startswith("error: --out: ")
    assert expected in line


def test_run_prints_a_summary_table(tmp_path: Path) -> None:
    body = "cybercars:\n  - id: a\n    route: {edges: [w2c, c2e]}\n"
    done = cosim("run", str(scenario(tmp_path, body)), "--out", str(tmp_path / "r"), "--seed",
                 "5")
    assert done.returncode == 0, done.stderr
    assert "t seed 5: 30 s simulated" in done.stdout
    assert "path RMS/max m" in done.stdout
    assert "pose RMS/max m" in done.stdout


def test_a_stalled_cybercar_says_where_and_why_and_never_looks_like_driving(tmp_path: Path
                                                                            ) -> None:
    """A cybercar whose traction cannot move it (1 mm/s^2) while nothing holds it back."""
    body = ("cybercars:\n  - id: a\n    route: {edges: [w2c, c2e]}\n"
            "    localisation: {mode: ground_truth}\n    vehicle: {max_accel_mps2: 0.001}\n"
            "    guidance: {stall_timeout_s: 8}\n")
    out = tmp_path / "r"
    done = cosim("run", str(scenario(tmp_path, body)), "--out", str(out))
    assert done.returncode == 0, done.stderr
    car = json.loads((out / "summary.json").read_text())["cybercars"]["a"]
    assert car["completed"] is False
    assert car["stop_reason"] == "stalled"
    stall = car["stall"]
    assert stall["t"] == pytest.approx(8.0, abs=0.2)  # 8 s without 0.5 m of headway
    assert stall["path_m"] < 0.1
    events = [json.loads(line) for line in (out / "events.jsonl").read_text().splitlines()]
    degraded = [e for e in events if e["type"] == "degraded"]
    assert [(e["reason"], e["speed_limit_mps"]) for e in degraded] == [("stalled", 0.0)]
    assert degraded[0]["x"] == pytest.approx(stall["x"])
    row = next(line for line in done.stdout.splitlines() if line.strip().startswith("a "))
    assert "stalled" in row
    assert "a stalled at t = 8." in done.stdout


@pytest.mark.slow
def test_validate_refuses_a_route_that_needs_a_turnaround_the_vehicle_cannot_make(
        tmp_path: Path) -> None:
    """Kotka's edge 4732994#4 ends at a dead end: the only way on is SUMO's turnaround
    there, a half circle of 1.1 m radius in a 6.4 m street."""
    network = NETWORKS / "kotka" / "kotka.net.xml"
    body = 'cybercars:\n  - id: a\n    route: {from_edge: "4732994#4", to_edge: "-364417482#1"}\n'
    line = one_error_line(cosim("validate", str(scenario(tmp_path, body, network))))
    assert line.startswith(f"error: {tmp_path / 's.yaml'}:7: cybercars[0].route: this vehicle "
                           "cannot drive the route: the turnaround from edge '4732994#4' into "
                           "'-4732994#4' at junction '277446341' turns at a radius of 1.1 m")
    assert line.endswith("no other route avoids it")
    by_edges = ('cybercars:\n  - id: a\n    route: {edges: ["4732994#4", "-4732994#4"]}\n')
    line = one_error_line(cosim("validate", str(scenario(tmp_path, by_edges, network))))
    assert "the turnaround from edge '4732994#4' into '-4732994#4' at junction " in line
    assert "no other route" not in line


@pytest.mark.parametrize("name", ["demand/extra.rou.xml", "summary.json"])
def test_run_refuses_to_write_over_one_of_its_inputs(tmp_path: Path, name: str) -> None:
    """An input lying where the run writes (a route file in demand/, a route file named
    like an output) would be overwritten, and its digest recorded after the overwrite."""
    routes = tmp_path / name
    routes.parent.mkdir(parents=True, exist_ok=True)
    routes.write_text("<routes>\n</routes>\n")
    body = (f"demand: {{route_files: [{routes}]}}\n"
            "cybercars:\n  - id: a\n    route: {edges: [w2c, c2e]}\n")
    done = cosim("run", str(scenario(tmp_path, body)), "--out", str(tmp_path))
    assert one_error_line(done) == (
        f"error: --out: {routes} is an input of the run and lies where the run writes its "
        f"outputs ({tmp_path}): choose another directory")
    assert routes.read_text() == "<routes>\n</routes>\n"
