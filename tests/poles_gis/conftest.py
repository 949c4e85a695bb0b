"""Networks shared by the poles_gis tests (read once per session)."""

from pathlib import Path

import pytest

from poles_gis.network import Network, read_network

DATA = Path(__file__).resolve().parent / "data"
ROOT = Path(__file__).resolve().parents[2]
OLD_TOWN = ROOT / "networks" / "old_town" / "old_town.net.xml"
STRAIGHT = ROOT / "networks" / "straight" / "straight.net.xml"  # projected, edges road/road_r
PLAIN_STRAIGHT = DATA / "straight.net.xml"  # the same road without projection, edges WE/EW
TEE = DATA / "tee.net.xml"
OSM_TOWN = DATA / "osm_town.net.xml.gz"


@pytest.fixture(scope="session")
def straight() -> Network:
    return read_network(STRAIGHT)


@pytest.fixture(scope="session")
def plain_straight() -> Network:
    return read_network(PLAIN_STRAIGHT)


@pytest.fixture(scope="session")
def tee() -> Network:
    return read_network(TEE)


@pytest.fixture(scope="session")
def old_town() -> Network:
    return read_network(OLD_TOWN)


@pytest.fixture(scope="session")
def osm_town() -> Network:
    return read_network(OSM_TOWN)
