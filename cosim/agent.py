"""One cybercar in a run: its world body, its onboard computer, and what is recorded of it.

The same agent runs inside the SUMO co-simulation (`cosim.simulation`) and on its own on a
test track without traffic (`cosim.track`): each base tick its sensors measure the truth,
the onboard computer answers with a command, physics integrates the tick, and one record
row is kept. The agent is the only place where truth and belief meet, and only to be
recorded side by side.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from enum import Enum
from typing import Any

import numpy as np
import pyarrow as pa

from cosim.clock import Clock
from cosim.onboard.cybercar import OnboardComputer
from cosim.onboard.localisation import PoleObservation
from cosim.prepare import PreparedCybercar
from cosim.scenario import CybercarSpec
from cosim.world.central import PathFollower, PlannedPath
from cosim.world.contacts import ContactMonitor
from cosim.world.faults import SensorFaults
from cosim.world.road_users import RoadUsers
from cosim.world.sensors.ladar import ScanScene, TruePoles, build_scene
from cosim.world.vehicle import CybercarBody, placed_at_start
from poles_gis.database import PoleDatabase

TRAJECTORY_SCHEMA = pa.schema([
    ("t", pa.float64()),
    ("cybercar", pa.dictionary(pa.int32(), pa.string())),
    ("x", pa.float64()),
    ("y", pa.float64()),
    ("heading", pa.float64()),
    ("speed", pa.float64()),
    ("steering", pa.float64()),
    ("odometer", pa.float64()),
    ("path_offset", pa.float64()),
    ("est_x", pa.float64()),
    ("est_y", pa.float64()),
    ("est_heading", pa.float64()),
    ("var_x", pa.float64()),
    ("var_y", pa.float64()),
    ("var_heading", pa.float64()),
    ("cov_xy", pa.float64()),
    ("steering_cmd", pa.float64()),
    ("speed_cmd", pa.float64()),
    ("obstacle_gap", pa.float64()),
    ("emergency", pa.bool_()),
])
"""Columns of trajectories.parquet, one row per cybercar per base tick while it drives.

SI units, net frame: x, y of M [m], heading [rad], speed [m/s], steering [rad], odometer
(true distance since departure) [m], path_offset (true signed distance from the path, left
positive) [m]; est_* the onboard belief and var_*/cov_xy its covariance [m^2, rad^2];
*_cmd the tracking-law commands; obstacle_gap the onboard gap from the front bumper to the
nearest obstacle on the path [m] (NaN: none), emergency whether the emergency brake is on.
"""

NEIGHBOUR_SCHEMA = pa.schema([
    ("t", pa.float64()),
    ("cybercar", pa.dictionary(pa.int32(), pa.string())),
    ("other", pa.string()),
    ("kind", pa.dictionary(pa.int32(), pa.string())),
    ("x", pa.float64()),
    ("y", pa.float64()),
    ("heading", pa.float64()),
    ("speed", pa.float64()),
    ("length", pa.float64()),
    ("width", pa.float64()),
])
"""Columns of neighbours.parquet: the true road users around each cybercar, 10 Hz.

