"""`cosim network import-osm`: a pedestrian-ready SUMO network from an OpenStreetMap file,
with its pole layout and a starter scenario.

What is written into the output directory ``OUT`` (its name is the network's name ``NAME``):

- ``NAME.osm`` (or ``NAME.osm.gz`` for a gzipped source, which netconvert reads as it is): a
  copy of the source, so that the directory rebuilds on its own;
- ``osmNetconvert.typ.xml``, ``osmNetconvertPedestrians.typ.xml``: SUMO's own type maps
  (speeds, lanes, permissions and sidewalk widths of OSM's highway classes), copied from
  the installed SUMO, and ``cybercars.typ.xml``: what cosim changes in them (cybercars, class
  ``custom1``, may also drive in pedestrian streets, both ways, at 15 km/h, as in the old
  town of ``networks/old_town``; elsewhere the class is already allowed wherever cars are);
- ``NAME.netccfg``: the netconvert configuration (so that ``networks/build.py`` rebuilds it
  when OUT is under ``networks/``), and ``NAME.net.xml``, the network. netconvert keeps the
  geo-reference (UTM projection, in ``<location>``), which the pole layout's WGS84
  coordinates need;
- ``poles.geojson``: poles every 50 m along every street the cybercars may use;
- ``NAME.yaml``: a starter scenario, one cybercar on a route of 600-1500 m it can drive
  (drawn with the seed) among some traffic, with the time it needs,
  validated before the command returns.

The netconvert options are those of a network for pedestrian simulation: sidewalks from the
OSM tags and guessed from the street classes, crossings and walking areas, junctions joined
where OSM splits one crossroads into several nodes, traffic lights from OSM's signals
(joined, the simple ones discarded), and only the largest connected part of the network
(islands of OSM data make routes that do not exist).

The network is read once (sumolib) for the starter route, the poles and the validation. The
wall time of each phase (netconvert, reading the network, the poles, the starter scenario and
its validation) is reported, so that a slow import of a large city says where the time goes.
"""

from __future__ import annotations

import argparse
import gzip
import io
import math
import re
import shutil
import tempfile
import time
import xml.etree.ElementTree as ET
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from rich.console import Console

from cosim.errors import InputError
from cosim.paths import is_sumo_safe
from cosim.world.sumo_tools import SumoError, run_tool, sumo_binary

if TYPE_CHECKING:  # the command line imports this module: the network code only when used
    from cosim.world.network import RoadNetwork
    from cosim.world.routes import DrawnRoute
    from poles_gis.pole import Pole

NETCONVERT_OPTIONS = {
    "sidewalks.guess": "true",
    "osm.sidewalks": "true",
    "crossings.guess": "true",
    "walkingareas": "true",
    "junctions.join": "true",
    "tls.guess-signals": "true",
    "tls.discard-simple": "true",
    "tls.join": "true",
    "roundabouts.guess": "true",
    "geometry.remove": "true",
    "remove-edges.isolated": "true",
    "keep-edges.components": "1",
    "output.street-names": "true",
    "output.original-names": "true",
}
"""Options of the netconvert configuration beyond input and output (see the module doc)."""

SUMO_TYPE_MAPS = ("osmNetconvert.typ.xml", "osmNetconvertPedestrians.typ.xml")

CYBERCAR_TYPES = """\
<?xml version="1.0" encoding="UTF-8"?>
<!-- What cosim changes in SUMO's OSM type maps (read after them): cybercars (class custom1)
     also drive in pedestrian streets, both ways, at 15 km/h. -->
<types>
    <type id="highway.pedestrian" allow="pedestrian custom1" oneway="false" speed="4.17"
          width="3.50"/>
    <type id="highway.living_street" speed="4.17"/>
</types>
"""

STARTER_DEMAND = {"pedestrians_per_hour": 600, "vehicles_per_hour": 200,
                  "bicycles_per_hour": 30}
