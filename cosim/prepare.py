"""Everything a run needs, checked once: `prepare(scenario)` runs every semantic check of a
scenario against its network and files, and returns one frozen record that the run, the
`validate` command, the sweep's up-front check, the OSM import, the pole tools, the test
track and the SUMO-alone baseline all start from. A check that passes here does not fail
later in the run.

The checks, in order: the network is a SUMO network; the scenario's own route files are SUMO
route files; the pole layout reads and belongs to the network; every cybercar's route is
drivable and its path planned; every event fits its cybercar's path and every fault zone
lies on a path it concerns.
"""

from __future__ import annotations

import itertools
import math
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cosim.clock import Clock
from cosim.compile import body_config, onboard_config
from cosim.errors import InputError, RunError
from cosim.events import Actor
from cosim.input_errors import with_line
from cosim.onboard.cybercar import OnboardConfig
from cosim.onboard.laws import LawConfigError, check_law
from cosim.paths import private_directory, sumo_safe_path
from cosim.scenario import Scenario
from cosim.world.actors import actors_of
from cosim.world.central import PlannedPath, plan_path
from cosim.world.demand import sumo_environment
from cosim.world.faults import SensorFaults, poles_in_the_world, sensor_faults
from cosim.world.network import CYBERCAR_VCLASS, RoadNetwork, load_network
from cosim.world.poles import load_layout
from cosim.world.sensors.ladar import TruePoles
from cosim.world.sumo_tools import SumoError, run_tool, sumo_binary, write_cybercar_vtype
from cosim.world.vehicle import BodyConfig
from poles_gis.database import PoleDatabase
from poles_gis.pole import Pole

DEPART_MARGIN_M = 0.5
"""Room between two cybercars that depart side by side or nose to tail at once [m]."""


@dataclass(frozen=True)
class PreparedCybercar:
    """One cybercar, ready to depart.

    Attributes:
        planned: the path central management sends it, with its SUMO bookkeeping.
        body: its true vehicle and sensors (with their faults).
        onboard: what its onboard software is configured with.
        faults: what its sensors suffer.
    """

    planned: PlannedPath
    body: BodyConfig
    onboard: OnboardConfig
    faults: SensorFaults


@dataclass(frozen=True)
class PreparedRun:
    """A scenario checked against its network and files, with everything built from it.

    Attributes:
        scenario: the scenario.
        source: the file it was read from (for error messages), if any.
        clock: the base clock and SUMO's step.
        network: the road network.
        layout: the pole layout as the cybercars' database has it.
        database: that database (None without a layout).
        world_poles: the reflectors as they stand in the world (after the map faults).
        cybercars: per cybercar of the scenario, in its order.
        actors: the scripted actors of its events, before their triggers: a run works on
            copies of them.
    """

    scenario: Scenario
    source: Path | None
    clock: Clock
    network: RoadNetwork
    layout: tuple[Pole, ...]
    database: PoleDatabase | None
    world_poles: TruePoles
    cybercars: tuple[PreparedCybercar, ...]
    actors: tuple[Actor, ...]


def prepare(scenario: Scenario, source: Path | None = None) -> PreparedRun:
    """Check `scenario` against its network and files, and build what a run starts from.

    Raises:
        InputError: the first check that fails, naming the file, the field and what was
            expected.
    """
    try:
        return _prepare(scenario, source)
    except InputError as exc:
        raise with_line(exc) from None


def _prepare(scenario: Scenario, source: Path | None) -> PreparedRun:
    clock = Clock.for_step(scenario.step_length_s)
    network = open_network(scenario, source)
    check_route_files(scenario, network, source)
    layout = (tuple(load_layout(scenario.poles, network, source=source))
              if scenario.poles is not None else ())
    check_poles_used(scenario, layout, source)
    planned = plan_cybercars(scenario, network, source)
    check_departures(scenario, planned, source)
    actors = tuple(check_events(scenario, planned, source))
    world_poles = poles_in_the_world(true_poles(list(layout)), scenario.faults, scenario.seed,
                                     tuple(p.message for p in planned))
    database = PoleDatabase.from_poles(list(layout)) if layout else None
    diameter = (float(np.median(database.diameter_m))
                if database is not None and len(database) else 0.05)
    cars = []
    for i, (spec, plan) in enumerate(zip(scenario.cybercars, planned, strict=True)):
        faults = sensor_faults(scenario.faults, spec.id, scenario.seed)
        try:
            onboard = onboard_config(spec, clock, diameter)
            if onboard.planner.anticollision is not None:
                check_law(onboard.planner.anticollision)
        except LawConfigError as exc:
            raise InputError(str(exc), source=source,
                             field=f"cybercars[{i}].anticollision.{exc.field}") from None
        cars.append(PreparedCybercar(plan, body_config(spec, faults), onboard, faults))
    return PreparedRun(scenario, source, clock, network, layout, database, world_poles,
                       tuple(cars), actors)