t [s]; the cybercar; the other road user's id and kind (`pedestrian` or its SUMO vehicle
class); its footprint centre x, y [m], heading [rad], speed [m/s], length and width [m]
(a pedestrian is a circle of diameter `width`).
"""

EMPTY_ROAD = RoadUsers.empty()
"""No road user around (a test track, or before SUMO has been read)."""


class Status(Enum):
    """Life of a cybercar in a run."""

    WAITING = "waiting"
    DRIVING = "driving"
    DONE = "done"


@dataclass
class CybercarAgent:
    """One cybercar: world body, onboard computer and bookkeeping."""

    spec: CybercarSpec
    prepared: PreparedCybercar
    """Its path, its body's and its software's parameters (`cosim.prepare`)."""
    clock: Clock
    seed: int
    poles: TruePoles
    database: PoleDatabase | None
    onboard: OnboardComputer = field(init=False)
    follower: PathFollower = field(init=False)
    body: CybercarBody | None = None
    status: Status = Status.WAITING
    depart_time_s: float | None = None
    arrival_time_s: float | None = None
    contacts: ContactMonitor = field(default_factory=ContactMonitor)
    contact_log: list[dict[str, Any]] = field(default_factory=list)
    """The collision events of this cybercar."""
    users: RoadUsers = EMPTY_ROAD

    def __post_init__(self) -> None:
        self.onboard = OnboardComputer(self.prepared.onboard, self.database)
        self.follower = PathFollower(self.planned)

    @property
    def id(self) -> str:
        """The cybercar's id."""
        return self.spec.id

    @property
    def planned(self) -> PlannedPath:
        """The path it is sent, with its SUMO bookkeeping."""
        return self.prepared.planned

    @property
    def faults(self) -> SensorFaults:
        """What its sensors suffer (the scenario's faults)."""
        return self.prepared.faults

    def depart(self, t_s: float) -> None:
        """Stand the body at the start of the path and send the path to the vehicle."""
        path = self.planned.message
        body = self.prepared.body
        start = placed_at_start(body, float(path.x_m[0]), float(path.y_m[0]),
                                float(path.heading_rad[0]), self.seed)
        self.body = CybercarBody(body, start, self.seed, self.clock.dt_s,
                                 self.clock.base_rate_hz)
        self.status = Status.DRIVING
        self.depart_time_s = t_s
        self.onboard.receive(replace(path, t_s=t_s))

    def _scene(self) -> ScanScene:
        body = self.body
        assert body is not None
        state = body.state
        reach = body.ladar.params.max_range_m + body.ladar.params.mount_x_m + 1.0
        jackets = None
        if self.faults.jacket_fraction > 0.0:
            jackets = np.array([self.faults.wears_jacket(p) for p in self.users.person_ids],
                               dtype=bool)
        return build_scene(state.x_m, state.y_m, reach, self.poles, self.users, jackets)

    def tick(self, tick: int, t_s: float) -> tuple[Any, ...]:
        """One base tick: sense, think, act. Returns the record row of the tick."""
        body = self.body
        assert body is not None
        for message in body.sense(tick, t_s, self._scene):
            self.onboard.receive(message)
        command = self.onboard.tick(tick)
        state, odometer = body.state, body.odometer_m
        offset = self.follower.update(state.x_m, state.y_m)
        tel = self.onboard.telemetry()
        pose = tel.pose
        body.actuate(command)
        if pose is None:
            est: tuple[float, ...] = (math.nan,) * 7
        else:
            c = pose.covariance
            est = (pose.x_m, pose.y_m, pose.heading_rad, float(c[0, 0]), float(c[1, 1]),
                   float(c[2, 2]), float(c[0, 1]))
        target = tel.target
        gap = target.clearance.gap_m if target is not None else math.inf
        return (t_s, self.spec.id, state.x_m, state.y_m, state.heading_rad, state.speed_mps,
                state.steering_rad, odometer, offset, *est, tel.steering_cmd_rad,
                tel.speed_cmd_mps, gap if math.isfinite(gap) else math.nan, tel.emergency)

    def neighbour_rows(self, t_s: float) -> list[tuple[Any, ...]]:
        """Record rows of the road users around the cybercar now (truth)."""
        u = self.users
        rows: list[tuple[Any, ...]] = [
            (t_s, self.spec.id, u.vehicle_ids[i], u.vehicle_class[i], float(u.vehicle_x_m[i]),
             float(u.vehicle_y_m[i]), float(u.vehicle_heading_rad[i]),
             float(u.vehicle_speed_mps[i]), float(u.vehicle_length_m[i]),
             float(u.vehicle_width_m[i]))
            for i in range(len(u.vehicle_ids))]
        rows += [
            (t_s, self.spec.id, u.person_ids[i], "pedestrian", float(u.person_x_m[i]),
             float(u.person_y_m[i]), float(u.person_heading_rad[i]),
             float(u.person_speed_mps[i]), 2.0 * float(u.person_radius_m[i]),
             2.0 * float(u.person_radius_m[i]))
            for i in range(len(u.person_ids))]
        return rows

    def observations(self) -> list[PoleObservation]:
        """Pole observations of the onboard software since the last call."""
        return self.onboard.drain_observations()
