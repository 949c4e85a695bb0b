"""Shared fixtures: the repository's networks and scenarios."""

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
NETWORKS = ROOT / "networks"
SCENARIOS = ROOT / "scenarios"
TINY_NET = NETWORKS / "tiny" / "tiny.net.xml"
OLD_TOWN_NET = NETWORKS / "old_town" / "old_town.net.xml"
STRAIGHT_NET = NETWORKS / "straight" / "straight.net.xml"


@pytest.fixture
def tiny_scenario(tmp_path: Path) -> Path:
    """A short scenario on the tiny network: one cybercar from west to east, light traffic."""
    path = tmp_path / "tiny.yaml"
    path.write_text(f"""\
name: tiny
network: {TINY_NET}
duration_s: 60
seed: 3
demand: {{pedestrians_per_hour: 600, vehicles_per_hour: 200, bicycles_per_hour: 60}}
cybercars:
  - id: cc0
    route: {{edges: [w2c, c2e, e2x]}}
    depart_s: 2
""")
    return path