def plan_cybercars(scenario: Scenario, network: RoadNetwork, source: Path | None
                   ) -> list[PlannedPath]:
    """Plan every cybercar's path (this is also the semantic check of the routes).

    Raises:
        InputError: a route that does not fit the network.
    """
    return [plan_path(car, network, source=source, field=f"cybercars[{i}]")
            for i, car in enumerate(scenario.cybercars)]


def check_poles_used(scenario: Scenario, layout: Sequence[Pole], source: Path | None) -> None:
    """A cybercar that localises on poles (``ekf``) has poles to match.

    Raises:
        InputError: the scenario's pole layout is empty and a cybercar uses ``ekf``.
    """
    if layout or scenario.poles is None:
        return  # without ``poles:`` the scenario itself refuses ekf
    for i, car in enumerate(scenario.cybercars):
        if car.localisation.mode == "ekf":
            raise InputError(
                f"{car.id!r} localises with 'ekf', which matches poles, but the pole layout "
                f"{scenario.poles} has none (add poles, or use mode gps_odometry)",
                source=source, field=f"cybercars[{i}].localisation.mode")


def check_departures(scenario: Scenario, planned: Sequence[PlannedPath],
                     source: Path | None) -> None:
    """No two cybercars are put in the same place at the same time.

    Two cybercars that depart in the same SUMO step overlap from their first step when
    their start points are closer than half their lengths added up (plus a margin).

    Raises:
        InputError: naming the second of two such cybercars.
    """
    h = scenario.step_length_s
    starts: list[tuple[int, float, float]] = []
    for i, (car, plan) in enumerate(zip(scenario.cybercars, planned, strict=True)):
        step = math.ceil(car.depart_s / h - 1e-9)
        x, y = float(plan.message.x_m[0]), float(plan.message.y_m[0])
        heading = float(plan.message.heading_rad[0])
        for j, (other_step, ox, oy) in enumerate(starts):
            other = scenario.cybercars[j]
            # the other's start in this one's frame: along, and across, its heading
            along = abs((ox - x) * math.cos(heading) + (oy - y) * math.sin(heading))
            across = abs(-(ox - x) * math.sin(heading) + (oy - y) * math.cos(heading))
            long_room = (car.vehicle.length_m + other.vehicle.length_m) / 2.0
            side_room = (car.vehicle.width_m + other.vehicle.width_m) / 2.0
            if (other_step == step and along < long_room + DEPART_MARGIN_M
                    and across < side_room + DEPART_MARGIN_M):
                raise InputError(
                    f"{car.id!r} departs {math.hypot(x - ox, y - oy):.1f} m from "
                    f"{other.id!r}, at the same time ({car.depart_s:g} s): they would "
                    f"stand in each other (give one a later depart_s, or another start)",
                    source=source, field=f"cybercars[{i}].depart_s")
        starts.append((step, x, y))


def open_network(scenario: Scenario, source: Path | None) -> RoadNetwork:
    """The scenario's network.

    Raises:
        InputError: naming the scenario file and its `network` field, when the file is not
            a readable SUMO network.
    """
    try:
        return load_network(scenario.network)
    except InputError as exc:
        raise InputError(f"{scenario.network}: {exc.message}", source=source,
                         field="network") from None


def check_route_files(scenario: Scenario, network: RoadNetwork, source: Path | None) -> None:
    """Each of the scenario's own route files is a SUMO route file (well-formed XML whose
    root is `routes`), so that SUMO does not fail on it in the middle of starting.

    Raises:
        InputError: naming the scenario file and the `demand.route_files` item.
    """
    for i, path in enumerate(scenario.demand.route_files):
        field = f"demand.route_files[{i}]"
        root = None
        try:
            for event, element in ET.iterparse(path, events=("start", "end")):
                if root is None:
                    root = element
                elif event == "end":
                    element.clear()  # a whole demand file need not sit in memory
        except ET.ParseError as exc:
            raise InputError(f"{path}: not well-formed XML ({exc})", source=source,
                             field=field) from None
        except OSError as exc:
            raise InputError(f"{path}: cannot be read ({exc.strerror})", source=source,
                             field=field) from None
        if root is None or root.tag != "routes":
            tag = root.tag if root is not None else "nothing"
            raise InputError(f"{path}: not a SUMO route file (its root is <{tag}>, expected "
                             "<routes>)", source=source, field=field)
    if scenario.demand.route_files:
        check_sumo_loads_routes(scenario, source)
        check_route_connections(scenario, network, source)


