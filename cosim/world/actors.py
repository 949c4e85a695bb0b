"""Scripted actors: pedestrians and vehicles that the co-simulation moves itself.

Every event of a scenario becomes one or more actors, placed relative to a cybercar's path
so that one scenario works on any network, and each actor is a real SUMO person or vehicle
(the bridge moves it every step), so that SUMO's traffic and the cybercars' scanners both
see it. An actor knows its true state at any time: footprint centre (x, y), heading and
speed, in the net frame.

Frames: at a path distance s the path has a position P, a tangent u and a normal n to its
left. A crossing pedestrian that would be struck at `overlap` of the cybercar's width W
from its entry side stands, when struck, at P + l n with l = sigma (W/2 - overlap W), where
sigma = -1 for the near side (entering from the right) and +1 for the far side; it walks
along -sigma n.

A time-to-arrival trigger fires when the cybercar's front is that long from the trigger point
along its path, the time being driven along the planned speed profile (`SpeedPlan`,
`time_to_reach`): from the cybercar's present speed at its comfortable acceleration up to the
profile, then on the profile (its slowing for bends included). On a straight at cruise speed it
is the Euro NCAP gap / v.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from cosim.errors import InputError
from cosim.geometry import FloatArray
from cosim.messages import PathMessage
from cosim.scenario import (
    Event,
    ParkedVehicleEvent,
    PedestrianAlongPathEvent,
    PedestrianCrossingEvent,
    StoppedVehicleEvent,
    TimeToArrivalTrigger,
    TimeTrigger,
)
from cosim.world.road_users import RoadUsers

ADULT_DIAMETER_M = 0.48
CHILD_DIAMETER_M = 0.35
PARKED_CLEARANCE_M = 0.5
"""Gap between a parked car and the cybercar's side when it passes [m] (beyond the
default anticollision corridor margin of 0.4 m)."""
CAR_GAP_M = 1.0
"""Gap between two parked cars [m]."""
MOVING_MPS = 0.1
"""A vehicle slower than this is standing [m/s]: it has no time to arrival (see
`time_to_reach`)."""


@dataclass(frozen=True, slots=True)
class ActorState:
    """True state of an actor: footprint centre, heading, speed."""

    x_m: float
    y_m: float
    heading_rad: float
    speed_mps: float


@dataclass(frozen=True, slots=True)
class PathFrame:
    """Position, tangent and left normal of a path at a distance."""

    x_m: float
    y_m: float
    ux: float
    uy: float

    @property
    def normal(self) -> tuple[float, float]:
        """Unit vector to the left of the path."""
        return -self.uy, self.ux

    def at(self, along_m: float, left_m: float) -> tuple[float, float]:
        """The point `along_m` ahead and `left_m` to the left of this frame's point."""
        nx, ny = self.normal
        return (self.x_m + along_m * self.ux + left_m * nx,
                self.y_m + along_m * self.uy + left_m * ny)


def path_frame(path: PathMessage, s_m: float) -> PathFrame:
    """The frame of a path at arc length `s_m` (wrapped for a loop)."""
    if path.loop:
        s_m %= path.length_m
    x = float(np.interp(s_m, path.s_m, path.x_m))
    y = float(np.interp(s_m, path.s_m, path.y_m))
    heading = float(np.interp(s_m, path.s_m, np.unwrap(path.heading_rad)))
    return PathFrame(x, y, math.cos(heading), math.sin(heading))


