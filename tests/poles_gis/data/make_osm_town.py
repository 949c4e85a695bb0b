"""Write ``osm_town.osm``, an irregular OSM town, and import it with netconvert.

Test data for poles_gis (standard library only). The town is a jittered, gently warped grid of
blocks with curved streets drawn with many nodes per way, tagged like OpenStreetMap data:

* highway=primary avenues (one with a bus lane each way, ``bus:lanes:*=|designated``),
  secondary and residential streets, some of them one-way (``oneway=yes`` / ``oneway=-1``),
  a short ``highway=busway``;
* two roundabouts (``junction=roundabout``);
* highway=service dead ends into the blocks, footways and cycleways across blocks, a
  highway=pedestrian zone in the centre;
* a ``railway=rail`` line across the town with level crossings.

Usage (from the repository root)::

    .venv/bin/python tests/poles_gis/data/make_osm_town.py

writes ``osm_town.osm`` beside this file, then runs netconvert (found next to the running
Python, or on PATH) to write ``osm_town.net.xml.gz``. The output is deterministic (fixed seed).
"""

from __future__ import annotations

import gzip
import math
import random
import shutil
import subprocess
import sys
from dataclasses import dataclass, field
from itertools import pairwise
from pathlib import Path
from xml.sax.saxutils import quoteattr

HERE = Path(__file__).resolve().parent
OSM_FILE = HERE / "osm_town.osm.gz"
NET_FILE = HERE / "osm_town.net.xml.gz"

LAT0, LON0 = 48.4460, 1.5150  # south-west corner of the town
EARTH_RADIUS_M = 6_371_000.0
COLUMNS, ROWS = 28, 24  # grid intersections
BLOCK_M = 92.0  # mean block size
NODE_STEP_M = 8.0  # distance between geometry nodes along a street
RAIL_ROW = 3  # the railway crosses the town between rows RAIL_ROW and RAIL_ROW + 1
PRIMARY_ROWS, PRIMARY_COLUMNS = {7, 17}, {9, 19}
BUS_ROW = 7
ROUNDABOUTS = {(5, 12): 16.0, (21, 13): 14.0}  # grid intersection: radius in metres
PEDESTRIAN_ZONE = (range(12, 15), range(10, 13))  # blocks (columns, rows) of the zone


@dataclass
class Town:
    """Nodes (id: x, y, tags) and ways (id: node ids, tags) in local metres."""

    rng: random.Random
    nodes: dict[int, tuple[float, float, dict[str, str]]] = field(default_factory=dict)
    ways: list[tuple[list[int], dict[str, str]]] = field(default_factory=list)

    def node(self, x: float, y: float, **tags: str) -> int:
        node_id = len(self.nodes) + 1
        self.nodes[node_id] = (x, y, tags)
        return node_id

    def way(self, node_ids: list[int], **tags: str) -> None:
        self.ways.append((node_ids, tags))

    def curve(self, a: int, b: int, bulge_m: float) -> list[int]:
        """Node ids from a to b along an arc that bulges by bulge_m, an even number of steps."""
        (xa, ya, _), (xb, yb, _) = self.nodes[a], self.nodes[b]
        length = math.hypot(xb - xa, yb - ya)
        steps = max(2, 2 * round(length / NODE_STEP_M / 2))
        nx, ny = -(yb - ya) / length, (xb - xa) / length
        ids = [a]
        for k in range(1, steps):
            t = k / steps
            side = bulge_m * math.sin(math.pi * t) + self.rng.uniform(-0.25, 0.25)
            ids.append(self.node(xa + t * (xb - xa) + side * nx, ya + t * (yb - ya) + side * ny))
        return [*ids, b]


def grid_position(rng: random.Random, i: int, j: int) -> tuple[float, float]:
    """Jittered, warped position of grid intersection (i, j) in metres."""
    x = i * BLOCK_M + rng.uniform(-16, 16)
    y = j * BLOCK_M + rng.uniform(-16, 16)
    return x + 30.0 * math.sin(y / 420.0), y + 22.0 * math.sin(x / 510.0)


