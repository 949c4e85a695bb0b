"""`cosim poles ...`: generate reflective-pole layouts and check their coverage.

The work is done by `poles_gis`; this module reads the arguments, takes the edges or routes
of a scenario when asked to, and prints tables. Bad input from poles_gis (PoleInputError)
becomes an `InputError`, reported in one line with exit code 2.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from rich.console import Console
from rich.table import Table

from cosim import argtypes
from cosim.errors import InputError
from cosim.paths import check_output_file
from poles_gis.errors import PoleInputError
from poles_gis.formats import read_poles, write_geojson, write_poi_file
from poles_gis.layout import generate_layout
from poles_gis.network import DEFAULT_VCLASS, Network, read_network
from poles_gis.pole import Pole

if TYPE_CHECKING:  # the command line imports this module: matplotlib only when it draws
    from matplotlib.axes import Axes

    from poles_gis.coverage import CoverageReport

_OPTIONS = {"vclass": "--vclass", "spacing_m": "--spacing", "offset_m": "--offset",
            "jitter_m": "--jitter", "range_m": "--range", "fov_deg": "--fov"}
"""poles_gis parameter names -> the command-line options that set them."""


@contextmanager
def _as_input_errors() -> Iterator[None]:
    """Turn poles_gis's bad-input errors into the command line's."""
    try:
        yield
    except PoleInputError as exc:
        field = _OPTIONS.get(exc.field or "", exc.field)
        raise InputError(exc.message, source=exc.source, field=field) from None


def add_parser(sub: Any) -> None:
    """Register `cosim poles generate` and `cosim poles coverage`."""
    poles = sub.add_parser("poles", help="reflective-pole layouts: generate, check coverage")
    commands = poles.add_subparsers(dest="poles_command", required=True,
                                    parser_class=type(poles))

    gen = commands.add_parser("generate", help="plant poles along the roads of a network")
    gen.add_argument("net", type=Path, help="SUMO network (.net.xml)")
    gen.add_argument("--out", type=Path, required=True, help="GeoJSON layout to write")
    gen.add_argument("--spacing", type=argtypes.between(0.5, 10_000.0, "m"), default=50.0,
                     metavar="M",
                     help="distance between poles along a kerb [m] (default 50)")
    gen.add_argument("--offset", type=argtypes.between(0.05, 50.0, "m"), default=1.0,
                     metavar="M",
                     help="distance beyond the outermost drivable lane [m] (default 1)")
    gen.add_argument("--sides", choices=("right", "left", "both"), default="right",
                     help="kerb(s) of each direction of travel (default right)")
    gen.add_argument("--vclass", default=DEFAULT_VCLASS,
                     help=f"vehicle class whose roads get poles (default {DEFAULT_VCLASS})")
    gen.add_argument("--edges-from", type=Path, metavar="SCENARIO",
                     help="only the edges of the cybercar routes of this scenario")
    gen.add_argument("--sumo-poi", type=Path, metavar="FILE",
                     help="also write a SUMO additional file of POIs (for sumo-gui)")
    gen.add_argument("--seed", type=argtypes.seed, default=0, help="seed of the planting jitter")
    gen.add_argument("--jitter", type=argtypes.between(0.0, 10.0, "m"), default=0.0, metavar="M",
                     help="standard deviation of the planting error [m] (default 0)")
    gen.set_defaults(handler=_generate)

    cov = commands.add_parser("coverage", help="where the scanner sees at least one pole")
    cov.add_argument("net", type=Path, help="SUMO network (.net.xml)")
    cov.add_argument("poles", type=Path, help="pole layout (GeoJSON or CSV)")
    cov.add_argument("--range", type=argtypes.between(0.5, 200.0, "m"), default=12.0,
                     metavar="M", dest="range_m",
                     help="pole detection range [m] (default 12)")
    cov.add_argument("--fov", type=argtypes.between(1.0, 360.0, "deg"), default=180.0,
                     metavar="DEG",
                     help="scanner field of view [deg] (default 180)")
    cov.add_argument("--vclass", default=DEFAULT_VCLASS,
                     help=f"vehicle class whose lanes are analysed (default {DEFAULT_VCLASS})")
    cov.add_argument("--routes-from", type=Path, metavar="SCENARIO",
                     help="analyse the cybercar routes of this scenario instead of every lane")
    cov.add_argument("--plot", type=Path, metavar="FILE.png", help="draw the map to a PNG")
    cov.add_argument("--all", action="store_true", help="list every lane, not the 20 worst")
    cov.add_argument("--json", action="store_true", help="print the report as JSON")
    cov.set_defaults(handler=_coverage)


# ---------------------------------------------------------------------- scenario routes


@dataclass(frozen=True)
class _Route:
    """A cybercar's route: its edges, the lanes of its path and the path's poses."""

    cybercar: str
    edges: tuple[str, ...]
    lanes: tuple[str, ...]
    xy: np.ndarray
    heading: np.ndarray


def _scenario_routes(scenario_path: Path) -> list[_Route]:
    from cosim.prepare import open_network, plan_cybercars
    from cosim.scenario import load_scenario

    # the routes' paths only: the scenario's own layout is what these commands make or check
    scenario = load_scenario(scenario_path)
    planned = plan_cybercars(scenario, open_network(scenario, scenario_path), scenario_path)
    if not planned:
        raise InputError("the scenario has no cybercars, so no routes", source=scenario_path,
                         field="cybercars")
    return [
        _Route(car.id, p.route_edges, tuple(ln for ln in p.lane_ids if not ln.startswith(":")),
               np.column_stack([p.message.x_m, p.message.y_m]), p.message.heading_rad)
        for car, p in zip(scenario.cybercars, planned, strict=True)
    ]


# ---------------------------------------------------------------------- generate


def _generate(args: argparse.Namespace, console: Console) -> int:
    from poles_gis.coverage import coverage

    with _as_input_errors():
        net = read_network(args.net)
        edges = None
        if args.edges_from is not None:
            edges = sorted({e for r in _scenario_routes(args.edges_from) for e in r.edges})
        poles = generate_layout(net, spacing_m=args.spacing, offset_m=args.offset,
                                sides=args.sides, vclass=args.vclass, edges=edges,
                                seed=args.seed, jitter_m=args.jitter)
        geographic = write_geojson(check_output_file(args.out, "--out"), poles, net)
        if args.sumo_poi is not None:
            write_poi_file(check_output_file(args.sumo_poi, "--sumo-poi"), poles)
        report = coverage(net, poles, vclass=args.vclass,
                          lanes=_lanes_of(net, edges, args.vclass) if edges else None)
    console.print(f"{len(poles)} poles every {args.spacing:g} m, {args.offset:g} m beyond the "
                  f"carriageway ({args.sides} side), written to {args.out}"
                  + (f" and {args.sumo_poi}" if args.sumo_poi else ""))
    if not geographic:
        console.print(f"note: {args.net.name} has no geographic projection: {args.out.name} "
                      "holds net coordinates, not WGS84")
    console.print(f"coverage at 12 m, 180 deg: {100 * report.covered_fraction:.1f} % of "
                  f"{report.total_length_m / 1000:.2f} km of lanes, longest gap "
                  f"{report.longest_gap_m:.0f} m")
    return 0


def _lanes_of(net: Network, edges: Sequence[str], vclass: str) -> list[str]:
    return [lane.getID() for e in edges for lane in net.edge(e).getLanes()
            if lane.allows(vclass) and lane.getPermissions() != {"pedestrian"}]


# ---------------------------------------------------------------------- coverage


def _route_rows(routes: Sequence[_Route], poles: Sequence[Pole], range_m: float,
                fov_deg: float) -> list[dict[str, Any]]:
    """Coverage along each route's path (spacing 0.5 m), gaps measured across lanes."""
    from poles_gis.coverage import visible_from

    rows = []
    for route in routes:
        seen = visible_from(route.xy, route.heading, poles, range_m=range_m, fov_deg=fov_deg)
        step = float(np.mean(np.hypot(*np.diff(route.xy, axis=0).T))) if len(seen) > 1 else 0.0
        blind = np.concatenate([[0], (~seen).astype(np.int8), [0]])
        edges = np.flatnonzero(np.diff(blind))
        longest = int((edges[1::2] - edges[::2]).max(initial=0))
        rows.append({"cybercar": route.cybercar, "length_m": step * (len(seen) - 1),
                     "covered_fraction": float(seen.mean()), "longest_gap_m": longest * step})
    return rows


