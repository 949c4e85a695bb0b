"""The SUMO bridge: the module that talks to SUMO (through libsumo, in process; through
traci when the run is shown in sumo-gui, where `live_view.py` draws with the same API).

Frames. cosim works at the middle of the rear axle M, heading psi in radians
counter-clockwise from east. SUMO places a vehicle by the centre of its *front bumper* and
gives its angle in degrees clockwise from north. The bridge converts every pose it writes or
reads with `cosim.world.frames`, and nothing else talks to SUMO.

One step of the co-simulation, as the simulation loop drives the bridge:

1. after `step()` SUMO is at time t: `neighbours()` returns the persons and vehicles around
   each cybercar from context subscriptions (one call per cybercar);
2. the cybercars run their base ticks from t to t + step;
3. `place()` writes each cybercar's pose and speed at t + step (moveToXY + setSpeed), and
   `keep_route()` keeps its SUMO route equal to its remaining path;
4. `step()` advances SUMO to t + step. SUMO applies moveToXY after its own vehicles have
   moved, so at t + step the cybercars stand exactly where they were put, and SUMO's
   traffic has reacted to where they stood at t (one step of reaction delay, as for any
   SUMO driver).
"""

from __future__ import annotations

import contextlib
import io
import itertools
import math
import os
import sys
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

import libsumo
import numpy as np
from libsumo import constants as tc

from cosim.paths import private_directory, sumo_safe_path
from cosim.world.frames import (
    compass_deg,
    footprint_centre,
    front_bumper,
    front_of_footprint,
    heading_rad,
    rear_axle,
)
from cosim.world.network import CYBERCAR_VCLASS
from cosim.world.physics import VehicleParams
from cosim.world.road_users import RoadUsers
from cosim.world.sumo_tools import (
    CYBERCAR_TYPE,
    SumoError,
    sumo_binary,
    write_cybercar_vtype,
)

_SPEED_MODE_NO_CHECKS = 32
"""setSpeedMode bitset: all of SUMO's safety checks off for an externally driven vehicle."""
_LANE_CHANGE_MODE_OFF = 0
_KEEP_ROUTE_EXACT = 2
"""moveToXY keepRoute: exact position (lateral offset included), any lane of the network."""
_MATCH_NEAR_M = 5.0
"""moveToXY looks for lanes this close first: a driven vehicle is on or next to its lane,
and SUMO's default search radius (100 m) costs twice as much in a dense junction."""
CLEAR_OF_LANE_ENDS_M = 3.0
"""A person is moved (`SumoBridge.step_person_aside`) only this far from both ends of its
lane [m]: within 1.5 m of an end, libsumo 1.28 may crash in the next step."""
_PERSON_VARS = (tc.VAR_POSITION, tc.VAR_ANGLE, tc.VAR_SPEED, tc.VAR_TYPE)
_VEHICLE_VARS = (tc.VAR_POSITION, tc.VAR_ANGLE, tc.VAR_SPEED)
"""What is read of the vehicles around a cybercar at every step; their length, width and
class do not change and are read once per vehicle (`SumoBridge._fixed`)."""


def sumo_version() -> str:
    """Version of the SUMO library in use, e.g. ``SUMO 1.28.0``."""
    return str(libsumo.__version__) if hasattr(libsumo, "__version__") else "unknown"


@dataclass(frozen=True, slots=True)
class GuiLaunch:
    """Run in sumo-gui, through traci, instead of in process through libsumo."""

    delay_ms: float = 0.0
    """sumo-gui's delay between steps [ms] (0: as fast as it can draw)."""
    window: tuple[int, int] = (1280, 900)
    """Window size [px]."""


@contextlib.contextmanager
def _native_output_to(log_path: Path) -> Iterator[None]:
    """Send what SUMO's C++ code prints to the console into `log_path` instead.

    SUMO writes warnings to the process's standard streams; they would interleave with our
    progress bar. The file descriptors 1 and 2 are pointed at the log for the duration, and
    Python's own streams are re-opened on copies of the original descriptors.
    """
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    try:
        saved = [os.dup(1), os.dup(2)]
    except OSError:
        yield
        return
    old_streams = sys.stdout, sys.stderr
    log_fd = os.open(log_path, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644)
    py_streams: list[IO[str]] = []
    try:
        py_streams = [os.fdopen(os.dup(fd), "w", buffering=1, encoding="utf-8",
                                errors="replace") for fd in saved]
        os.dup2(log_fd, 1)
        os.dup2(log_fd, 2)
        sys.stdout, sys.stderr = py_streams[0], py_streams[1]
        yield
    finally:
        for stream in py_streams:
            with contextlib.suppress(Exception):
                stream.flush()
        sys.stdout, sys.stderr = old_streams
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, log_fd):
            os.close(fd)
        for stream in py_streams:
            with contextlib.suppress(Exception):
                stream.close()


