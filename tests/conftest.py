"""Shared fixtures: the repository's networks and scenarios."""

from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
NETWORKS = ROOT / "networks"
SCENARIOS = ROOT / "scenarios"
TINY_NET = NETWORKS / "tiny" / "tiny.net.xml"
OLD_TOWN_NET = NETWORKS / "old_town" / "old_town.net.xml"
STRAIGHT_NET = NETWORKS / "straight" / "straight.net.xml"
