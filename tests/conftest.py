"""Shared fixtures: the repository's networks and scenarios."""

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
NETWORKS = ROOT / "networks"
SCENARIOS = ROOT / "scenarios"
TINY_NET = NETWORKS / "tiny" / "tiny.net.xml"
OLD_TOWN_NET = NETWORKS / "old_town" / "old_town.net.xml"
STRAIGHT_NET = NETWORKS / "straight" / "straight.net.xml"

CROSSING = "{edges: [w2c, c2e, e2x]}"
"""A route of the tiny network: across the crossroads."""
LOOP = "{edges: [n2p, p2q, q2r, r2n], loop: true}"
"""A route of the tiny network: round its block, for ever."""


def colour_shares(picture: Path) -> dict[str, float]:
    """The share of a picture's pixels of each colour ('#rrggbb')."""
    import numpy as np
    from PIL import Image

    with Image.open(picture) as opened:
        pixels = np.asarray(opened.convert("RGB")).reshape(-1, 3)
    colours, counts = np.unique(pixels, axis=0, return_counts=True)
    return {"#" + "".join(f"{v:02x}" for v in c): n / len(pixels)
            for c, n in zip(colours, counts, strict=True)}


def write_tiny_scenario(directory: Path, *, duration_s: float = 30.0, seed: int = 1,
                        demand: str = "pedestrians_per_hour: 300",
                        cybercars: tuple[tuple[str, str, float], ...] = (
                            ("cc0", CROSSING, 2.0), ("cc1", LOOP, 3.0)),
                        extra: str = "") -> Path:
    """A scenario on the tiny network, written to `directory/tiny.yaml`: cybercars as
    (id, route, departure), demand as YAML flow-mapping items, `extra` appended as is."""
    cars = "".join(f"  - id: {car}\n    route: {route}\n    depart_s: {depart:g}\n"
                   for car, route, depart in cybercars)
    path = directory / "tiny.yaml"
    path.write_text(f"name: tiny\nnetwork: {TINY_NET}\npoles: {TINY_NET.parent / 'poles.geojson'}\n"
                    f"duration_s: {duration_s:g}\nseed: {seed}\ndemand: {{{demand}}}\n"
                    f"cybercars:\n{cars}{extra}")
    return path


@pytest.fixture(scope="session")
def finished_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A finished run directory of one cybercar looping the tiny network among walkers,
    for tests that read, or copy and damage, a run's records (never to be written)."""
    from cosim.scenario import load_scenario
    from cosim.simulation import run_scenario

    directory = tmp_path_factory.mktemp("finished")
    path = write_tiny_scenario(directory, seed=3, demand="pedestrians_per_hour: 600",
                               cybercars=(("cc0", LOOP, 2),))
    run_scenario(load_scenario(path), directory / "run", source=path)
    return directory / "run"