def _report_json(report: CoverageReport, routes: list[dict[str, Any]] | None
                 ) -> dict[str, Any]:
    return {
        "range_m": report.range_m, "fov_deg": report.fov_deg,
        "total_length_m": report.total_length_m, "covered_length_m": report.covered_length_m,
        "covered_fraction": report.covered_fraction, "longest_gap_m": report.longest_gap_m,
        "lanes": [{"lane": lane.lane_id, "length_m": lane.length_m,
                   "covered_fraction": lane.covered_fraction,
                   "longest_gap_m": lane.longest_gap_m} for lane in report.lanes],
        **({"routes": routes} if routes is not None else {}),
    }


def _streets(net_file: Path) -> Callable[[Axes], object]:
    """Draws the network's lanes as filled polygons (the maps' renderer)."""
    from cosim.results.network_map import draw_network
    from cosim.world.network import load_network

    network = load_network(net_file)
    return lambda axes: draw_network(axes, network, legend=False)


def _coverage(args: argparse.Namespace, console: Console) -> int:
    from poles_gis.coverage import coverage, plot_coverage

    with _as_input_errors():
        net = read_network(args.net)
        poles = read_poles(args.poles, net)
        routes = _scenario_routes(args.routes_from) if args.routes_from else None
        lanes = sorted({ln for r in routes for ln in r.lanes}) if routes else None
        report = coverage(net, poles, range_m=args.range_m, fov_deg=args.fov,
                          vclass=args.vclass, lanes=lanes)
        route_rows = (_route_rows(routes, poles, args.range_m, args.fov)
                      if routes is not None else None)
        if args.plot is not None:
            plot_coverage(net, poles, report, check_output_file(args.plot, "--plot"),
                          streets=_streets(args.net))
    if args.json:
        console.print_json(json.dumps(_report_json(report, route_rows)))
        return 0
    _print_tables(console, report, route_rows, args)
    return 0