class SumoBridge:
    """A running SUMO simulation, seen through the cybercars' needs."""

    def __init__(self, gui: GuiLaunch | None = None) -> None:
        self.gui = gui
        self.api: Any = libsumo
        """The TraCI API in use: libsumo (in process), or traci (sumo-gui, a process of its
        own, for the live view); both have the same functions."""
        if gui is not None:
            import traci

            self.api = traci
        self._running = False
        self._exit_stack = contextlib.ExitStack()
        self._routes: dict[str, tuple[str, ...]] = {}
        # Vehicles added since the last step: libsumo 1.28 crashes when their road is asked
        # for before they have been through one simulation step.
        self._fresh: set[str] = set()
        self._person_radius: dict[str, float] = {}
        self._own_speed: dict[str, float] = {}
        """The walking speed of each person slowed down now, its own (`limit_person`)."""
        self._params: dict[str, VehicleParams] = {}
        self._fixed: dict[str, tuple[float, float, str]] = {}
        """Length, width and class of each vehicle seen around a cybercar (`neighbours`)."""
        self._ours: set[str] = set()
        """Cybercars and scripted actors: road users whose collisions cosim measures."""
        self._colliding: set[frozenset[str]] = set()
        self.sumo_collisions = 0
        """Collisions among SUMO's own road users so far (see `step`)."""
        self._reach_of_type: dict[str, float] = {}
        self._subscribed: set[str] = set()
        """Cybercars whose surroundings are subscribed to."""
        self._types_seen: set[str] = set()
        self.largest_vehicle_m = 0.0
        """The farthest a vehicle's body reaches from its SUMO position (the front bumper's
        centre), among every vehicle SUMO has inserted so far: its length and half width
        combined [m] (see `step`)."""
        self.largest_person_m = 0.0
        """The largest radius of the pedestrian types SUMO has loaded so far [m] (see
        `step`: SUMO does not list every person it inserts, its types it does)."""

    # ------------------------------------------------------------------ lifecycle

    def start(self, net_file: Path, route_files: Sequence[Path], *, step_length_s: float,
              seed: int, log_file: Path, extra_args: Sequence[str] = ()) -> None:
        """Start SUMO on a network with background demand.

        SUMO splits file options on commas: a path it would split (a run directory named
        ``a,b``) is handed over as a link with a plain name in a private temporary
        directory (see `cosim.paths`). Only a true overlap counts as a collision in SUMO
        (``--collision.mingap-factor 0``), and a collision does not teleport anyone.

        Raises:
            SumoError: SUMO refused to start (its message on one line).
            RunError: the private temporary directory cannot be made.
        """
        try:
            self._start(net_file, route_files, step_length_s, seed, log_file, extra_args)
            self._running = True
        except BaseException:
            # SUMO may have started before this came (a signal is handled once libsumo's
            # start returns): close it, if it runs (an error if not, ignored)
            with contextlib.suppress(Exception):
                self.api.close()
            self._exit_stack.close()
            raise

    def _start(self, net_file: Path, route_files: Sequence[Path], step_length_s: float,
               seed: int, log_file: Path, extra_args: Sequence[str]) -> None:
        work = self._exit_stack.enter_context(private_directory("cosim-sumo-"))
        args = [
            "sumo", "--net-file", str(sumo_safe_path(net_file, work, f"net-{net_file.name}")),
            "--step-length", repr(step_length_s),
            "--seed", str(seed),
            "--collision.action", "warn",
            "--collision.check-junctions", "true",
            "--collision.mingap-factor", "0",
            "--no-step-log", "true",
            "--duration-log.disable", "true",
            "--log", str(sumo_safe_path(log_file, work, "sumo.log")),
            "--begin", "0",
        ]
        if route_files:
            args += ["--route-files", ",".join(
                str(sumo_safe_path(p, work, f"routes-{i}-{p.name}"))
                for i, p in enumerate(route_files))]
        vtype = write_cybercar_vtype(work, CYBERCAR_VCLASS)
        args += ["--additional-files", str(vtype), *extra_args]
        if self.gui is None:
            self._exit_stack.enter_context(_native_output_to(log_file))
        else:  # sumo-gui is a process of its own; it starts, and closes at the end
            width, height = self.gui.window
            args[0] = sumo_binary("sumo-gui")
            args += ["--start", "true", "--quit-on-end", "true", "--delay",
                     repr(self.gui.delay_ms), "--window-size", f"{width},{height}"]
        try:
            # traci prints "Could not connect ... Retrying" while sumo-gui opens its port
            with contextlib.redirect_stdout(io.StringIO()):
                self.api.start(args)
        except (self.api.TraCIException, getattr(self.api, "FatalTraCIError", OSError),
                OSError) as exc:
            raise SumoError(_one_line(exc)) from None

    def connection_lost(self, exc: BaseException) -> bool:
        """Whether `exc` says that sumo-gui went away (its window closed by the user)."""
        if self.gui is None:
            return False
        lost = (getattr(self.api, "FatalTraCIError", ConnectionError), ConnectionError)
        return isinstance(exc, lost)

    def close(self) -> None:
        """Stop SUMO (idempotent)."""
        if self._running:
            self._running = False
            with contextlib.suppress(self.api.TraCIException, ConnectionError,
                                     getattr(self.api, "FatalTraCIError", ConnectionError)):
                self.api.close()
        self._exit_stack.close()

    def __enter__(self) -> SumoBridge:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @property
    def time_s(self) -> float:
        """SUMO's current time [s]."""
        return float(self.api.simulation.getTime())

    def step(self) -> None:
        """Advance SUMO by one step.

        Raises:
            SumoError: SUMO failed during the step.
        """
        try:
            self.api.simulationStep()
        except self.api.TraCIException as exc:
            raise SumoError(_one_line(exc)) from None
        except getattr(self.api, "FatalTraCIError", ()) as exc:
            if self.gui is not None:
                raise  # sumo-gui went away: `connection_lost`
            raise SumoError(_one_line(exc)) from None  # libsumo's own fatal error
        self._fresh.clear()
        self._count_collisions()
        self._note_sizes()

    def _note_sizes(self) -> None:
        """Keep `largest_vehicle_m` and `largest_person_m` up to date: the vehicles SUMO
        inserted in the last step (their types' sizes, read once per type), and the
        pedestrian types loaded so far (SUMO does not list every person it inserts)."""
        api = self.api
        for vehicle_id in api.simulation.getDepartedIDList():
            params = self._params.get(vehicle_id)
            if params is not None:
                reach = math.hypot(params.length_m, 0.5 * params.width_m)
            else:
                type_id = api.vehicle.getTypeID(vehicle_id)
                reach = self._reach_of_type.get(type_id, -1.0)
                if reach < 0.0:
                    reach = self._reach_of_type[type_id] = math.hypot(
                        api.vehicletype.getLength(type_id),
                        0.5 * api.vehicletype.getWidth(type_id))
            self.largest_vehicle_m = max(self.largest_vehicle_m, reach)
        types = api.vehicletype.getIDCount()
        if types != len(self._types_seen):
            for type_id in api.vehicletype.getIDList():
                if type_id not in self._types_seen:
                    self._types_seen.add(type_id)
                    if api.vehicletype.getVehicleClass(type_id) == "pedestrian":
                        self.largest_person_m = max(self.largest_person_m,
                                                    self._radius_of_person_type(type_id))

    def _count_collisions(self) -> None:
        """Add the step's new collisions among SUMO's own road users to `sumo_collisions`.

        SUMO reports a collision again at every step while its two road users overlap
        (``--collision.action warn``): a pair counts once per uninterrupted stretch of
        steps. Collisions with a cybercar or a scripted actor are left out (cosim measures
        those on the true footprints).
        """
        now = {frozenset((c.collider, c.victim)) for c in self.api.simulation.getCollisions()
               if c.collider not in self._ours and c.victim not in self._ours}
        self.sumo_collisions += len(now - self._colliding)
        self._colliding = now

    def departed_ids(self) -> tuple[str, ...]:
        """Vehicles SUMO inserted in the last step."""
        return tuple(self.api.simulation.getDepartedIDList())

    def counts(self) -> tuple[int, int]:
        """Persons and vehicles currently in the simulation (cybercars included)."""
        return int(self.api.person.getIDCount()), int(self.api.vehicle.getIDCount())

    # ------------------------------------------------------------------ cybercars

    def insert(self, car_id: str, route: Sequence[str], x_m: float, y_m: float,
               heading: float, speed_mps: float, params: VehicleParams,
               person_radius_m: float, vehicle_radius_m: float | None = None) -> None:
        """Put a cybercar into SUMO at the pose of its M, now, and read the persons and the
        vehicles around it within these radii at every step (`subscribe`; the vehicles'
        radius is the persons' when None).

        Raises:
            SumoError: SUMO refused the vehicle.
        """
        route_id = f"{car_id}@route"
        try:
            self.api.route.add(route_id, list(route))
            self.api.vehicle.add(car_id, route_id, CYBERCAR_TYPE, depart="now",
                                departSpeed="0")
            self.api.vehicle.setLength(car_id, params.length_m)
            self.api.vehicle.setWidth(car_id, params.width_m)
            self.api.vehicle.setMaxSpeed(car_id, max(params.max_speed_mps, 0.1))
            self.api.vehicle.setSpeedMode(car_id, _SPEED_MODE_NO_CHECKS)
            self.api.vehicle.setLaneChangeMode(car_id, _LANE_CHANGE_MODE_OFF)
        except self.api.TraCIException as exc:
            raise SumoError(_one_line(exc)) from None
        self._routes[car_id] = tuple(route)
        self._fresh.add(car_id)
        self._ours.add(car_id)
        self._params[car_id] = params
        self.place(car_id, x_m, y_m, heading, speed_mps)
        self.subscribe(car_id, person_radius_m,
                       person_radius_m if vehicle_radius_m is None else vehicle_radius_m)

    def subscribe(self, car_id: str, person_radius_m: float, vehicle_radius_m: float) -> None:
        """Read, at every step from now on, the persons whose SUMO position lies within
        `person_radius_m` of the cybercar's, and the vehicles within `vehicle_radius_m`
        (`neighbours`); replaces the radii of an earlier call (SUMO would keep a
        subscription of another radius beside the new one)."""
        vehicle = self.api.vehicle
        if car_id in self._subscribed:  # (traci refuses to remove what is not there)
            for domain in (tc.CMD_GET_PERSON_VARIABLE, tc.CMD_GET_VEHICLE_VARIABLE):
                vehicle.unsubscribeContext(car_id, domain, 0.0)
        self._subscribed.add(car_id)
        self.api.vehicle.subscribeContext(car_id, tc.CMD_GET_PERSON_VARIABLE, person_radius_m,
                                         list(_PERSON_VARS))
        self.api.vehicle.subscribeContext(car_id, tc.CMD_GET_VEHICLE_VARIABLE,
                                         vehicle_radius_m, list(_VEHICLE_VARS))

    def place(self, car_id: str, x_m: float, y_m: float, heading: float, speed_mps: float,
              lane_hint: str = "") -> None:
        """Write a cybercar's true pose (at M) and speed into SUMO, for the coming step.

        Args:
            lane_hint: lane the path runs on here, to resolve overlapping junction lanes.
        """
        params = self._params[car_id]
        xf, yf = front_bumper(x_m, y_m, heading, params)
        edge, index = "", -1
        if lane_hint:
            edge, _, idx = lane_hint.rpartition("_")
            index = int(idx)
        try:
            _move_vehicle(self.api, car_id, edge, index, xf, yf, compass_deg(heading))
            self.api.vehicle.setSpeed(car_id, speed_mps)
        except self.api.TraCIException as exc:
            raise SumoError(_one_line(exc)) from None

    def keep_route(self, car_id: str, remaining: Sequence[str]) -> None:
        """Make the cybercar's SUMO route its remaining path edges, when it is on one.

        SUMO's traffic yields to a vehicle at a junction only if that vehicle's route goes
        through the junction, so the route must follow the path. SUMO accepts a new route
        only while the vehicle is on a normal edge that the new route starts with.
        """
        wanted = tuple(remaining)
        if not wanted or self._routes.get(car_id) == wanted or car_id in self._fresh:
            return
        if self.api.vehicle.getRoadID(car_id) != wanted[0]:
            return
        try:
            self.api.vehicle.setRoute(car_id, list(wanted))
        except self.api.TraCIException:
            return
        self._routes[car_id] = wanted

    def reported_pose(self, car_id: str) -> tuple[float, float, float, str]:
        """Where SUMO has the cybercar: (x of M, y of M, heading, lane id)."""
        xf, yf = self.api.vehicle.getPosition(car_id)
        heading = heading_rad(self.api.vehicle.getAngle(car_id))
        x, y = rear_axle(xf, yf, heading, self._params[car_id])
        return x, y, heading, str(self.api.vehicle.getLaneID(car_id))

    def route_of(self, car_id: str) -> tuple[str, ...]:
        """The cybercar's current SUMO route."""
        return tuple(self.api.vehicle.getRoute(car_id))

    def remove(self, car_id: str) -> None:
        """Take a cybercar out of SUMO (end of its path)."""
        if self._routes.pop(car_id, None) is None:
            return
        self._params.pop(car_id, None)
        self._subscribed.discard(car_id)
        with contextlib.suppress(self.api.TraCIException):
            self.api.vehicle.unsubscribeContext(car_id, tc.CMD_GET_PERSON_VARIABLE, 0.0)
            self.api.vehicle.unsubscribeContext(car_id, tc.CMD_GET_VEHICLE_VARIABLE, 0.0)
            self.api.vehicle.remove(car_id, tc.REMOVE_ARRIVED)

    # ------------------------------------------------------------------ SUMO's own vehicles

    def add_vehicle(self, vehicle_id: str, route: Sequence[str], *, type_id: str | None = None,
                    vclass: str = "passenger", depart_pos_m: float = 0.0,
                    depart_speed_mps: float = 0.0) -> None:
        """Add a vehicle that SUMO drives itself (scripted traffic), departing now.

        Raises:
            SumoError: SUMO refused the vehicle.
        """
        try:
            if type_id is None:
                type_id = f"cosim_{vclass}"
                if type_id not in self.api.vehicletype.getIDList():
                    self.api.vehicletype.copy("DEFAULT_VEHTYPE", type_id)
                    self.api.vehicletype.setVehicleClass(type_id, vclass)
            route_id = f"{vehicle_id}@route"
            self.api.route.add(route_id, list(route))
            self.api.vehicle.add(vehicle_id, route_id, type_id, depart="now",
                                departPos=repr(depart_pos_m), departSpeed=repr(depart_speed_mps))
        except self.api.TraCIException as exc:
            raise SumoError(_one_line(exc)) from None

    def add_person(self, person_id: str, edge: str, x_m: float, y_m: float,
                   heading: float, diameter_m: float) -> None:
        """Add a person that the co-simulation moves itself (see `move_person`).

        Raises:
            SumoError: SUMO refused the person.
        """
        type_id = f"cosim_person_{diameter_m:.2f}"
        try:
            if type_id not in self.api.vehicletype.getIDList():
                self.api.vehicletype.copy("DEFAULT_PEDTYPE", type_id)
                self.api.vehicletype.setWidth(type_id, diameter_m)
                self.api.vehicletype.setLength(type_id, diameter_m)
            self.api.person.add(person_id, edge, 0.0, typeID=type_id)
            self.api.person.appendWaitingStage(person_id, 1e7)
        except self.api.TraCIException as exc:
            raise SumoError(_one_line(exc)) from None
        self._person_radius[type_id] = 0.5 * diameter_m
        self._ours.add(person_id)
        self.move_person(person_id, x_m, y_m, heading)

    def move_person(self, person_id: str, x_m: float, y_m: float, heading: float) -> None:
        """Put a scripted person at (x, y), facing `heading`, for the coming step."""
        try:
            self.api.person.moveToXY(person_id, "", x_m, y_m, compass_deg(heading),
                                    keepRoute=_KEEP_ROUTE_EXACT)
        except self.api.TraCIException as exc:
            raise SumoError(_one_line(exc)) from None

    # ------------------------------------------------------------------ reacting persons

    def limit_person(self, person_id: str, speed_mps: float) -> None:
        """Let a person SUMO walks walk at most `speed_mps` from the coming step (0: it
        waits where it is; its own speed if that is lower), until `release_person`.
        Scripted persons and persons SUMO no longer has are left alone.

        ``person.setSpeed`` is the one call that holds or slows a walking person anywhere,
        walking areas and crossings included, without crashing libsumo 1.28
        (``benchmarks/person_moves.py``).
        """
        if person_id in self._ours:
            return
        with contextlib.suppress(self.api.TraCIException):
            # setSpeed sets the speed it walks at, not a bound: a limit above its own
            # (its type's speed times its speed factor, read before it is first limited:
            # getMaxSpeed then answers the limit) leaves it its own
            own = self._own_speed.get(person_id)
            if own is None:
                own = self._own_speed[person_id] = float(
                    self.api.person.getMaxSpeed(person_id))
            self.api.person.setSpeed(person_id, speed_mps if speed_mps < own else -1.0)

    def release_person(self, person_id: str) -> None:
        """Give a person back its own walking speed (after `limit_person`)."""
        if person_id in self._ours:
            return
        self._own_speed.pop(person_id, None)
        with contextlib.suppress(self.api.TraCIException):
            self.api.person.setSpeed(person_id, -1.0)

    def step_person_aside(self, person_id: str, x_m: float, y_m: float,
                          heading: float) -> bool:
        """Move a walking person to (x, y) for the coming step, facing `heading`, if that is
        safe; whether it was moved.

        libsumo 1.28 survives ``person.moveToXY`` only on an ordinary lane, at least
        `CLEAR_OF_LANE_ENDS_M` from both its ends, for a person walking it the way SUMO
        guesses when it maps a position onto the walk (it takes "forwards" when the lane
        ends at a junction of the walk's next edge). On walking areas, crossings, near a
        dead end or walking the other way, moving a person segfaults SUMO or corrupts its
        walk (``benchmarks/person_moves.py``): there the person is not moved.
        """
        if person_id in self._ours:
            return False
        api = self.api
        try:
            lane = str(api.person.getLaneID(person_id))
            if not lane or lane.startswith(":"):
                return False
            pos = float(api.person.getLanePosition(person_id))
            if min(pos, float(api.lane.getLength(lane)) - pos) < CLEAR_OF_LANE_ENDS_M:
                return False
            if not self._walks_as_sumo_guesses(person_id, lane, pos):
                return False
            api.person.moveToXY(person_id, "", x_m, y_m, compass_deg(heading), 1,
                                _MATCH_NEAR_M)
        except api.TraCIException:
            return False
        return True

    def remove_person(self, person_id: str) -> bool:
        """Take a person SUMO walks out of the simulation (not a scripted one); whether it
        was."""
        if person_id in self._ours:
            return False
        self._own_speed.pop(person_id, None)
        try:
            self.api.person.remove(person_id)
        except self.api.TraCIException:
            return False
        return True

    def _walks_as_sumo_guesses(self, person_id: str, lane: str, pos_m: float) -> bool:
        """Whether a person on an ordinary lane walks it the way SUMO would map it back."""
        api = self.api
        edge = str(api.person.getRoadID(person_id))
        edges = list(api.person.getEdges(person_id))
        if edge not in edges:
            return False
        i = edges.index(edge)
        if i + 1 == len(edges):
            return True
        after = edges[i + 1]
        forwards_guess = api.edge.getToJunction(edge) in (api.edge.getFromJunction(after),
                                                          api.edge.getToJunction(after))
        turn = (float(api.person.getAngle(person_id))
                - _lane_compass_deg(api, lane, pos_m))
        walks_forwards = abs((turn + 180.0) % 360.0 - 180.0) < 90.0
        return bool(forwards_guess == walks_forwards)

    def add_scripted_vehicle(self, vehicle_id: str, edge: str, x_m: float, y_m: float,
                             heading: float, length_m: float, width_m: float) -> None:
        """Add a vehicle that the co-simulation moves itself (see `move_vehicle`).

        Raises:
            SumoError: SUMO refused the vehicle.
        """
        try:
            type_id = f"cosim_car_{length_m:.2f}x{width_m:.2f}"
            if type_id not in self.api.vehicletype.getIDList():
                self.api.vehicletype.copy("DEFAULT_VEHTYPE", type_id)
                self.api.vehicletype.setLength(type_id, length_m)
                self.api.vehicletype.setWidth(type_id, width_m)
            route_id = f"{vehicle_id}@route"
            self.api.route.add(route_id, [edge])
            self.api.vehicle.add(vehicle_id, route_id, type_id, depart="now", departSpeed="0")
            self.api.vehicle.setSpeedMode(vehicle_id, _SPEED_MODE_NO_CHECKS)
            self.api.vehicle.setLaneChangeMode(vehicle_id, _LANE_CHANGE_MODE_OFF)
        except self.api.TraCIException as exc:
            raise SumoError(_one_line(exc)) from None
        self._fresh.add(vehicle_id)
        self._ours.add(vehicle_id)
        self.move_vehicle(vehicle_id, x_m, y_m, heading, 0.0, length_m)

    def hold_vehicle(self, vehicle_id: str) -> bool:
        """Keep a standing scripted vehicle where it is with an open-ended stop.

        A vehicle that SUMO sees waiting on a lane for `--time-to-teleport` (300 s) is
        teleported away and removed, even one moved by moveToXY; one at a stop is not. Call
        after the vehicle has been through a step. Returns False if SUMO refused the stop
        (the vehicle is then still moved every step).
        """
        if vehicle_id in self._fresh:
            return False
        try:
            lane = str(self.api.vehicle.getLaneID(vehicle_id))
            edge, _, index = lane.rpartition("_")
            if not edge or edge.startswith(":"):
                return False
            self.api.vehicle.setStop(vehicle_id, edge, self.api.vehicle.getLanePosition(
                vehicle_id), int(index), duration=1e7)
        except (self.api.TraCIException, ValueError):
            return False
        return True

    def move_vehicle(self, vehicle_id: str, cx_m: float, cy_m: float, heading: float,
                     speed_mps: float, length_m: float) -> None:
        """Put a scripted vehicle with its footprint centre at (cx, cy), for the coming step."""
        xf, yf = front_of_footprint(cx_m, cy_m, heading, length_m)
        try:
            _move_vehicle(self.api, vehicle_id, "", -1, xf, yf, compass_deg(heading))
            self.api.vehicle.setSpeed(vehicle_id, speed_mps)
        except self.api.TraCIException as exc:
            raise SumoError(_one_line(exc)) from None

    def vehicle_footprint(self, vehicle_id: str) -> tuple[float, float, float, float, float]:
        """A SUMO vehicle's (centre x, centre y, heading, speed, length) now."""
        xf, yf = self.api.vehicle.getPosition(vehicle_id)
        h = heading_rad(self.api.vehicle.getAngle(vehicle_id))
        length = float(self.api.vehicle.getLength(vehicle_id))
        return (*footprint_centre(xf, yf, h, length), h,
                float(self.api.vehicle.getSpeed(vehicle_id)), length)

    def vehicle_ids(self) -> tuple[str, ...]:
        """Ids of every vehicle in SUMO now (cybercars included)."""
        return tuple(self.api.vehicle.getIDList())

    # ------------------------------------------------------------------ surroundings

    def neighbours(self, car_id: str) -> RoadUsers:
        """Persons and vehicles within the radii of a cybercar's subscription (itself
        excluded; see `subscribe`)."""
        results: dict[str, dict[int, Any]] = self.api.vehicle.getContextSubscriptionResults(
            car_id)
        vids: list[str] = []
        vrows: list[tuple[float, float, float, float, float, float]] = []
        vclass: list[str] = []
        pids: list[str] = []
        prows: list[tuple[float, float, float, float, float]] = []
        for oid, values in results.items():
            if oid == car_id:
                continue
            if tc.VAR_TYPE in values:
                x, y = values[tc.VAR_POSITION]
                pids.append(oid)
                prows.append((x, y, heading_rad(values[tc.VAR_ANGLE]),
                              self._radius_of_person_type(values[tc.VAR_TYPE]),
                              float(values[tc.VAR_SPEED])))
            elif tc.VAR_POSITION in values:
                fixed = self._fixed.get(oid)
                if fixed is None:
                    fixed = self._fixed[oid] = self._fixed_attributes(oid)
                length, width, kind = fixed
                xf, yf = values[tc.VAR_POSITION]
                h = heading_rad(values[tc.VAR_ANGLE])
                cx, cy = footprint_centre(xf, yf, h, length)
                vids.append(oid)
                vrows.append((cx, cy, h, length, width, float(values[tc.VAR_SPEED])))
                vclass.append(kind)
        v = np.array(vrows, dtype=np.float64).reshape(-1, 6)
        p = np.array(prows, dtype=np.float64).reshape(-1, 5)
        return RoadUsers(vehicle_ids=tuple(vids), vehicle_x_m=v[:, 0], vehicle_y_m=v[:, 1],
                         vehicle_heading_rad=v[:, 2], vehicle_length_m=v[:, 3],
                         vehicle_width_m=v[:, 4], vehicle_speed_mps=v[:, 5],
                         vehicle_class=tuple(vclass), person_ids=tuple(pids),
                         person_x_m=p[:, 0], person_y_m=p[:, 1], person_heading_rad=p[:, 2],
                         person_radius_m=p[:, 3], person_speed_mps=p[:, 4])

    def _fixed_attributes(self, vehicle_id: str) -> tuple[float, float, str]:
        """A vehicle's length [m], width [m] and vehicle class, which stay as they are."""
        vehicle = self.api.vehicle
        return (float(vehicle.getLength(vehicle_id)), float(vehicle.getWidth(vehicle_id)),
                str(vehicle.getVehicleClass(vehicle_id)))

    def lane_of(self, road_user_id: str, *, person: bool) -> tuple[str, float | None]:
        """Where SUMO has a road user now, for the contacts: the id of its lane ('' when it
        is on none) and, for a person SUMO walks, its waiting time: how long it has stood
        still (below 0.1 m/s) without a break [s] (None for a vehicle, a scripted person, a
        person not walking, or a road user SUMO no longer has)."""
        api = self.api
        try:
            if not person:
                return str(api.vehicle.getLaneID(road_user_id)), None
            lane = str(api.person.getLaneID(road_user_id))
            if (road_user_id in self._ours
                    or api.person.getStage(road_user_id, 0).type != tc.STAGE_WALKING):
                return lane, None
            return lane, float(api.person.getWaitingTime(road_user_id))
        except api.TraCIException:
            return "", None

    def jam_times_s(self) -> tuple[float, float]:
        """SUMO's jam times for pedestrians (the striping model): (anywhere, on a crossing)
        [s]; a pedestrian that has stood still longer is jammed. Infinite when squeezing is
        off (a time of 0 or less)."""
        return (_jam_time(self.api.simulation.getOption("pedestrian.striping.jamtime")),
                _jam_time(self.api.simulation.getOption(
                    "pedestrian.striping.jamtime.crossing")))

    def _radius_of_person_type(self, type_id: str) -> float:
        """Half the larger of a person type's width and length [m].

        A person whose speed was set (`limit_person`) has a type of its own that SUMO
        names ``TYPE@PERSON`` and does not list among the vehicle types: its body is that
        of TYPE.
        """
        radius = self._person_radius.get(type_id)
        if radius is None:
            base = type_id
            if base not in self.api.vehicletype.getIDList() and "@" in base:
                base = base.rpartition("@")[0]
            radius = 0.5 * max(self.api.vehicletype.getWidth(base),
                               self.api.vehicletype.getLength(base))
            self._person_radius[type_id] = radius
        return radius