@dataclass(frozen=True, slots=True)
class SpeedPlan:
    """The speeds a vehicle is expected to drive along its path, and how long it takes.

    The planned profile v_p (times `speed_scale`, see `speed_plan`) capped by what the vehicle
    can reach accelerating at a from anywhere before: v(s)^2 = min over s' <= s of
    v_p(s')^2 + 2 a (s - s'), the vehicle's own braking being already in v_p. Between two nodes
    v^2 is linear in s (a constant acceleration), so a stretch ds from v1 to v2 takes
    2 ds / (v1 + v2). An open path's arrays are its poses; a loop's span two laps from its
    first pose (the first lap's speeds are those of a vehicle that has driven a lap before), so
    that every point within a lap ahead is on them.

    Attributes:
        s_m: path distance of each node [m], increasing from 0.
        speed_mps: expected speed at each node [m/s].
        launch_m2ps2: v^2 - 2 a s at each node [m^2/s^2]. It stays constant along a launch
            at a and never increases along the profile, so a vehicle launched from (s0, v0)
            joins the profile where this falls to v0^2 - 2 a s0.
        time_s: time from the first node to each node along the profile [s] (segments it
            never leaves counted as 0).
        stops: number of segments before each node that the profile never leaves (zero speed
            at both ends).
        accel_mps2: the vehicle's acceleration a [m/s^2].
        lap_m: lap length of a loop [m]; None for an open path.
    """

    s_m: FloatArray
    speed_mps: FloatArray
    launch_m2ps2: FloatArray
    time_s: FloatArray
    stops: NDArray[np.int64]
    accel_mps2: float
    lap_m: float | None

    def _segment(self, s_m: float) -> int:
        """Index of the segment [s_i, s_i+1] that holds `s_m`."""
        i = int(np.searchsorted(self.s_m, s_m, side="right")) - 1
        return min(max(i, 0), len(self.s_m) - 2)

    def _launch_at(self, s_m: float, i: int) -> float:
        """v^2 - 2 a s at `s_m` on segment `i` [m^2/s^2]."""
        s0, s1 = float(self.s_m[i]), float(self.s_m[i + 1])
        l0, l1 = float(self.launch_m2ps2[i]), float(self.launch_m2ps2[i + 1])
        return l0 + (l1 - l0) * (s_m - s0) / (s1 - s0)

    def _speed_at(self, s_m: float, i: int) -> float:
        """Expected speed at `s_m` on segment `i` [m/s]."""
        return math.sqrt(max(self._launch_at(s_m, i) + 2.0 * self.accel_mps2 * s_m, 0.0))

    def ride_s(self, from_m: float, to_m: float) -> float:
        """Time to drive the profile from `from_m` to `to_m` >= `from_m` [s] (inf if it stops
        on the way)."""
        i, j = self._segment(from_m), self._segment(to_m)
        v_from, v_to = self._speed_at(from_m, i), self._speed_at(to_m, j)
        if i == j:
            return _stretch_s(to_m - from_m, v_from, v_to)
        if self.stops[j] > self.stops[i + 1]:
            return math.inf
        head = _stretch_s(float(self.s_m[i + 1]) - from_m, v_from, float(self.speed_mps[i + 1]))
        tail = _stretch_s(to_m - float(self.s_m[j]), float(self.speed_mps[j]), v_to)
        return head + float(self.time_s[j] - self.time_s[i + 1]) + tail

    def join_m(self, s_m: float, speed_mps: float) -> float:
        """Where a vehicle at `s_m` launched at `speed_mps` joins the profile [m]: `s_m` if it
        is already on or above it, inf if it never does."""
        level = speed_mps * speed_mps - 2.0 * self.accel_mps2 * s_m
        i = self._segment(s_m)
        if level >= self._launch_at(s_m, i):
            return s_m
        launch = self.launch_m2ps2
        j = int(np.searchsorted(-launch, -level, side="left"))
        if j >= len(launch):
            return math.inf
        # launch[j - 1] > level >= launch[j], and j - 1 >= i (launch[i] > level too)
        lk, lj = float(launch[j - 1]), float(launch[j])
        sk, sj = float(self.s_m[j - 1]), float(self.s_m[j])
        return max(sk + (lk - level) / (lk - lj) * (sj - sk), s_m)


def _stretch_s(distance_m: float, v1_mps: float, v2_mps: float) -> float:
    """Time to drive `distance_m` at constant acceleration from `v1_mps` to `v2_mps` [s]."""
    if distance_m <= 0.0:
        return 0.0
    if v1_mps + v2_mps <= 0.0:
        return math.inf
    return 2.0 * distance_m / (v1_mps + v2_mps)


