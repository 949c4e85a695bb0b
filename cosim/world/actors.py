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
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Literal

import numpy as np

from cosim.errors import InputError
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
from cosim.world.sumo_bridge import RoadUsers

ADULT_DIAMETER_M = 0.48
CHILD_DIAMETER_M = 0.35
PARKED_CLEARANCE_M = 0.5
"""Gap between a parked car and the cybercar's side when it passes [m] (beyond the
default anticollision corridor margin of 0.4 m)."""
CAR_GAP_M = 1.0
"""Gap between two parked cars [m]."""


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