def check_route_connections(scenario: Scenario, network: RoadNetwork,
                            source: Path | None) -> None:
    """Every vehicle's route written out in the scenario's route files follows the
    network's connections (SUMO finds a broken one only when the vehicle is due to depart,
    and the run then fails).

    Raises:
        InputError: the first pair of consecutive edges without a connection.
    """
    net = network.net
    for i, path in enumerate(scenario.demand.route_files):
        open_tags: list[str] = []
        for event, element in ET.iterparse(path, events=("start", "end")):
            if event == "start":
                open_tags.append(element.tag)
                continue
            open_tags.pop()
            # a vehicle's own route (a route defined apart may serve walks, whose
            # sidewalks join through walking areas, or nobody at all)
            in_vehicle = bool(open_tags) and open_tags[-1] in ("vehicle", "flow")
            edges = element.get("edges", "").split() if (
                element.tag == "route" and in_vehicle) else []
            for a, b in itertools.pairwise(edges):
                if not (net.hasEdge(a) and net.hasEdge(b)):
                    continue  # unknown edges: SUMO's own load refuses them
                if net.getEdge(b) not in net.getEdge(a).getOutgoing():
                    raise InputError(
                        f"{path}: a route goes from edge {a!r} to {b!r}, which are not "
                        "connected", source=source, field=f"demand.route_files[{i}]")
            if not open_tags or open_tags[-1] == "routes":
                element.clear()


def check_sumo_loads_routes(scenario: Scenario, source: Path | None) -> None:
    """SUMO itself loads the scenario's route files on its network, with the cybercars'
    type, as the run will (every route at once: ``--route-steps 0``), so that a vehicle of
    an unknown type or on an unknown edge is refused now and not in the middle of the run.

    Raises:
        InputError: SUMO's first error, naming the scenario's `demand.route_files`.
    """
    with private_directory("cosim-check-") as work:
        files = ",".join(str(sumo_safe_path(p, work, f"routes-{i}-{p.name}"))
                         for i, p in enumerate(scenario.demand.route_files))
        try:
            sumo = sumo_binary("sumo")
        except SumoError as exc:
            raise RunError(str(exc)) from None
        done = run_tool([
            sumo,
            "--net-file", str(sumo_safe_path(scenario.network, work, "net.xml")),
            "--route-files", files,
            "--additional-files", str(write_cybercar_vtype(work, CYBERCAR_VCLASS)),
            "--begin", "0", "--end", "0", "--route-steps", "0", "--no-step-log", "true",
            "--duration-log.disable", "true", "--xml-validation", "never",
        ], cwd=work, env=sumo_environment())
    errors = [line.removeprefix("Error: ").strip()
              for line in (done.stderr + done.stdout).splitlines()
              if line.startswith("Error: ")]
    if errors or done.returncode != 0:
        reason = errors[0] if errors else f"sumo ended with exit code {done.returncode}"
        raise InputError(f"SUMO refuses the route files: {reason}", source=source,
                         field="demand.route_files")


def check_events(scenario: Scenario, planned: list[PlannedPath],
                 source: Path | None) -> list[Actor]:
    """The actors of the scenario's events, placed on the planned paths (and the faults'
    zones checked against the paths, see `check_fault_zones`).

    Raises:
        InputError: an event that does not fit its cybercar's path, a fault zone off them.
    """
    check_fault_zones(scenario, planned, source)
    return actors_of(scenario.events,
                     {c.id: p.message for c, p in zip(scenario.cybercars, planned, strict=True)},
                     {c.id: c.vehicle.width_m for c in scenario.cybercars}, source=source)


def check_fault_zones(scenario: Scenario, planned: list[PlannedPath],
                      source: Path | None) -> None:
    """Each fault zone lies on the path of a cybercar it concerns: a zone that none drives
    through (a zone written for another network, say) would change nothing, silently.

    Raises:
        InputError: naming the fault's zone field.
    """
    paths = {car.id: p.message for car, p in zip(scenario.cybercars, planned, strict=True)}
    for i, fault in enumerate(scenario.faults):
        zone = getattr(fault, "zone", None)
        if zone is None:
            continue
        who = getattr(fault, "cybercar", None)
        concerned = [paths[who]] if who in paths else list(paths.values())
        near = min((float(np.hypot(m.x_m - zone.x_m, m.y_m - zone.y_m).min() - zone.radius_m)
                    for m in concerned), default=math.inf)
        if near > 0.0:
            whose = f"the path of cybercar {who!r}" if who in paths else "any cybercar's path"
            raise InputError(f"the zone at ({zone.x_m:g}, {zone.y_m:g}) of radius "
                             f"{zone.radius_m:g} m does not reach {whose} (its edge is "
                             f"{near:.0f} m from it)", source=source,
                             field=f"faults[{i}].zone")


def true_poles(poles: list[Pole]) -> TruePoles:
    """The poles as they stand in the world."""
    xy = np.array([(p.x, p.y) for p in poles], dtype=np.float64).reshape(-1, 2)
    radius = np.array([0.5 * p.diameter_m for p in poles], dtype=np.float64)
    return TruePoles(xy[:, 0].copy(), xy[:, 1].copy(), radius)
