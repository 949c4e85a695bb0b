"""`cosim network import-osm`: from a small OSM file written by hand to a network that a
scenario runs on, pedestrian-ready and geo-referenced."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import sumolib
import yaml

from cosim import cli
from cosim.osm_import import import_osm
from cosim.scenario import load_scenario
from cosim.simulation import run_scenario

OSM = Path(__file__).parent / "data" / "small_town.osm"


@pytest.fixture(scope="module")
def imported(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("import") / "small_town"
    assert cli.main(["network", "import-osm", str(OSM), "--out", str(out)]) == 0
    return out


def test_the_directory_rebuilds_on_its_own(imported: Path) -> None:
    names = {p.name for p in imported.iterdir()}
    assert names == {"small_town.osm", "small_town.netccfg", "small_town.net.xml",
                     "osmNetconvert.typ.xml", "osmNetconvertPedestrians.typ.xml",
                     "cybercars.typ.xml", "poles.geojson", "small_town.yaml"}
    assert (imported / "small_town.osm").read_bytes() == OSM.read_bytes()


def test_the_network_is_pedestrian_ready_and_geo_referenced(imported: Path) -> None:
    net = sumolib.net.readNet(str(imported / "small_town.net.xml"), withInternal=True)
    assert net.hasGeoProj()
    assert "+proj=utm +zone=31" in net._location["projParameter"]
    lon, lat = net.convertXY2LonLat(*net.getNode("6").getCoord())
    assert (lon, lat) == pytest.approx((1.48635, 48.4469), abs=2e-5)  # the OSM node
    edges = net.getEdges(withInternal=True)
    crossings = [e for e in edges if e.getFunction() == "crossing"]
    walking = [e for e in edges if e.getFunction() == "walkingarea"]
    assert len(crossings) >= 12 and len(walking) >= 12
    street = net.getEdge("100#0")  # a residential street: sidewalk + carriageway
    lanes = street.getLanes()
    assert sorted(lanes[0].getPermissions()) == ["pedestrian"]
    assert lanes[1].allows("passenger") and lanes[1].allows("custom1")
    assert not lanes[1].allows("pedestrian")
    assert len(net.getTrafficLights()) == 1  # the signals of the OSM node
    # the pedestrian square: one shared lane, both ways, for pedestrians and cybercars
    for square in ("103", "-103"):
        lane = net.getEdge(square).getLanes()[0]
        assert sorted(lane.getPermissions()) == ["custom1", "pedestrian"]
        assert lane.getSpeed() == pytest.approx(4.17)


def test_poles_stand_along_the_streets_in_wgs84(imported: Path) -> None:
    features = json.loads((imported / "poles.geojson").read_text())["features"]
    assert len(features) > 40
    for f in features:
        lon, lat = f["geometry"]["coordinates"]
        assert 1.4845 < lon < 1.4896 and 48.4455 < lat < 48.4483


def test_the_starter_scenario_runs(imported: Path, tmp_path: Path) -> None:
    scenario_file = imported / "small_town.yaml"
    assert cli.main(["validate", str(scenario_file)]) == 0
    scenario = load_scenario(scenario_file, {"duration_s": 90})
    summary = run_scenario(scenario, tmp_path / "run", source=scenario_file)
    assert summary["complete"]
    cc0 = summary["cybercars"]["cc0"]
    assert cc0["distance_m"] > 150.0
    assert cc0["localisation"]["poles_matched"] > 50
    assert cc0["localisation"]["position_max_m"] < 0.5


def test_the_same_map_gives_the_same_network(imported: Path, tmp_path: Path) -> None:
    again = import_osm(OSM, tmp_path / "small_town")
    assert again.network.read_bytes() == (imported / "small_town.net.xml").read_bytes()
    assert again.poles.read_bytes() == (imported / "poles.geojson").read_bytes()


def test_what_is_not_an_osm_file_is_refused_in_one_line(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    net = Path(__file__).parent.parent / "networks" / "tiny" / "tiny.net.xml"
    cases = {net: "its root is <net>, expected <osm>",
             tmp_path / "none.osm": "file not found",
             tmp_path / "broken.osm": "not valid XML"}
    (tmp_path / "broken.osm").write_text("<osm><node id='1'></osm>")
    for path, expected in cases.items():
        assert cli.main(["network", "import-osm", str(path), "--out",
                         str(tmp_path / "out")]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and expected in err[0] and path.name in err[0]


def test_a_network_name_sumo_would_split_is_refused_and_a_parent_folder_may_have_one(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["network", "import-osm", str(OSM), "--out", str(tmp_path / "a,b")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--out: the directory's name 'a,b'" in err[0]
    assert not (tmp_path / "a,b").exists()
    out = tmp_path / "maps, 2026" / "town"
    assert cli.main(["network", "import-osm", str(OSM), "--out", str(out)]) == 0
    assert (out / "town.net.xml").stat().st_size > 0


def test_a_map_without_streets_for_cybercars_is_refused(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    paths_only = tmp_path / "paths.osm"
    paths_only.write_text(OSM.read_text().replace('v="residential"', 'v="footway"')
                          .replace('v="tertiary"', 'v="footway"')
                          .replace('v="pedestrian"', 'v="footway"'))
    assert cli.main(["network", "import-osm", str(paths_only), "--out",
                     str(tmp_path / "paths")]) == 2
    err = capsys.readouterr().err.strip()
    assert "no street of this map allows cybercars" in err


def test_under_networks_the_build_script_agrees_with_the_import(tmp_path: Path) -> None:
    import shutil
    import subprocess
    import sys

    networks = tmp_path / "networks"
    networks.mkdir()
    shutil.copyfile(Path(__file__).parent.parent / "networks" / "build.py",
                    networks / "build.py")
    import_osm(OSM, networks / "small_town")
    check = subprocess.run([sys.executable, str(networks / "build.py"), "--check",
                            "small_town"], capture_output=True, text=True, check=False)
    assert check.returncode == 0, check.stderr
    assert "up to date: small_town" in check.stdout


def test_a_pedestrian_zone_gets_a_starter_scenario_without_cars(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Streets for cybercars and walkers only: the starter scenario asks for no cars and no
    bicycles (randomTrips could not make them, and the run would fail), and runs."""
    zone = tmp_path / "zone.osm"
    zone.write_text(OSM.read_text().replace('v="residential"', 'v="pedestrian"')
                    .replace('v="tertiary"', 'v="pedestrian"'))
    assert cli.main(["network", "import-osm", str(zone), "--out", str(tmp_path / "zone")]) == 0
    out = capsys.readouterr().out
    assert "note: no edge of the network carries vehicles: vehicles_per_hour is 0" in out
    assert "note: no edge of the network carries bicycles: bicycles_per_hour is 0" in out
    starter = tmp_path / "zone" / "zone.yaml"
    demand = yaml.safe_load(starter.read_text())["demand"]
    assert demand == {"pedestrians_per_hour": 600, "vehicles_per_hour": 0,
                      "bicycles_per_hour": 0}
    assert cli.main(["run", str(starter), "--duration", "5", "--quiet", "--out",
                     str(tmp_path / "run")]) == 0