"""The starter scenario's background traffic, where the network carries each mode."""
DEMAND_CLASSES = {"pedestrians_per_hour": "pedestrian", "vehicles_per_hour": "passenger",
                  "bicycles_per_hour": "bicycle"}
"""The SUMO class each mode of the demand travels as."""


@dataclass(frozen=True)
class ImportResult:
    """What an import wrote, and what the network holds."""

    network: Path
    poles: Path
    scenario: Path
    edges: int
    lanes_km: float
    crossings: int
    traffic_lights: int
    pole_count: int
    route: tuple[str, str]
    """The starter scenario's (from_edge, to_edge)."""
    no_traffic: tuple[str, ...] = ()
    """The modes of the demand that no edge of the network carries (left at 0 in the
    starter scenario): ``vehicles_per_hour``, say, on a pedestrian zone."""
    phases_s: dict[str, float] = field(default_factory=dict, compare=False)
    """Wall time of each phase [s], in order: netconvert, network, poles, scenario."""


def find_tool(name: str) -> str:
    """A SUMO program (netconvert) of the installed eclipse-sumo, else on PATH."""
    try:
        return sumo_binary(name)
    except SumoError as exc:
        raise InputError(str(exc)) from None


def _sumo_type_maps() -> Path:
    """SUMO's data/typemap directory."""
    import sumo

    typemap = Path(sumo.__file__).parent / "data" / "typemap"
    if not (typemap / SUMO_TYPE_MAPS[0]).is_file():
        raise InputError(f"SUMO's type maps are not in {typemap}")
    return typemap


def _is_gzipped(path: Path) -> bool:
    return path.suffix.lower() == ".gz"


def _open_osm(path: Path) -> gzip.GzipFile | io.BufferedReader:
    return gzip.GzipFile(path, "rb") if _is_gzipped(path) else path.open("rb")


def check_osm(path: Path) -> None:
    """A readable OpenStreetMap XML file (gzipped if its name ends in .gz), or a one-line
    InputError."""
    if not path.is_file():
        raise InputError("file not found: expected an OpenStreetMap file (.osm or .osm.gz)",
                         source=path)
    try:
        with _open_osm(path) as stream:
            events = ET.iterparse(stream, events=("start",))
            _event, root = next(events)
            if root.tag != "osm":
                raise InputError(f"not an OpenStreetMap file: its root is <{root.tag}>, "
                                 "expected <osm>", source=path)
            for _event, element in events:  # the whole file, so that netconvert gets valid XML
                element.clear()
    except StopIteration:
        raise InputError("empty file: expected an OpenStreetMap file", source=path) from None
    except ET.ParseError as exc:
        raise InputError(f"not valid XML: {exc}", source=path) from None
    except (OSError, EOFError) as exc:
        reason = getattr(exc, "strerror", None) or str(exc) or type(exc).__name__
        raise InputError(f"cannot read: {reason}", source=path) from None


def source_name(name: str, osm: Path) -> str:
    """The name of the copy of the source `osm` in the directory of network `name`."""
    return f"{name}.osm.gz" if _is_gzipped(osm) else f"{name}.osm"


def netccfg(name: str, osm_file: str | None = None) -> str:
    """The netconvert configuration of network `name` (paths relative to it), reading
    `osm_file` (default ``NAME.osm``)."""
    options = "\n".join(f'        <{key} value="{value}"/>'
                        for key, value in NETCONVERT_OPTIONS.items())
    types = ",".join([*SUMO_TYPE_MAPS, "cybercars.typ.xml"])
    return f"""\
<?xml version="1.0" encoding="UTF-8"?>
<!-- netconvert configuration of {name}, written by `cosim network import-osm`.
     Rebuild with: netconvert -c {name}.netccfg (paths are relative to this file). -->
<netconvertConfiguration>
    <input>
        <osm-files value="{osm_file or f"{name}.osm"}"/>
        <type-files value="{types}"/>
    </input>
    <output>
        <output-file value="{name}.net.xml"/>
    </output>
    <options>
{options}
    </options>
</netconvertConfiguration>
"""