def speed_plan(path: PathMessage, accel_mps2: float, speed_scale: float = 1.0) -> SpeedPlan:
    """The speeds a vehicle drives along `path` (see `SpeedPlan`).

    Args:
        path: the planned path; its `speed_mps` is the profile.
        accel_mps2: the vehicle's acceleration [m/s^2] (a cybercar: the lower of its
            guidance's comfortable acceleration and its traction limit).
        speed_scale: true speed per unit of planned speed. A cybercar's speed loop holds its
            *measured* speed on the profile, so a wheel whose true rolling radius differs
            from the nominal one makes it drive true radius / nominal radius times faster.

    Raises:
        ValueError: a non-positive acceleration or scale.
    """
    if accel_mps2 <= 0.0 or speed_scale <= 0.0:
        raise ValueError(f"acceleration {accel_mps2} and speed scale {speed_scale} must be > 0")
    s = np.asarray(path.s_m, dtype=np.float64)
    v = np.asarray(path.speed_mps, dtype=np.float64) * speed_scale
    lap: float | None = None
    if path.loop:
        lap = path.length_m
        s_lap, v_lap = s[:-1], v[:-1]
        s = np.concatenate([s_lap - lap, s_lap, s_lap + lap, [2.0 * lap]])
        v = np.concatenate([v_lap, v_lap, v_lap, v_lap[:1]])
    launch = np.minimum.accumulate(v * v - 2.0 * accel_mps2 * s)
    if lap is not None:
        first = len(s) // 3
        s, launch = s[first:], launch[first:]
    speed = np.sqrt(np.maximum(launch + 2.0 * accel_mps2 * s, 0.0))
    ends = speed[:-1] + speed[1:]
    stopped = ends <= 0.0
    seconds = np.where(stopped, 0.0, 2.0 * np.diff(s) / np.where(stopped, 1.0, ends))
    time = np.concatenate([[0.0], np.cumsum(seconds)])
    stops = np.concatenate([[0], np.cumsum(stopped)]).astype(np.int64)
    for a in (s, speed, launch, time, stops):
        a.flags.writeable = False
    return SpeedPlan(s, speed, launch, time, stops, accel_mps2, lap)


def time_to_reach(plan: SpeedPlan, s_m: float, speed_mps: float, target_m: float) -> float:
    """Time for a vehicle at path distance `s_m` moving at `speed_mps` to reach `target_m` [s].

    The vehicle accelerates at the plan's acceleration from its present speed until it meets
    the planned speeds, then drives them (a vehicle at or above them is taken to be on them),
    so that on a straight at the planned speed this is distance / speed.

    Returns:
        the time [s]; 0 at the target; inf when the vehicle is standing (slower than
        `MOVING_MPS`: one waiting at its departure, behind an obstacle or in degraded mode
        says nothing about when it will go on, and must not trigger anything), when the
        target is behind it on an open path (a loop's target is always within a lap ahead)
        or beyond the path's end, and when the profile stops before it.
    """
    if speed_mps < MOVING_MPS:
        return math.inf
    start = max(s_m, 0.0)
    if plan.lap_m is not None:
        start %= plan.lap_m
        target = start + (target_m - start) % plan.lap_m
    elif target_m < start or target_m > float(plan.s_m[-1]):
        return math.inf
    else:
        target = target_m
    if target <= start:
        return 0.0
    join = plan.join_m(start, speed_mps)
    launch_end = min(join, target)
    distance = launch_end - start
    reach = math.sqrt(speed_mps * speed_mps + 2.0 * plan.accel_mps2 * distance)
    launch_s = _stretch_s(distance, speed_mps, reach)
    return launch_s if join >= target else launch_s + plan.ride_s(join, target)


