"""One cybercar in a run: its world body, its onboard computer, and what is recorded of it.

The same agent runs inside the SUMO co-simulation (`cosim.simulation`) and on its own on a
test track without traffic (`cosim.track`). Its life, step by step:

    depart(t)          -> Departure    stand at the start of its path, receive the path
    observe(t, users)  -> [Collision]  the road users around it now (truth), its contacts
    tick(k, t)         -> TrajectoryRow  each base tick: sense, think, act
    pole_events()      -> [PoleSeen]   what its localisation made of the poles it saw
    end_of_step(t)     -> Arrival | None  the arrival rule: at rest at the end of its path

The agent is the only place where truth and belief meet, and only to be recorded side by
side.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from enum import Enum
from typing import Any

import numpy as np

from cosim.clock import Clock
from cosim.footprints import PEDESTRIAN
from cosim.geometry import FloatArray
from cosim.metrics.collisions import classify
from cosim.onboard.cybercar import OnboardComputer
from cosim.onboard.localisation import PoleObservation
from cosim.prepare import PreparedCybercar
from cosim.results.records import (
    Arrival,
    Collision,
    Departure,
    PoleSeen,
    TrajectoryRow,
    finite_or_none,
)
from cosim.scenario import CybercarSpec
from cosim.world.central import PathFollower, PlannedPath
from cosim.world.contact_sites import UNKNOWN_SITE, SiteLookup
from cosim.world.contacts import Contact, ContactMonitor
from cosim.world.faults import SensorFaults
from cosim.world.jams import JamWatch
from cosim.world.physics import VehicleState
from cosim.world.road_users import RoadUsers
from cosim.world.sensors.ladar import ScanScene, TruePoles, build_scene
from cosim.world.vehicle import CybercarBody, placed_at_start
from poles_gis.database import PoleDatabase

EMPTY_ROAD = RoadUsers.empty()
"""No road user around (a test track, or before SUMO has been read)."""
ARRIVAL_TOLERANCE_M = 0.5
"""A cybercar at rest this close to the end of its path has completed it [m]."""
STANDING_MPS = 0.05
"""Below this speed a cybercar is at rest [m/s]."""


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
    jams: JamWatch = field(default_factory=JamWatch)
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

    def depart(self, t_s: float) -> Departure:
        """Stand the body at the start of the path and send the path to the vehicle."""
        path = self.planned.message
        body = self.prepared.body
        start = placed_at_start(body, float(path.x_m[0]), float(path.y_m[0]),
                                float(path.heading_rad[0]), self.seed)
        self.body = CybercarBody(body, start, self.seed, self.clock)
        self.status = Status.DRIVING
        self.depart_time_s = t_s
        self.onboard.receive(replace(path, t_s=t_s))
        return Departure(t_s, self.id, start.x_m, start.y_m, list(self.planned.route_edges))

    def observe(self, t_s: float, users: RoadUsers, sites: SiteLookup | None = None
                ) -> list[Collision]:
        """The road users around the cybercar now (truth): what its sensors will see, and
        the true footprint contacts that began, each with its site (where the other road
        user was, from `sites`; unknown without) and its class."""
        self.users = users
        self.jams.update(t_s, users)
        body = self.body
        assert body is not None
        state = body.state
        return [self._collision(t_s, c, state, sites)
                for c in self.contacts.update(state, body.params, users)]

    def _collision(self, t_s: float, contact: Contact, state: VehicleState,
                   sites: SiteLookup | None) -> Collision:
        """The event of a contact that began at `t_s`, its site looked up and classified."""
        site = UNKNOWN_SITE if sites is None else sites.site(
            contact.other_id, pedestrian=contact.kind == PEDESTRIAN,
            stood_s=self.jams.stood_s(contact.other_id), speed_mps=contact.other_speed_mps)
        facts = {"kind": contact.kind, "cybercar_speed_mps": contact.cybercar_speed_mps,
                 "cybercar_closing_mps": contact.cybercar_closing_mps,
                 "lane_type": site.lane_type, "jammed": site.jammed}
        return Collision(t_s, self.id, contact.other_id, contact.kind,
                         contact.cybercar_speed_mps, contact.other_speed_mps,
                         contact.cybercar_closing_mps, state.x_m, state.y_m, site.lane,
                         site.lane_type, site.jammed, site.stood_s, classify(facts))

    def pole_events(self) -> list[PoleSeen]:
        """What its localisation made of the poles it saw since the last call."""
        return [PoleSeen(obs.t_s, self.id, obs.match.verdict.value, obs.pole_id,
                         obs.match.detection.range_m,
                         float(np.degrees(obs.match.detection.bearing_rad)),
                         obs.match.detection.beams,
                         finite_or_none(obs.match.mahalanobis2), obs.nis)
                for obs in self.observations()]

    def end_of_step(self, t_s: float) -> Arrival | None:
        """Where it stands at the end of a step along its path; the arrival, if it is at rest
        at the end of its path now (then it is done)."""
        body = self.body
        assert body is not None
        state = body.state
        self.follower.update(state.x_m, state.y_m)
        if not self.at_rest_at_the_end():
            return None
        self.status = Status.DONE
        self.arrival_time_s = t_s
        return Arrival(t_s, self.id, state.x_m, state.y_m, body.odometer_m)

    def at_rest_at_the_end(self) -> bool:
        """The arrival rule: at rest within `ARRIVAL_TOLERANCE_M` of the end of its path."""
        body = self.body
        assert body is not None
        state = body.state
        return (self.follower.at_end(state.x_m, state.y_m, ARRIVAL_TOLERANCE_M)
                and state.speed_mps < STANDING_MPS)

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

    def tick(self, tick: int, t_s: float) -> TrajectoryRow:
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
            est = (math.nan,) * 7
        else:
            c = pose.covariance
            est = (pose.x_m, pose.y_m, pose.heading_rad, float(c[0, 0]), float(c[1, 1]),
                   float(c[2, 2]), float(c[0, 1]))
        target = tel.target
        gap = target.clearance.gap_m if target is not None else math.inf
        return TrajectoryRow(
            t_s, self.spec.id, state.x_m, state.y_m, state.heading_rad, state.speed_mps,
            state.steering_rad, odometer, offset, est[0], est[1], est[2], est[3], est[4],
            est[5], est[6], tel.steering_cmd_rad, tel.speed_cmd_mps,
            gap if math.isfinite(gap) else math.nan, tel.emergency)

    def neighbour_columns(self, t_s: float) -> tuple[Sequence[Any] | FloatArray, ...]:
        """The road users around the cybercar now (truth), their footprints, as the columns
        of neighbours.parquet (the fields of `NeighbourRow`, in order)."""
        u = self.users
        fp = u.footprints()
        n = len(fp)
        return (np.full(n, t_s), [self.spec.id] * n, u.ids, u.kinds, fp.x, fp.y, fp.heading,
                fp.speed, fp.length, fp.width)

    def observations(self) -> list[PoleObservation]:
        """Pole observations of the onboard software since the last call."""
        return self.onboard.drain_observations()