def import_osm(osm: Path, out_dir: Path, *, spacing_m: float = 50.0,
               seed: int = 1) -> ImportResult:
    """Convert `osm` into a network directory `out_dir` (see the module doc).

    Raises:
        InputError: a bad OSM file, netconvert's error (one line), or a network without a
            street the cybercars may use.
    """
    phases: dict[str, float] = {}
    with _timed(phases, "netconvert"):
        check_osm(osm)
        name = out_dir.name
        if not is_sumo_safe(name):
            raise InputError(f"the directory's name {name!r} names the network's files, and "
                             "SUMO splits its file lists at commas: use letters, digits and "
                             "_ . + - = @ % ~ only", source=out_dir, field="--out")
        try:
            out_dir.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InputError(f"cannot create the directory: {exc.strerror}",
                             source=out_dir) from None
        source = out_dir / source_name(name, osm)
        if osm.resolve() != source.resolve():
            shutil.copyfile(osm, source)
        typemap = _sumo_type_maps()
        for file in SUMO_TYPE_MAPS:
            shutil.copyfile(typemap / file, out_dir / file)
        (out_dir / "cybercars.typ.xml").write_text(CYBERCAR_TYPES, encoding="utf-8")
        config = out_dir / f"{name}.netccfg"
        config.write_text(netccfg(name, source.name), encoding="utf-8")
        net_file = out_dir / f"{name}.net.xml"
        _netconvert(config, net_file, source, osm)
    return _finish(net_file, out_dir, name, spacing_m, seed, phases)


@contextmanager
def _timed(phases: dict[str, float], name: str) -> Iterator[None]:
    """Add the wall time of the block to ``phases[name]`` [s]."""
    start = time.perf_counter()
    try:
        yield
    finally:
        phases[name] = phases.get(name, 0.0) + time.perf_counter() - start


def _netconvert(config: Path, net_file: Path, source: Path, osm: Path) -> None:
    """Run the configuration in a scratch copy of its directory and move the network in
    when it is complete.

    netconvert echoes its options, paths included, into the network's header. Under a
    ``networks/`` directory it is run as ``networks/build.py`` runs it (from the directory
    above, on ``networks/NAME/NAME.netccfg``), so that ``build.py --check`` agrees.
    """
    inputs = [source, *(config.parent / f for f in (*SUMO_TYPE_MAPS, "cybercars.typ.xml"))]
    layout = (Path("networks", config.parent.name) if config.parent.parent.name == "networks"
              else Path())
    with tempfile.TemporaryDirectory(prefix=".netconvert-", dir=config.parent) as scratch:
        work = Path(scratch)
        (work / layout).mkdir(parents=True, exist_ok=True)
        for file in [config, *inputs]:
            shutil.copyfile(file, work / layout / file.name)
        completed = run_tool([find_tool("netconvert"), "-c", (layout / config.name).as_posix()],
                             cwd=work)
        built = work / layout / net_file.name
        if completed.returncode != 0 or not built.is_file():
            lines = [ln.strip() for ln in (completed.stderr + completed.stdout).splitlines()]
            errors = ([ln for ln in lines if ln.startswith("Error")]
                      or [ln for ln in lines if ln])
            raise InputError(f"netconvert failed: {errors[0] if errors else 'no output'}",
                             source=osm)
        # netconvert dates its output; without the date, the same map gives the same bytes
        data = re.sub(rb"<!-- generated on \S+ by ", b"<!-- generated by ",
                      built.read_bytes(), count=1)
        built.write_bytes(data)
        built.replace(net_file)