@dataclass
class Actor:
    """A scripted person or vehicle.

    Attributes:
        id: its SUMO id.
        kind: `person` or `vehicle`.
        length_m, width_m: footprint (a person: its diameter both ways).
        cybercar: id of the cybercar whose path it is placed on.
        start_x, start_y: where it stands before its trigger.
        heading_rad: its heading (walking or parked direction).
        speed_mps: its walking speed once triggered (0 for a standing one).
        walk_m: how far it walks once triggered [m].
        trigger_s: a time trigger [s], or None.
        trigger_tta_s: a time-to-arrival trigger [s], or None.
        trigger_path_m: path distance of the point the time to arrival refers to [m].
        started_s: when its trigger fired [s], None before.
        arrival_plan: the speeds of its cybercar's path, kept by whoever computes its time to
            arrival (built once per actor, at the first query).
    """

    id: str
    kind: Literal["person", "vehicle"]
    length_m: float
    width_m: float
    cybercar: str
    start_x: float
    start_y: float
    heading_rad: float
    speed_mps: float = 0.0
    walk_m: float = 0.0
    trigger_s: float | None = None
    trigger_tta_s: float | None = None
    trigger_path_m: float = 0.0
    started_s: float | None = None
    arrival_plan: SpeedPlan | None = field(default=None, repr=False, compare=False)

    def update(self, t_s: float, time_to_arrival_s: float) -> None:
        """Fire the trigger if its condition holds now."""
        if self.started_s is not None or self.speed_mps <= 0.0:
            return
        timed = self.trigger_s is not None and t_s >= self.trigger_s - 1e-9
        close = self.trigger_tta_s is not None and time_to_arrival_s <= self.trigger_tta_s
        if timed or close:
            self.started_s = t_s

    def state(self, t_s: float) -> ActorState:
        """The actor's true state at `t_s`."""
        if self.started_s is None:
            return ActorState(self.start_x, self.start_y, self.heading_rad, 0.0)
        walked = self.speed_mps * (t_s - self.started_s)
        moving = walked < self.walk_m
        d = min(walked, self.walk_m)
        return ActorState(self.start_x + d * math.cos(self.heading_rad),
                          self.start_y + d * math.sin(self.heading_rad), self.heading_rad,
                          self.speed_mps if moving else 0.0)


def _trigger(trigger: TimeToArrivalTrigger | TimeTrigger) -> tuple[float | None, float | None]:
    if isinstance(trigger, TimeTrigger):
        return trigger.time_s, None
    return None, trigger.time_to_arrival_s


def _crossing(event: PedestrianCrossingEvent, name: str, path: PathMessage,
              cybercar_width_m: float) -> list[Actor]:
    sigma = -1.0 if event.side == "near" else 1.0
    frame = path_frame(path, event.at_path_distance_m)
    diameter = CHILD_DIAMETER_M if event.pedestrian == "child" else ADULT_DIAMETER_M
    impact = sigma * (0.5 * cybercar_width_m - event.overlap * cybercar_width_m)
    actors: list[Actor] = []
    distance = event.start_distance_m
    trigger_s, trigger_tta = _trigger(event.trigger)
    if event.occluded_by_parked:
        car_w, car_l = 1.8, 4.5
        lateral = sigma * (0.5 * cybercar_width_m + PARKED_CLEARANCE_M + 0.5 * car_w)
        for k in range(2):
            along = -0.5 - 0.5 * car_l - k * (car_l + CAR_GAP_M)
            x, y = frame.at(along, lateral)
            actors.append(Actor(f"{name}.parked{k}", "vehicle", car_l, car_w, event.cybercar,
                                x, y, math.atan2(frame.uy, frame.ux)))
        if distance is None:
            outer = abs(lateral) + 0.5 * car_w + 0.5 * diameter + 0.2
            distance = outer - sigma * impact
            if "trigger" not in event.model_fields_set:
                trigger_s, trigger_tta = None, distance / event.speed_mps
    if distance is None:
        distance = event.speed_mps * (trigger_tta if trigger_tta is not None else 3.0)
    walk_heading = math.atan2(-sigma * frame.normal[1], -sigma * frame.normal[0])
    x, y = frame.at(0.0, impact + sigma * distance)
    actors.append(Actor(name, "person", diameter, diameter, event.cybercar, x, y,
                        walk_heading, event.speed_mps, distance + cybercar_width_m + 3.0,
                        trigger_s, trigger_tta, event.at_path_distance_m))
    return actors


