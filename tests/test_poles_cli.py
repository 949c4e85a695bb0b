"""`cosim poles generate` and `cosim poles coverage`, end to end."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from cosim.prepare import plan_cybercars
from cosim.scenario import load_scenario
from cosim.world.network import load_network
from tests.conftest import NETWORKS, OLD_TOWN_NET, SCENARIOS, STRAIGHT_NET, colour_shares
from tests.test_cli import cosim, one_error_line

PLAIN_STRAIGHT = Path(__file__).parent / "poles_gis" / "data" / "straight.net.xml"


def generate(tmp_path: Path, net: Path, *extra: str) -> tuple[str, dict]:
    out = tmp_path / "layout" / "poles.geojson"
    done = cosim("poles", "generate", str(net), "--out", str(out), *extra)
    assert done.returncode == 0, done.stderr
    return done.stdout, json.loads(out.read_text())


def test_generate_on_the_straight_road(tmp_path: Path) -> None:
    stdout, layout = generate(tmp_path, STRAIGHT_NET, "--sumo-poi", str(tmp_path / "p.add.xml"))
    features = layout["features"]
    # two-way: 11 poles on one kerb (0, 50, ..., 500 m), 10 staggered on the other
    assert len(features) == 21
    assert "21 poles every 50 m" in stdout
    south = sorted(f["properties"]["x_net"] for f in features if f["properties"]["y_net"] < 0)
    assert len(south) == 11
    assert np.diff(south) == pytest.approx(np.full(10, 50.0), abs=0.5)
    # 1 m beyond the outer edge of the 3.2 m lane centred at y = -1.6
    assert {round(f["properties"]["y_net"], 3) for f in features if
            f["properties"]["y_net"] < 0} == {-4.2}
    lon, lat = features[0]["geometry"]["coordinates"]
    assert 1.4 < lon < 1.6
    assert 48.4 < lat < 48.5
    assert (tmp_path / "p.add.xml").read_text().count("<poi ") == 21


def test_generate_says_when_the_network_has_no_projection(tmp_path: Path) -> None:
    stdout, layout = generate(tmp_path, PLAIN_STRAIGHT)
    assert "has no geographic projection" in stdout
    assert "crs_note" in layout
    x, y = layout["features"][0]["geometry"]["coordinates"]
    assert (x, y) == pytest.approx((layout["features"][0]["properties"]["x_net"],
                                    layout["features"][0]["properties"]["y_net"]))


@pytest.mark.slow
def test_generate_is_deterministic_for_a_seed_and_jitter_moves_poles(tmp_path: Path) -> None:
    _, a = generate(tmp_path / "a", STRAIGHT_NET, "--jitter", "0.3", "--seed", "4")
    _, b = generate(tmp_path / "b", STRAIGHT_NET, "--jitter", "0.3", "--seed", "4")
    _, c = generate(tmp_path / "c", STRAIGHT_NET, "--jitter", "0.3", "--seed", "5")
    assert a == b
    assert a != c
    offsets = [f["properties"]["offset_m"] for f in c["features"]]
    assert min(offsets) >= 1.0
    assert max(offsets) > 1.05


def test_generate_along_the_routes_of_a_scenario_only(tmp_path: Path) -> None:
    _, everywhere = generate(tmp_path / "all", OLD_TOWN_NET)
    _, routes = generate(tmp_path / "routes", OLD_TOWN_NET, "--edges-from",
                         str(SCENARIOS / "demo.yaml"))
    assert 0 < len(routes["features"]) < len(everywhere["features"]) / 3
    scenario = load_scenario(SCENARIOS / "demo.yaml")
    network = load_network(scenario.network)
    route_edges = {e for p in plan_cybercars(scenario, network, None) for e in p.route_edges}
    for feature in routes["features"]:
        edge = network.net.getEdge(feature["properties"]["edge"])
        reverse = {e.getID() for e in edge.getToNode().getOutgoing()
                   if e.getToNode() == edge.getFromNode()}
        assert edge.getID() in route_edges or reverse & route_edges


def test_coverage_json_on_the_straight_road(tmp_path: Path) -> None:
    generate(tmp_path, STRAIGHT_NET)
    done = cosim("poles", "coverage", str(STRAIGHT_NET), str(tmp_path / "layout" /
                                                             "poles.geojson"), "--json")
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    assert report["total_length_m"] == pytest.approx(1000.0, abs=1.0)
    # The eastbound lane (y = -1.6) sees, ahead within 12 m, its right-kerb poles at
    # x = 0, 50, ..., 500 (y = -4.2, 2.6 m aside) from the 11.71 m before each, and the
    # left-kerb poles at x = 25, ..., 475 (y = +4.2, 5.8 m aside) from the 10.50 m before each.
    right = math.sqrt(12.0**2 - 2.6**2)
    left = math.sqrt(12.0**2 - 5.8**2)
    east = next(lane for lane in report["lanes"] if lane["lane"] == "road_1")
    assert east["covered_fraction"] == pytest.approx((10 * right + 10 * left) / 500.0, rel=0.01)
    assert east["longest_gap_m"] == pytest.approx(25.0 - left, abs=0.5)


def test_coverage_of_the_demo_routes_with_a_map(tmp_path: Path) -> None:
    png = tmp_path / "maps" / "cov.png"
    done = cosim("poles", "coverage", str(OLD_TOWN_NET),
                 str(NETWORKS / "old_town" / "poles.geojson"), "--routes-from",
                 str(SCENARIOS / "demo.yaml"), "--plot", str(png))
    assert done.returncode == 0, done.stderr
    assert "routes" in done.stdout
    assert "cc0" in done.stdout
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(png.parent.glob("*.tmp"))
    # drawn over the streets of the run maps: the town, its roads and sidewalks
    from cosim.results.network_map import BACKGROUND, LANE_COLOURS

    share = colour_shares(png)
    assert share.get(BACKGROUND, 0.0) > 0.2
    assert share.get(LANE_COLOURS["sidewalk"], 0.0) > 0.005


@pytest.mark.parametrize(("args", "expected"), [
    (("generate", "missing.net.xml", "--out", "p.geojson"), "file not found"),
    (("generate", str(STRAIGHT_NET), "--out", "p.geojson", "--spacing", "0"),
     "argument --spacing: expected a number from 0.5 to 10000 m"),
    (("generate", str(STRAIGHT_NET), "--out", "p.geojson", "--spacing", "-3"),
     "expected a number from 0.5 to 10000 m"),
    (("generate", str(STRAIGHT_NET), "--out", "p.geojson", "--vclass", "car"),
     "--vclass: unknown vehicle class 'car'"),
    (("generate", str(STRAIGHT_NET), "--out", "p.geojson", "--sides", "top"),
     "invalid choice: 'top'"),
    (("generate", str(STRAIGHT_NET)), "the following arguments are required: --out"),
])
def test_generate_bad_input(tmp_path: Path, args: tuple[str, ...], expected: str) -> None:
    assert expected in one_error_line(cosim("poles", *args, cwd=tmp_path))


@pytest.mark.slow
def test_coverage_bad_layouts(tmp_path: Path) -> None:
    lines = tmp_path / "lines.geojson"
    lines.write_text(json.dumps({"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {},
         "geometry": {"type": "LineString", "coordinates": [[0, 0], [1, 1]]}}]}))
    line = one_error_line(cosim("poles", "coverage", str(STRAIGHT_NET), str(lines)))
    assert "lines.geojson: features[0]: geometry is LineString: expected a Point" in line
    far = tmp_path / "far.csv"
    far.write_text("id,x,y\nP1,100000,0\n")
    assert "pole layout outside the network" in one_error_line(
        cosim("poles", "coverage", str(STRAIGHT_NET), str(far)))
    bad = tmp_path / "bad.csv"
    bad.write_text("id,x,y\nP1,abc,0\n")
    assert "bad.csv" in one_error_line(cosim("poles", "coverage", str(STRAIGHT_NET), str(bad)))


def test_a_scenario_with_a_layout_off_its_network(tmp_path: Path) -> None:
    far = tmp_path / "far.csv"
    far.write_text("id,x,y\nP1,100000,0\n")
    scenario = tmp_path / "s.yaml"
    scenario.write_text(f"name: s\nnetwork: {STRAIGHT_NET}\npoles: far.csv\n")
    line = one_error_line(cosim("validate", str(scenario)))
    assert "s.yaml:3: poles:" in line
    assert "pole layout outside the network" in line