def _finish(net_file: Path, out_dir: Path, name: str, spacing_m: float, seed: int,
            phases: dict[str, float]) -> ImportResult:
    from cosim.prepare import prepare
    from cosim.scenario import load_scenario
    from cosim.world.network import load_network
    from cosim.world.poles import gis_network
    from poles_gis.errors import PoleInputError
    from poles_gis.formats import write_geojson
    from poles_gis.layout import generate_layout

    with _timed(phases, "network"):
        network = load_network(net_file)
    with _timed(phases, "poles"):
        net = gis_network(network)
        try:
            poles = generate_layout(net, spacing_m=spacing_m, seed=seed)
        except PoleInputError as exc:
            raise InputError(exc.message, source=exc.source or net_file,
                             field=exc.field) from None
        poles_file = out_dir / "poles.geojson"
        write_geojson(poles_file, poles, net)
    with _timed(phases, "scenario"):
        drawn = _starter_route(network, poles, seed)
        route = (drawn.from_edge, drawn.to_edge)
        scenario = out_dir / f"{name}.yaml"
        carried = {mode: any(e.allows(vclass) for e in network.net.getEdges(withInternal=False))
                   for mode, vclass in DEMAND_CLASSES.items()}
        demand = {mode: rate if carried[mode] else 0 for mode, rate in STARTER_DEMAND.items()}
        _write_scenario(scenario, name, route, seed,
                        starter_duration_s(drawn.planned.message.length_m), demand)
        starter = load_scenario(scenario)  # what a user runs first must work
        prepare(starter, scenario)
    all_edges = network.net.getEdges(withInternal=True)
    lanes_km = sum(lane.getLength() for e in all_edges if e.getFunction() == ""
                   for lane in e.getLanes()) / 1000.0
    return ImportResult(
        network=net_file, poles=poles_file, scenario=scenario,
        edges=sum(e.getFunction() == "" for e in all_edges), lanes_km=lanes_km,
        crossings=sum(e.getFunction() == "crossing" for e in all_edges),
        traffic_lights=len(network.net.getTrafficLights()), pole_count=len(poles),
        route=route, no_traffic=tuple(m for m, ok in carried.items() if not ok),
        phases_s=phases)


STARTER_LENGTHS_M = ((600.0, 1500.0), (200.0, 5000.0))
"""Lengths of the starter route's path looked for, in this order [m]."""
STARTER_CRUISE_MPS = 4.0
STARTER_CANDIDATES = 20
"""Drivable routes drawn, of which the starter takes the one best covered by poles."""


def _starter_route(network: RoadNetwork, poles: Sequence[Pole], seed: int) -> DrawnRoute:
    """A route the starter cybercar can drive, 600-1500 m long if the map has one (else
    200-5000 m): of `STARTER_CANDIDATES` such routes drawn with the import's seed, the one
    with the shortest stretches without a pole in the scanner's view (12 m, 180 degrees),
    since the cybercar localises on the poles."""
    from cosim.scenario import CybercarSpec
    from cosim.world.central import PATH_SPACING_M
    from cosim.world.routes import cybercar_edges, draw_routes
    from poles_gis.coverage import visible_from

    def blindness_m(route: DrawnRoute) -> float:
        """The longest stretch without a pole in view, where the stretch before the first
        pole counts three times: until then the heading is known to 1 deg only, and the
        integrity monitor stops the cybercar after about 20 m."""
        m = route.planned.message
        seen = (visible_from(np.column_stack([m.x_m, m.y_m]), m.heading_rad, poles)
                if poles else np.zeros(len(m.x_m), dtype=bool))
        blind = np.diff(np.concatenate([[0], (~seen).astype(np.int8), [0]]))
        runs = np.flatnonzero(blind == -1) - np.flatnonzero(blind == 1)
        first = int(np.argmax(seen)) if seen.any() else len(seen)
        return float(max(runs.max(initial=0), 3 * first)) * PATH_SPACING_M

    edges = cybercar_edges(network)
    if not edges:
        raise InputError("no street of this map allows cybercars (nor cars)",
                         source=network.path)
    template = CybercarSpec.model_validate({"id": "cc0", "route": {"edges": [edges[0]]},
                                            "cruise_speed_mps": STARTER_CRUISE_MPS})
    for low, high in STARTER_LENGTHS_M:
        draw = draw_routes(network, template, np.random.default_rng(seed),
                           count=STARTER_CANDIDATES, min_m=low, max_m=high, max_tries=400)
        if draw.routes:
            return min(draw.routes, key=blindness_m)
    raise InputError("no two streets of this map are joined by a route a cybercar can drive",
                     source=network.path)


