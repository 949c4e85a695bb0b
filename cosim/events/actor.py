"""Scripted actors: pedestrians and vehicles that the co-simulation moves itself.

Every event of a scenario becomes one or more actors, placed relative to a cybercar's path
so that one scenario works on any network, and each actor is a real SUMO person or vehicle
(the bridge moves it every step), so that SUMO's traffic and the cybercars' scanners both
see it. An actor knows its true state at any time: footprint centre (x, y), heading and
speed, in the net frame.

Frames: at a path distance s the path has a position P, a tangent u and a normal n to its
left (`PathFrame`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from cosim.events.arrival import SpeedPlan
from cosim.messages import PathMessage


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