def _move_vehicle(api: Any, vehicle_id: str, edge: str, lane_index: int, x_m: float,
                  y_m: float, angle_deg: float) -> None:
    """moveToXY with an exact position, searching the lanes near it first, then farther."""
    try:
        api.vehicle.moveToXY(vehicle_id, edge, lane_index, x_m, y_m, angle_deg,
                             keepRoute=_KEEP_ROUTE_EXACT, matchThreshold=_MATCH_NEAR_M)
    except api.TraCIException:
        api.vehicle.moveToXY(vehicle_id, edge, lane_index, x_m, y_m, angle_deg,
                             keepRoute=_KEEP_ROUTE_EXACT)


def _lane_compass_deg(api: Any, lane: str, pos_m: float) -> float:
    """Compass heading of a lane at a distance along it [deg, 0 = north, clockwise]."""
    shape = [tuple(map(float, p)) for p in api.lane.getShape(lane)]
    total = sum(math.dist(a, b) for a, b in itertools.pairwise(shape))
    along = pos_m * total / max(float(api.lane.getLength(lane)), 1e-9)
    for (x0, y0), (x1, y1) in itertools.pairwise(shape):
        along -= math.dist((x0, y0), (x1, y1))
        if along <= 0.0:
            break
    return math.degrees(math.atan2(x1 - x0, y1 - y0))


def _jam_time(option: str) -> float:
    seconds = float(option)
    return seconds if seconds > 0.0 else math.inf


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__
