"""`cosim report`: one self-contained page per run or sweep, that a browser renders."""

from __future__ import annotations

import html
import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from cosim import cli, sweep
from cosim.results.report import write_report
from cosim.scenario import load_scenario
from cosim.simulation import run_scenario
from tests.conftest import SCENARIOS, write_tiny_scenario

CHROMIUM = shutil.which("chromium")


def scenario(directory: Path) -> Path:
    return write_tiny_scenario(
        directory, duration_s=20, seed=2,
        demand="pedestrians_per_hour: 600, vehicles_per_hour: 200",
        extra="faults:\n  - {type: ladar_dropout, cybercar: cc1, "
              "window: {start_s: 12, end_s: 16}}\n")


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    directory = tmp_path_factory.mktemp("report")
    path = scenario(directory)
    run_scenario(load_scenario(path), directory / "run", source=path)
    return directory / "run"


@pytest.fixture(scope="module")
def page(run_dir: Path) -> str:
    return write_report(run_dir).read_text(encoding="utf-8")


def test_the_run_page_is_one_self_contained_file(run_dir: Path, page: str) -> None:
    assert (run_dir / "report.html").is_file()
    assert not list(run_dir.glob("*.tmp"))
    assert page.startswith("<!DOCTYPE html>")
    # nothing fetched from elsewhere: every image is embedded
    assert not re.search(r'(src|href)="(?!data:)', page)
    images = re.findall(r'<img alt="([^"]+)" src="data:image/png;base64,', page)
    incidents = [a for a in images if a.startswith("incident ")]
    assert [a for a in images if a not in incidents] == [
        "map", "cc0 localisation errors", "cc0 safety", "cc1 localisation errors",
        "cc1 safety"]
    assert incidents == [f"incident {k}" for k in range(1, len(incidents) + 1)]
    assert len(incidents) >= 1  # the scanner dropout of cc1, with its map


def test_the_run_page_tells_the_summary(run_dir: Path, page: str) -> None:
    summary = json.loads((run_dir / "summary.json").read_text())
    for car, block in summary["cybercars"].items():
        assert f'<td class="text">{car}</td>' in page
        assert f"{block['distance_m']:.1f}" in page
        assert f"{block['localisation']['position_rmse_m']:.3f}" in page
    assert summary["inputs"]["scenario_sha256"] in page
    assert f"SUMO {summary['sumo_version']}" in page
    # the events, but not the thousands of pole detections
    assert page.count('<td class="text">departure</td>') == 2
    assert '<td class="text">degraded</td>' in page and "no laser scan" in page
    assert '<td class="text">pole</td>' not in page


def test_an_incomplete_run_says_so(run_dir: Path, tmp_path: Path) -> None:
    copy = tmp_path / "run"
    shutil.copytree(run_dir, copy)
    (copy / "report.html").unlink(missing_ok=True)
    summary = json.loads((copy / "summary.json").read_text())
    summary.update(complete=False, reason="interrupted by SIGINT at t = 12.0 s")
    (copy / "summary.json").write_text(json.dumps(summary))
    page = write_report(copy, tmp_path / "elsewhere.html").read_text()
    assert '<span class="bad">incomplete: interrupted by SIGINT at t = 12.0 s</span>' in page
    assert not (copy / "report.html").exists()


@pytest.mark.slow
def test_the_sweep_page_has_a_table_per_variant_and_the_plots(tmp_path: Path) -> None:
    path = scenario(tmp_path)
    path.write_text(path.read_text().replace("duration_s: 20", "duration_s: 6"))
    out = tmp_path / "sweep"
    sweep.run_sweep(path, [1, 2], [("cybercars.0.cruise_speed_mps", [3, 4])], out,
                    workers=1)
    page = write_report(out).read_text(encoding="utf-8")
    assert "4 runs in 2 variants: 4 ok." in page
    assert page.count("<h2>cybercars.0.cruise_speed_mps=") == 2
    with (out / "results.csv").open() as stream:
        header = stream.readline()
    assert "mean_speed_mps" in header
    assert page.count('<td class="text">mean_speed_mps</td><td>2</td>') == 2
    plots = sorted(p.stem for p in (out / "plots").glob("*.png"))
    assert plots and re.findall(r'<img alt="([^"]+)"', page) == plots