def street_tags(rng: random.Random, i: int, j: int, horizontal: bool) -> dict[str, str]:
    """OSM tags of the street segment starting at intersection (i, j)."""
    line = j if horizontal else i
    if (horizontal and j in PRIMARY_ROWS) or (not horizontal and i in PRIMARY_COLUMNS):
        tags = {"highway": "primary", "name": f"Avenue {line}", "maxspeed": "50"}
        if horizontal and j == BUS_ROW:
            tags.update({"lanes": "4", "bus:lanes:forward": "|designated",
                         "bus:lanes:backward": "|designated"})
        return tags
    if line % 5 == 2:
        return {"highway": "secondary", "name": f"Boulevard {line}", "maxspeed": "50"}
    tags = {"highway": "residential", "name": f"Rue {'HV'[horizontal]}{line}", "maxspeed": "30"}
    if line % 4 == 1:
        tags["oneway"] = "yes" if (line // 4) % 2 == 0 else "-1"
    if rng.random() < 0.04:
        tags["highway"] = "living_street"
    return tags


def in_pedestrian_zone(i: int, j: int, horizontal: bool) -> bool:
    """True if the segment from (i, j) lies inside (not on the rim of) the pedestrian zone."""
    columns, rows = PEDESTRIAN_ZONE
    if horizontal:
        return i in columns and j in rows and j != rows.start
    return i in columns and j in rows and i != columns.start


def build_town(seed: int = 20261213) -> Town:
    """The whole town, deterministic for `seed`."""
    rng = random.Random(seed)
    town = Town(rng)
    corners = {
        (i, j): town.node(*grid_position(rng, i, j)) for j in range(ROWS) for i in range(COLUMNS)
    }
    rings = {ij: roundabout(town, corners[ij], radius) for ij, radius in ROUNDABOUTS.items()}
    midpoints: dict[tuple[int, int, bool], int] = {}
    for (i, j) in corners:
        for horizontal, (di, dj) in ((True, (1, 0)), (False, (0, 1))):
            if (i + di, j + dj) not in corners:
                continue
            tags = street_tags(rng, i, j, horizontal)
            if tags["highway"] == "residential" and rng.random() < 0.07:
                continue  # a missing street: T junctions and irregular blocks
            if in_pedestrian_zone(i, j, horizontal):
                tags = {"highway": "pedestrian", "name": "Zone piétonne"}
            if (i, j, horizontal) == (15, 4, False):
                tags = {"highway": "busway", "name": "Voie bus", "oneway": "yes"}
            a = arm_end(town, rings, corners, (i, j), (i + di, j + dj))
            b = arm_end(town, rings, corners, (i + di, j + dj), (i, j))
            bulge = 0.0 if (not horizontal and j == RAIL_ROW) else rng.uniform(-7, 7)
            ids = town.curve(a, b, bulge)
            town.way(ids, **tags)
            midpoints[(i, j, horizontal)] = ids[len(ids) // 2]
    add_block_paths(town, midpoints)
    add_railway(town, corners, midpoints)
    return town


def roundabout(town: Town, centre: int, radius: float) -> list[int]:
    """A counter-clockwise junction=roundabout ring around node `centre`; its node ids."""
    cx, cy, _ = town.nodes[centre]
    ring = [
        town.node(cx + radius * math.cos(2 * math.pi * k / 16),
                  cy + radius * math.sin(2 * math.pi * k / 16))
        for k in range(16)
    ]
    town.way([*ring, ring[0]], highway="secondary", junction="roundabout", name="Rond-point")
    return ring


def arm_end(
    town: Town, rings: dict[tuple[int, int], list[int]], corners: dict[tuple[int, int], int],
    here: tuple[int, int], there: tuple[int, int],
) -> int:
    """The node where the street from `here` towards `there` starts: the corner or a ring node."""
    if here not in rings:
        return corners[here]
    tx, ty, _ = town.nodes[corners[there]]
    return min(rings[here], key=lambda n: math.hypot(town.nodes[n][0] - tx, town.nodes[n][1] - ty))


def add_block_paths(town: Town, midpoints: dict[tuple[int, int, bool], int]) -> None:
    """Service dead ends, footways and cycleways inside the blocks."""
    rng = town.rng
    for (i, j, horizontal), middle in sorted(midpoints.items()):
        x, y, _ = town.nodes[middle]
        draw = rng.random()
        if horizontal and draw < 0.22:
            end = town.node(x + rng.uniform(-5, 5), y + 34.0)
            town.way(town.curve(middle, end, rng.uniform(-3, 3)), highway="service")
        elif horizontal and draw < 0.50 and (i, j + 1, True) in midpoints:
            top = midpoints[(i, j + 1, True)]
            bend = town.node(x + rng.uniform(-20, 20), (y + town.nodes[top][1]) / 2)
            town.way(town.curve(middle, bend, 2.0)[:-1] + town.curve(bend, top, -2.0),
                     highway="footway")
        elif not horizontal and draw < 0.12 and (i + 1, j, False) in midpoints:
            right = midpoints[(i + 1, j, False)]
            town.way(town.curve(middle, right, rng.uniform(-10, 10)), highway="cycleway")


def add_railway(
    town: Town, corners: dict[tuple[int, int], int], midpoints: dict[tuple[int, int, bool], int]
) -> None:
    """A railway=rail line across the town, with level crossings at the streets it meets."""
    crossings = []
    for i in range(COLUMNS):
        node = midpoints.get((i, RAIL_ROW, False))
        if node is None:  # no street here: the line passes between the two corners
            (xa, ya, _), (xb, yb, _) = (town.nodes[corners[(i, RAIL_ROW + d)]] for d in (0, 1))
            node = town.node((xa + xb) / 2, (ya + yb) / 2)
        else:
            town.nodes[node][2]["railway"] = "level_crossing"
        crossings.append(node)
    x0, y0, _ = town.nodes[crossings[0]]
    x1, y1, _ = town.nodes[crossings[-1]]
    west, east = town.node(x0 - 250.0, y0), town.node(x1 + 250.0, y1)
    stops = [west, *crossings, east]
    line = [west]
    for a, b in pairwise(stops):
        line += town.curve(a, b, 0.0)[1:]
    town.way(line, railway="rail", name="Ligne Paris-Chartres", usage="main")


def to_lonlat(x: float, y: float) -> tuple[float, float]:
    """Local metres east/north of the town's corner to (lon, lat) degrees."""
    lat = LAT0 + math.degrees(y / EARTH_RADIUS_M)
    lon = LON0 + math.degrees(x / (EARTH_RADIUS_M * math.cos(math.radians(LAT0))))
    return lon, lat


def write_osm(town: Town, path: Path) -> None:
    """Write `town` as an OSM XML file."""
    lines = ['<?xml version="1.0" encoding="UTF-8"?>',
             '<osm version="0.6" generator="make_osm_town.py">']
    for node_id, (x, y, tags) in town.nodes.items():
        lon, lat = to_lonlat(x, y)
        head = f'  <node id="{node_id}" lat="{lat:.7f}" lon="{lon:.7f}" version="1"'
        if not tags:
            lines.append(head + "/>")
            continue
        lines.append(head + ">")
        lines += [f"    <tag k={quoteattr(k)} v={quoteattr(v)}/>" for k, v in tags.items()]
        lines.append("  </node>")
    for way_id, (node_ids, tags) in enumerate(town.ways, start=1):
        lines.append(f'  <way id="{way_id}" version="1">')
        lines += [f'    <nd ref="{n}"/>' for n in node_ids]
        lines += [f"    <tag k={quoteattr(k)} v={quoteattr(v)}/>" for k, v in tags.items()]
        lines.append("  </way>")
    lines.append("</osm>")
    # mtime=0: the same town gives the same compressed bytes
    with path.open("wb") as raw, gzip.GzipFile(fileobj=raw, mode="wb", mtime=0) as stream:
        stream.write(("\n".join(lines) + "\n").encode("utf-8"))


def netconvert_command(osm: Path, net: Path) -> list[str]:
    """The netconvert call that imports `osm` into `net` (both in HERE, the working directory)."""
    beside_python = Path(sys.executable).with_name("netconvert")
    binary = str(beside_python) if beside_python.exists() else shutil.which("netconvert")
    if binary is None:
        raise SystemExit("netconvert not found (install eclipse-sumo)")
    return [
        binary, "--osm-files", osm.name, "--output-file", net.name,
        "--proj.utm", "--geometry.remove", "false",
        "--sidewalks.guess", "--crossings.guess", "--walkingareas",
        "--junctions.join", "--tls.guess", "--output.street-names",
        "--no-turnarounds.except-deadend", "--osm.lane-access",
        "--no-warnings",
    ]


def main() -> None:
    town = build_town()
    write_osm(town, OSM_FILE)
    print(f"{OSM_FILE.name}: {len(town.nodes)} nodes, {len(town.ways)} ways")
    subprocess.run(netconvert_command(OSM_FILE, NET_FILE), check=True, cwd=HERE)
    print(f"{NET_FILE.name}: {NET_FILE.stat().st_size / 1e6:.1f} MB")


if __name__ == "__main__":
    main()
