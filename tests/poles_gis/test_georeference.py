"""A pole layout read against a network must belong to it: positions from the WGS84 geometry
through the network's own projection, x_net/y_net agreeing within a metre, every pole on the
network. A layout made for another city or another network is refused in one line."""

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from poles_gis.errors import PoleInputError
from poles_gis.formats import AGREEMENT_M, read_csv, read_geojson, read_poles, write_geojson
from poles_gis.layout import generate_layout
from poles_gis.network import Network, read_network
from poles_gis.pole import Pole
from tests.poles_gis.conftest import ROOT

KOTKA = ROOT / "networks" / "kotka"


@pytest.fixture(scope="module")
def kotka() -> Network:
    return read_network(KOTKA / "kotka.net.xml")


@pytest.fixture(scope="module")
def layout(old_town: Network) -> list[Pole]:
    return generate_layout(old_town)[:20]


def written(tmp_path: Path, poles: list[Pole], net: Network) -> dict[str, Any]:
    path = tmp_path / "poles.geojson"
    write_geojson(path, poles, net)
    document: dict[str, Any] = json.loads(path.read_text())
    return document


def save(tmp_path: Path, document: dict[str, Any], name: str = "edited.geojson") -> Path:
    path = tmp_path / name
    path.write_text(json.dumps(document))
    return path


def refusal(call: Any, *args: Any) -> str:
    with pytest.raises(PoleInputError) as excinfo:
        call(*args)
    text = str(excinfo.value)
    assert "\n" not in text
    return text


def test_a_layout_of_kotka_is_refused_on_old_town(kotka: Network, old_town: Network) -> None:
    path = KOTKA / "poles.geojson"
    assert len(read_poles(path, kotka)) == 1253
    message = refusal(read_poles, path, old_town)
    assert message.startswith(f"{path}: features[0]: pole layout outside the network: ")
    assert "2117 km from the bounding box of old_town.net.xml" in message


def test_net_coordinates_that_fit_another_network_do_not_fool_it(
    tmp_path: Path, kotka: Network, old_town: Network
) -> None:
    """Kotka's poles whose x_net/y_net fall inside old_town's box: refused all the same,
    since the geometry says where they are."""
    document = json.loads((KOTKA / "poles.geojson").read_text())
    xmin, ymin, xmax, ymax = old_town.bounds
    document["features"] = [
        f for f in document["features"]
        if xmin < f["properties"]["x_net"] < xmax and ymin < f["properties"]["y_net"] < ymax]
    assert len(document["features"]) > 100
    path = save(tmp_path, document)
    assert len(read_geojson(path)) == len(document["features"])  # no network: nothing to check
    assert "pole layout outside the network" in refusal(read_geojson, path, old_town)


def test_positions_come_from_the_geometry(tmp_path: Path, old_town: Network,
                                          layout: list[Pole]) -> None:
    document = written(tmp_path, layout, old_town)
    document["features"][3]["properties"]["x_net"] += 0.9 * AGREEMENT_M
    poles = read_geojson(save(tmp_path, document), old_town)
    assert abs(poles[3].x - layout[3].x) < 1e-3  # the geometry, not the edited x_net
    assert np.hypot([p.x - q.x for p, q in zip(poles, layout, strict=True)],
                    [p.y - q.y for p, q in zip(poles, layout, strict=True)]).max() < 1e-3


def test_a_layout_read_back_has_the_positions_it_was_written_with(
    tmp_path: Path, old_town: Network, layout: list[Pole]
) -> None:
    """x_net/y_net within a millimetre of the geometry are the same point: taken as written."""
    poles = read_geojson(save(tmp_path, written(tmp_path, layout, old_town)), old_town)
    assert [(p.x, p.y) for p in poles] == [(round(q.x, 4), round(q.y, 4)) for q in layout]


@pytest.mark.parametrize(("key", "shift_m"), [("x_net", 1.5), ("y_net", -3.0)])
def test_x_net_y_net_that_disagree_with_the_geometry_are_refused(
    tmp_path: Path, old_town: Network, layout: list[Pole], key: str, shift_m: float
) -> None:
    document = written(tmp_path, layout, old_town)
    document["features"][5]["properties"][key] += shift_m
    path = save(tmp_path, document)
    message = refusal(read_geojson, path, old_town)
    assert message.startswith(f"{path}: features[5]: x_net/y_net (")
    assert f"are {abs(shift_m):.1f} m from the geometry (" in message
    assert "through the projection of old_town.net.xml" in message
    assert "expected at most 1 m" in message


def test_a_layout_for_another_net_offset_is_refused(tmp_path: Path, old_town: Network,
                                                    layout: list[Pole]) -> None:
    """The same town, converted again with another netOffset: the layout's x_net/y_net
    belong to the old conversion, its geometry to the town; positions from the geometry
    through the new network are right, and x_net/y_net are refused."""
    text = old_town.source.read_text(encoding="utf-8")
    moved = tmp_path / "moved.net.xml"
    moved.write_text(text.replace('netOffset="-387590.00,-5366570.00"',
                                  'netOffset="-387490.00,-5366570.00"'), encoding="utf-8")
    other = read_network(moved)
    path = save(tmp_path, written(tmp_path, layout, old_town))
    assert "are 100.0 m from the geometry" in refusal(read_geojson, path, other)
    document = written(tmp_path, layout, old_town)
    for feature in document["features"]:
        del feature["properties"]["x_net"], feature["properties"]["y_net"]
    poles = read_geojson(save(tmp_path, document, "survey.geojson"), other)
    assert poles[0].x == pytest.approx(layout[0].x + 100.0, abs=1e-3)


def test_a_layout_in_net_coordinates_is_checked_too(tmp_path: Path, plain_straight: Network
                                                    ) -> None:
    document = written(tmp_path, generate_layout(plain_straight), plain_straight)
    assert "crs_note" in document
    document["features"][1]["properties"]["y_net"] += 2.0
    message = refusal(read_geojson, save(tmp_path, document))
    assert "features[1]: x_net/y_net" in message and "the geometry's net coordinates" in message
    document["features"][1]["properties"]["y_net"] -= 2.0
    document["features"][2]["geometry"]["coordinates"][0] += 5000.0
    document["features"][2]["properties"]["x_net"] += 5000.0
    message = refusal(read_geojson, save(tmp_path, document), plain_straight)
    assert "features[2]: pole layout outside the network" in message


def test_a_wgs84_layout_needs_a_projected_network(tmp_path: Path, straight: Network,
                                                  plain_straight: Network) -> None:
    path = save(tmp_path, written(tmp_path, generate_layout(straight), straight))
    assert len(read_geojson(path, straight)) > 0
    assert "no geo projection" in refusal(read_geojson, path, plain_straight)


def test_a_csv_in_lon_lat_for_another_city_is_refused(tmp_path: Path, kotka: Network,
                                                      old_town: Network) -> None:
    path = tmp_path / "poles.csv"
    lon, lat = kotka.to_lonlat(500.0, 500.0)
    path.write_text(f"id,lon,lat\nA,{lon},{lat}\n")
    assert len(read_csv(path, kotka)) == 1
    message = refusal(read_csv, path, old_town)
    assert message.startswith(f"{path}: line 2: pole layout outside the network: pole 'A'")