def _print_tables(console: Console, report: CoverageReport,
                  routes: list[dict[str, Any]] | None, args: argparse.Namespace) -> None:
    lanes = sorted(report.lanes, key=lambda lane: (lane.covered_fraction, lane.lane_id))
    shown = lanes if args.all else lanes[:20]
    table = Table(title=("every lane" if args.all or len(lanes) <= 20
                         else f"the {len(shown)} least covered of {len(lanes)} lanes"),
                  show_edge=False, header_style="bold")
    for column in ("lane", "length m", "covered %", "longest gap m"):
        table.add_column(column, justify="left" if column == "lane" else "right")
    for lane in shown:
        table.add_row(lane.lane_id, f"{lane.length_m:.1f}", f"{100 * lane.covered_fraction:.1f}",
                      f"{lane.longest_gap_m:.1f}")
    console.print(table)
    if routes is not None:
        by_route = Table(title="routes", show_edge=False, header_style="bold")
        for column in ("cybercar", "length m", "covered %", "longest gap m"):
            by_route.add_column(column, justify="left" if column == "cybercar" else "right")
        for row in routes:
            by_route.add_row(row["cybercar"], f"{row['length_m']:.1f}",
                             f"{100 * row['covered_fraction']:.1f}",
                             f"{row['longest_gap_m']:.1f}")
        console.print(by_route)
    console.print(f"total: {100 * report.covered_fraction:.1f} % of "
                  f"{report.total_length_m / 1000:.2f} km of lanes covered at "
                  f"{report.range_m:g} m and {report.fov_deg:g} deg; longest gap "
                  f"{report.longest_gap_m:.1f} m"
                  + (f"; map in {args.plot}" if args.plot else ""))