def test_a_directory_that_is_neither_is_refused_in_one_line(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["report", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "neither a run directory" in err[0] and str(tmp_path) in err[0]
    assert cli.main(["report", str(tmp_path / "nowhere")]) == 2


@pytest.mark.skipif(CHROMIUM is None, reason="needs Debian's chromium (apt install chromium)")
def test_headless_chromium_renders_the_page(run_dir: Path, page: str, tmp_path: Path) -> None:
    shot = tmp_path / "report.png"
    assert CHROMIUM is not None
    subprocess.run(
        [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
         "--no-first-run", "--disable-background-networking", "--disable-component-update",
         "--disable-sync", f"--user-data-dir={tmp_path / 'profile'}",
         "--window-size=1280,2400", f"--screenshot={shot}",
         (run_dir / "report.html").as_uri()],
        check=True, capture_output=True, timeout=120)
    from matplotlib.image import imread

    pixels = imread(shot)
    assert pixels.shape[:2] == (2400, 1280)
    # not a blank page: text, tables and plots put dark pixels on most of the page's rows
    dark = (pixels[..., :3].mean(axis=2) < 0.5).mean(axis=1)
    assert (dark > 0.0).mean() > 0.5


def test_degraded_stretches_are_read_from_the_events() -> None:
    from cosim.results.report import degraded_spans

    events = [{"t": 10.0, "type": "degraded", "cybercar": "a", "speed_limit_mps": 1.0},
              {"t": 12.0, "type": "degraded", "cybercar": "a", "speed_limit_mps": 0.0},
              {"t": 12.5, "type": "degraded", "cybercar": "b", "speed_limit_mps": 0.0},
              {"t": 15.0, "type": "recovered", "cybercar": "a"},
              {"t": 30.0, "type": "degraded", "cybercar": "a", "speed_limit_mps": 0.0}]
    assert degraded_spans(events, "a") == [(10.0, 12.0, 1.0), (12.0, 15.0, 0.0),
                                           (30.0, float("inf"), 0.0)]
    assert degraded_spans(events, "b") == [(12.5, float("inf"), 0.0)]
    assert degraded_spans(events, "c") == []


def test_the_page_opens_with_the_safety_headline_of_each_cybercar(run_dir: Path,
                                                                  page: str) -> None:
    summary = json.loads((run_dir / "summary.json").read_text())
    headline = page[page.index("<h2>Safety</h2>"):page.index("<h2>Cybercars</h2>")]
    rows = re.findall(r"<tr>(.*?)</tr>", headline)
    header = re.findall(r"<th[^>]*>(.*?)</th>", rows[0])
    assert header[:3] == ["cybercar", "closest pedestrian m", "closest vehicle m"]
    for row, (car, block) in zip(rows[1:], summary["cybercars"].items(), strict=True):
        cells = [re.sub(r"<[^>]+>", "", c) for c in re.findall(r"<td[^>]*>(.*?)</td>", row)]
        safety = block["safety"]
        assert cells[0] == car
        shown = {key: f"{value:.2f}" if value is not None else "none"
                 for key, value in safety.items() if not isinstance(value, dict)}
        assert cells[1] == shown["min_distance_pedestrian_m"]
        assert cells[2] == shown["min_distance_vehicle_m"]
        assert cells[3] == (f"{shown['min_ttc_pedestrian_s']} / "
                            f"{shown['min_ttc_curved_pedestrian_s']}")
        assert cells[4] == f"{shown['min_ttc_vehicle_s']} / {shown['min_ttc_curved_vehicle_s']}"
        moving = safety["conflicts_ttc_below_1_5s"] - safety["conflicts_standing"]
        assert cells[7] == f"{moving} / {safety['conflicts_standing']}"
        assert cells[10] == f"{safety['time_stopped_after_calibration_s']:.1f}"
        assert cells[11] == ("arrived" if block["completed"] else block["stop_reason"])


@pytest.mark.skipif(CHROMIUM is None, reason="needs Debian's chromium (apt install chromium)")
def test_the_headline_a_browser_shows_is_the_summary(run_dir: Path, page: str,
                                                      tmp_path: Path) -> None:
    assert CHROMIUM is not None
    dom = subprocess.run(
        [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         f"--user-data-dir={tmp_path / 'profile'}", "--dump-dom",
         (run_dir / "report.html").as_uri()],
        check=True, capture_output=True, text=True, timeout=120).stdout
    summary = json.loads((run_dir / "summary.json").read_text())
    headline = dom[dom.index("<h2>Safety</h2>"):dom.index("<h2>Cybercars</h2>")]
    rows = re.findall(r"<tr>(.*?)</tr>", headline, flags=re.S)[1:]
    assert len(rows) == len(summary["cybercars"])
    for row, block in zip(rows, summary["cybercars"].values(), strict=True):
        cells = [re.sub(r"<[^>]+>", "", c) for c in re.findall(r"<td[^>]*>(.*?)</td>", row)]
        closest = block["safety"]["min_distance_pedestrian_m"]
        assert cells[1] == (f"{closest:.2f}" if closest is not None else "none")


def test_every_incident_is_listed_where_and_when_it_happened(run_dir: Path,
                                                             page: str) -> None:
    from cosim.results.incidents import run_incidents
    from cosim.results.records import read_events
    from cosim.results.writer import read_table

    summary = json.loads((run_dir / "summary.json").read_text())
    cars = list(summary["cybercars"])
    found = run_incidents(read_table(run_dir / "trajectories.parquet"), read_events(run_dir),
                          cars)
    section = page[page.index("<h2>Incidents</h2>"):page.index("<h2>Collisions</h2>")]
    rows = re.findall(r'<tr id="incident-(\d+)">(.*?)</tr>', section)
    assert [int(k) for k, _ in rows] == list(range(1, len(found) + 1))
    # the scanner of cc1 goes dark from 12 s to 16 s: it stops, and says why
    degraded = [i for i in found if i.kind == "degraded"]
    assert degraded and degraded[0].cybercar == "cc1" and 12.0 <= degraded[0].t_s <= 13.0
    assert "no laser scan" in degraded[0].description
    for (_, row), incident in zip(rows, found, strict=True):
        cells = [re.sub(r"<[^>]+>", "", c) for c in re.findall(r"<td[^>]*>(.*?)</td>", row)]
        assert cells[1] == f"{incident.t_s:.1f}" and cells[2] == incident.cybercar
        assert html.unescape(cells[5]) == incident.description
        assert f"--at {incident.t_s:.1f} --cybercar {incident.cybercar}" in cells[7]
    # the emergency stops counted in the summary are the ones listed
    stops = sum(c["safety"]["emergency_stops"] for c in summary["cybercars"].values())
    assert sum(i.kind == "emergency stop" for i in found) == stops


def test_a_scripted_actor_says_how_close_the_cybercar_came_and_whether_it_stopped(
        tmp_path: Path) -> None:
    from cosim.results.incidents import run_incidents
    from cosim.results.plots import body_outlines
    from cosim.results.records import read_events
    from cosim.results.writer import read_table

    # cpla: an adult walks ahead along the lane; the only pedestrian of the run
    scenario = load_scenario(SCENARIOS / "anticollision" / "cpla.yaml", {"duration_s": 40.0})
    run = tmp_path / "cpla"
    run_scenario(scenario, run)
    summary = json.loads((run / "summary.json").read_text())
    found = run_incidents(read_table(run / "trajectories.parquet"), read_events(run),
                          ["cc0"], read_table(run / "neighbours.parquet"),
                          body_outlines(run))
    actor = [i for i in found if i.kind == "scripted actor"]
    assert len(actor) == 1
    closest = summary["cybercars"]["cc0"]["safety"]["min_distance_pedestrian_m"]
    match = re.search(r"closest approach (\d+\.\d+) m at (\d+\.\d+) s; cc0 (.*)$",
                      actor[0].description)
    assert match is not None, actor[0].description
    assert float(match.group(1)) == pytest.approx(closest, abs=0.005)
    # it follows the walker at walking pace: once moving off, it never stands again
    rows = read_table(run / "trajectories.parquet").to_pandas()
    moving = rows[rows.t > rows.t[rows.speed > 0.5].min()]
    assert moving.speed.min() > 0.1
    assert match.group(3) == "did not stop for it"


def test_sumos_own_collisions_are_read_from_its_log_once_each() -> None:
    from cosim.results.report import sumo_collisions

    log = "\n".join([
        "Warning: Vehicle 'car46' collision with person 'ped260', lane=':Grenets_3_0', "
        "time=704.30, stage=events.",
        "Warning: Vehicle 'car373'; junction collision with vehicle 'car299', "
        "lane=':Tannerie_0_0', gap=-1.00, time=394.70, stage=move.",
        "Warning: Vehicle 'car373'; junction collision with vehicle 'car299', "
        "lane=':Tannerie_0_0', gap=-1.00, time=395.20, stage=move.",
        "Warning: Collision of person 'ped364' and person 'ped849', "
        "lane='rue_des_Lisses_1_0', time=440.50.",
        "Warning: Vehicle 'cc0' collision with person 'ped1', lane='a_0', time=10.00, "
        "stage=events.",
        "Warning: Vehicle 'car373'; junction collision with vehicle 'car299', "
        "lane=':Tannerie_0_0', gap=-1.00, time=420.00, stage=move.",
        "Warning: Teleporting vehicle 'car9'; waited too long (jam), lane='b_0', time=3.0."])
    assert sumo_collisions(log, ours={"cc0"}) == [
        (394.7, "car373", "vehicle", "car299", ":Tannerie_0_0"),  # 395.2: the same one
        (420.0, "car373", "vehicle", "car299", ":Tannerie_0_0"),  # later: another
        (440.5, "ped364", "person", "ped849", "rue_des_Lisses_1_0"),
        (704.3, "car46", "person", "ped260", ":Grenets_3_0")]
