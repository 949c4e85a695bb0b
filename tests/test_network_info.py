"""`cosim network info`: a network's extent, lanes and drivable edges, and its map."""

from __future__ import annotations

from pathlib import Path

import pytest
import shapely

from cosim import cli
from cosim.network_info import network_info
from cosim.results.network_map import network_polygons
from cosim.world.network import load_network
from tests.conftest import NETWORKS

OLD_TOWN = NETWORKS / "old_town" / "old_town.net.xml"
KOTKA = NETWORKS / "kotka" / "kotka.net.xml"


def test_the_summary_of_old_town(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["network", "info", str(OLD_TOWN)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0] == "old_town.net.xml: 136 edges, 48 junctions, 4 traffic lights"
    assert out[1] == "extent: x 105 to 995 m, y 90 to 1010 m (0.89 x 0.92 km)"
    assert out[2].startswith("geo-reference: +proj=utm +zone=31 +datum=WGS84")
    assert out[2].endswith("projected x, y = net x, y - (-387590.0, -5366570.0) m")
    assert "shared lane 0.8 km" in out[3] and "sidewalk 17.4 km" in out[3]
    assert out[4] == "edges a cybercar may drive: 132"


def test_the_edges_a_cybercar_may_drive_with_their_names_and_limits(
        capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["network", "info", str(OLD_TOWN), "--edges"]) == 0
    rows = {line.split()[0]: line for line in capsys.readouterr().out.splitlines()[6:]}
    assert len(rows) == 132
    assert rows["bd_Chasles_2"].split()[1:6] == ["165.3", "m", "50", "km/h", "2"]
    assert rows["bd_Chasles_2"].endswith("no  Boulevard Chasles")
    # the pedestrian zone round the cathedral: 15 km/h, shared with pedestrians
    shared = [r for r in rows.values() if r.split()[3:7] == ["15", "km/h", "1", "yes"]]
    assert any(r.startswith("cloitre_Notre_Dame") for r in shared)
    assert all(not r.startswith("bd_") for r in shared)


def test_the_map_covers_the_network_with_every_kind_of_area(tmp_path: Path) -> None:
    out = tmp_path / "maps" / "old_town.png"
    assert cli.main(["network", "info", str(OLD_TOWN), "--map", str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(out.parent.glob(".*.tmp"))
    polygons = network_polygons(load_network(OLD_TOWN))
    # the lanes' full widths reach beyond SUMO's boundary of the centre lines (105-995 m,
    # 90-1010 m) by the width of a road and its sidewalk
    xmin, ymin, xmax, ymax = polygons.bounds
    assert 90.0 < xmin < 105.0 and 995.0 < xmax < 1010.0
    assert 75.0 < ymin < 90.0 and 1010.0 < ymax < 1025.0
    counts = {kind: len(areas) for kind, areas in polygons.areas.items()}
    assert counts["junction"] == 48
    assert counts["crossing"] > 0 and counts["walking_area"] > 0
    assert counts["shared_lane"] > 0 and counts["sidewalk"] > counts["shared_lane"]
    # the lanes cover what SUMO says they cover: 22.4 km of road lanes 3.2 m wide or so
    road = sum(shapely.Polygon(o).area for o in polygons.areas["lane"])
    assert 22_400 * 2.9 < road < 22_400 * 3.6


def test_a_real_city_centre_is_summed_up(capsys: pytest.CaptureFixture[str]) -> None:
    info = network_info(load_network(KOTKA))
    assert info.edges > 1000 and len(info.cybercar_edges) > 500
    assert info.geo_projection is not None and "utm" in info.geo_projection
    assert all(e.length_m > 0.0 and e.speed_limit_mps > 0.0 for e in info.cybercar_edges)
    assert sum(info.lane_km.values()) > 100.0


@pytest.mark.parametrize(("args", "expected"), [
    (["nowhere.net.xml"], "nowhere.net.xml"),
    ([str(OLD_TOWN), "--map", str(NETWORKS)], "is a directory"),
])
def test_bad_input_is_refused_in_one_line(args: list[str], expected: str,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["network", "info", *args]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and expected in err[0], err
