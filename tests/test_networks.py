"""The committed networks match their plain-XML sources, and carry what scenarios rely on."""

import subprocess
import sys

import pytest

from cosim.world.network import CYBERCAR_VCLASS, load_network
from tests.conftest import NETWORKS, OLD_TOWN_NET, TINY_NET


def test_committed_networks_are_built_from_their_sources() -> None:
    done = subprocess.run([sys.executable, str(NETWORKS / "build.py"), "--check"],
                          capture_output=True, text=True, check=False, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr


def test_old_town_is_a_geo_referenced_city_centre() -> None:
    net = load_network(OLD_TOWN_NET).net
    lon, lat = net.convertXY2LonLat(573.6, 601.9)  # the cathedral of Chartres
    assert lon == pytest.approx(1.4876, abs=2e-4)
    assert lat == pytest.approx(48.4477, abs=2e-4)
    junctions = [n for n in net.getNodes() if n.getType() != "dead_end"]
    assert len(junctions) >= 30
    xmin, ymin, xmax, ymax = net.getBoundary()
    assert 700 < xmax - xmin < 1300
    assert 700 < ymax - ymin < 1300
    assert sum(n.getType() == "traffic_light" for n in net.getNodes()) >= 3


def test_old_town_has_a_pedestrian_zone_shared_with_cybercars_only() -> None:
    net = load_network(OLD_TOWN_NET).net
    zone = [e for e in net.getEdges(withInternal=False)
            if e.allows("pedestrian") and e.allows(CYBERCAR_VCLASS)
            and not e.allows("passenger")]
    shared = [e for e in zone if len(e.getLanes()) == 1]
    assert sum(e.getLength() for e in shared) > 300.0
    for edge in shared:
        assert not edge.allows("bicycle")


def test_every_road_has_a_sidewalk() -> None:
    net = load_network(OLD_TOWN_NET).net
    for edge in net.getEdges(withInternal=False):
        if edge.allows("passenger"):
            assert edge.getLanes()[0].getPermissions() == {"pedestrian"}, edge.getID()


def test_tiny_routes_used_by_the_tests_exist() -> None:
    network = load_network(TINY_NET)
    network.check_chain(["w2c", "c2e", "e2x"])
    network.check_chain(["n2p", "p2q", "q2r", "r2n"], loop=True)