def _along(event: PedestrianAlongPathEvent, name: str, path: PathMessage) -> Actor:
    frame = path_frame(path, event.at_path_distance_m)
    x, y = frame.at(0.0, event.lateral_offset_m)
    heading = math.atan2(frame.uy, frame.ux)
    if event.direction == "opposite":
        heading += math.pi
    remaining = (path.length_m - event.at_path_distance_m if event.direction == "same"
                 else event.at_path_distance_m)
    trigger_s, trigger_tta = _trigger(event.trigger)
    return Actor(name, "person", ADULT_DIAMETER_M, ADULT_DIAMETER_M, event.cybercar, x, y,
                 heading, event.speed_mps, max(remaining, 0.0), trigger_s, trigger_tta,
                 event.at_path_distance_m)


def _vehicle(event: ParkedVehicleEvent | StoppedVehicleEvent, name: str, path: PathMessage,
             cybercar_width_m: float) -> Actor:
    frame = path_frame(path, event.at_path_distance_m)
    if isinstance(event, ParkedVehicleEvent):
        sigma = -1.0 if event.side == "near" else 1.0
        offset = event.lateral_offset_m
        if offset is None:
            offset = 0.5 * cybercar_width_m + PARKED_CLEARANCE_M + 0.5 * event.width_m
        lateral = sigma * offset
    else:
        lateral = event.lateral_offset_m
    x, y = frame.at(0.0, lateral)
    return Actor(name, "vehicle", event.length_m, event.width_m, event.cybercar, x, y,
                 math.atan2(frame.uy, frame.ux))


def actors_of(events: list[Event], paths: dict[str, PathMessage],
              widths: dict[str, float], *, source: Path | None = None) -> list[Actor]:
    """The actors of a scenario's events.

    Raises:
        InputError: an event placed beyond the end of its cybercar's path.
    """
    out: list[Actor] = []
    for i, event in enumerate(events):
        path = paths[event.cybercar]
        if not path.loop and event.at_path_distance_m > path.length_m:
            raise InputError(
                f"at {event.at_path_distance_m} m, beyond the end of {event.cybercar}'s path "
                f"({path.length_m:.0f} m)", source=source,
                field=f"events[{i}].at_path_distance_m")
        name = event.id or f"{event.type}{i}"
        width = widths[event.cybercar]
        match event:
            case PedestrianCrossingEvent():
                out += _crossing(event, name, path, width)
            case PedestrianAlongPathEvent():
                out.append(_along(event, name, path))
            case ParkedVehicleEvent() | StoppedVehicleEvent():
                out.append(_vehicle(event, name, path, width))
    return out


def with_truth(users: RoadUsers, states: dict[str, ActorState]) -> RoadUsers:
    """Road users with the scripted actors' true heading and speed.

    SUMO infers the speed of a person or vehicle moved by moveToXY from its progress along
    its lane, which is meaningless for a pedestrian crossing the lane.
    """
    if not states:
        return users
    v_heading, v_speed = users.vehicle_heading_rad.copy(), users.vehicle_speed_mps.copy()
    for i, vid in enumerate(users.vehicle_ids):
        if vid in states:
            v_heading[i], v_speed[i] = states[vid].heading_rad, states[vid].speed_mps
    p_heading, p_speed = users.person_heading_rad.copy(), users.person_speed_mps.copy()
    for i, pid in enumerate(users.person_ids):
        if pid in states:
            p_heading[i], p_speed[i] = states[pid].heading_rad, states[pid].speed_mps
    return replace(users, vehicle_heading_rad=v_heading, vehicle_speed_mps=v_speed,
                   person_heading_rad=p_heading, person_speed_mps=p_speed)