def starter_duration_s(path_length_m: float) -> float:
    """Time the starter scenario gives its cybercar: departure at 10 s, then its path at
    half the cruise speed (traffic, bends, crossings), in whole minutes [s]."""
    return 60.0 * math.ceil((10.0 + path_length_m / (0.5 * STARTER_CRUISE_MPS)) / 60.0)


def _write_scenario(path: Path, name: str, route: tuple[str, str], seed: int,
                    duration_s: float, rates: dict[str, int]) -> None:
    demand = "\n".join(f"  {k}: {v}" for k, v in rates.items())
    path.write_text(f"""\
# A starter scenario for {name}, written by `cosim network import-osm`: one cybercar
# across the network among some traffic. Run it with: cosim run {path.name}
name: {name}
network: {name}.net.xml
poles: poles.geojson
duration_s: {duration_s:g}
seed: {seed}
demand:
{demand}
cybercars:
  - id: cc0
    route: {{from_edge: "{route[0]}", to_edge: "{route[1]}"}}
    depart_s: 10
    cruise_speed_mps: {STARTER_CRUISE_MPS:g}
    localisation: {{mode: ekf}}
    anticollision: {{enabled: true}}
""", encoding="utf-8")


def add_parser(sub: Any) -> None:
    """Register `cosim network import-osm` and `cosim network info`."""
    from cosim import argtypes, network_info

    network = sub.add_parser("network", help="road networks: import one from OpenStreetMap, "
                                             "see what one holds")
    commands = network.add_subparsers(dest="network_command", required=True,
                                      parser_class=type(network))
    osm = commands.add_parser(
        "import-osm", help="a pedestrian-ready network, its poles and a starter scenario")
    osm.add_argument("osm", type=Path, help="OpenStreetMap file (.osm, or gzipped .osm.gz)")
    osm.add_argument("--out", type=Path, required=True, metavar="DIR",
                     help="directory to write (its name names the network), e.g. networks/NAME")
    osm.add_argument("--spacing", type=argtypes.positive, default=50.0, metavar="M",
                     help="distance between poles along a kerb [m] (default 50)")
    osm.add_argument("--seed", type=argtypes.seed, default=1,
                     help="seed of the starter scenario (default 1)")
    osm.set_defaults(handler=_cmd_import_osm)
    network_info.add_parser(commands)


def _cmd_import_osm(args: argparse.Namespace, console: Console) -> int:
    result = import_osm(args.osm, args.out, spacing_m=args.spacing, seed=args.seed)
    console.print(
        f"{result.network}: {result.edges} edges, {result.lanes_km:.1f} km of lanes, "
        f"{result.crossings} crossings, {result.traffic_lights} traffic lights\n"
        f"{result.poles}: {result.pole_count} poles\n"
        f"{result.scenario}: a starter scenario, one cybercar from {result.route[0]} to "
        f"{result.route[1]} (cosim run {result.scenario})\n"
        + "".join(f"note: no edge of the network carries {m.removesuffix('_per_hour')}: "
                  f"{m} is 0 in the starter scenario\n" for m in result.no_traffic)
        + "wall time: " + ", ".join(f"{phase} {seconds:.1f} s"
                                  for phase, seconds in result.phases_s.items()))
    return 0
