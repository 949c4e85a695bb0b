"""`cosim network import-osm` on real OpenStreetMap data: the shared Kotka extract (ODbL, see
networks/kotka/NOTICE), its poles and its starter scenario, which runs; and the three real
networks of networks/ are what their sources build."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from cosim import cli
from cosim.scenario import load_scenario
from cosim.simulation import run_scenario
from tests.conftest import NETWORKS

KOTKA_OSM = NETWORKS / "kotka" / "kotka.osm.gz"


@pytest.fixture(scope="module")
def kotka(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("real") / "kotka"
    assert cli.main(["network", "import-osm", str(KOTKA_OSM), "--out", str(out)]) == 0
    return out


def test_the_real_extract_imports(kotka: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert (kotka / "kotka.osm.gz").read_bytes() == KOTKA_OSM.read_bytes()
    assert 'osm-files value="kotka.osm.gz"' in (kotka / "kotka.netccfg").read_text()
    assert cli.main(["validate", str(kotka / "kotka.yaml")]) == 0
    out = capsys.readouterr().out
    assert "1 cybercar(s): cc0 1392 m; 1253 poles" in out
    # the starter route is drawn with the seed: the same as the committed one
    assert (kotka / "kotka.yaml").read_bytes() == (NETWORKS / "kotka" / "kotka.yaml").read_bytes()


def test_its_poles_are_those_committed(kotka: Path) -> None:
    fresh = (kotka / "poles.geojson").read_bytes()
    assert fresh == (NETWORKS / "kotka" / "poles.geojson").read_bytes()
    assert len(json.loads(fresh)["features"]) == 1253


def test_its_starter_scenario_runs(kotka: Path, tmp_path: Path) -> None:
    scenario_file = kotka / "kotka.yaml"
    scenario = load_scenario(scenario_file, {"duration_s": 40})
    summary = run_scenario(scenario, tmp_path / "run", source=scenario_file)
    assert summary["complete"]
    cc0 = summary["cybercars"]["cc0"]
    assert cc0["distance_m"] > 60.0  # 30 s of driving from t = 10 s
    assert cc0["localisation"]["poles_matched"] > 50
    assert cc0["localisation"]["position_max_m"] < 0.5


@pytest.mark.parametrize(("name", "edges", "poles"),
                         [("kotka", 1121, 1253), ("helsinki", 1112, 123),
                          ("bad_hersfeld", 1226, 547)])
def test_the_real_networks(name: str, edges: int, poles: int,
                           capsys: pytest.CaptureFixture[str]) -> None:
    directory = NETWORKS / name
    assert (directory / "NOTICE").read_text().count("Open Database License") == 1
    assert cli.main(["validate", str(directory / f"{name}.yaml")]) == 0
    assert f"; {poles} poles" in capsys.readouterr().out
    text = (directory / f"{name}.net.xml").read_text(encoding="utf-8")
    normal = text.count('<edge id="') - text.count('<edge id=":')
    assert normal == edges
    assert all(f.stat().st_size < 5_000_000 for f in directory.iterdir())
