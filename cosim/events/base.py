"""What a scripted event kind is: a `EventSpec` placed on a cybercar's path, registered with
`register_event`, that says which actors it puts in the world (`actors`), and the triggers
that start them.

A time-to-arrival trigger fires when the cybercar's front is that long from the trigger
point along its path, driving its planned speed profile (`cosim.events.arrival`).
"""

from __future__ import annotations

from abc import abstractmethod

from pydantic import Field

from cosim.events.actor import Actor
from cosim.messages import PathMessage
from cosim.registry import Kind, Registry
from cosim.spec import Identifier, StrictModel

ADULT_DIAMETER_M = 0.48
CHILD_DIAMETER_M = 0.35
PARKED_CLEARANCE_M = 0.5
"""Gap between a parked car and the cybercar's side when it passes [m] (beyond the
default anticollision corridor margin of 0.4 m)."""


class TimeToArrivalTrigger(StrictModel):
    """Start when the cybercar's front is this many seconds from the event point, driving
    its planned speed profile (a standing cybercar never starts it)."""

    time_to_arrival_s: float = Field(gt=0.0, le=120.0)
    """Time the cybercar's front needs to reach the crossing point, driving its planned
    speed profile from its present speed [s] (on a straight at cruise speed: distance /
    speed, as Euro NCAP's)."""

    def times(self) -> tuple[float | None, float | None]:
        """The actor's time trigger [s] (none) and time-to-arrival trigger [s]."""
        return None, self.time_to_arrival_s


class TimeTrigger(StrictModel):
    """Start at a time."""

    time_s: float = Field(ge=0.0)
    """Simulation time [s]."""

    def times(self) -> tuple[float | None, float | None]:
        """The actor's time trigger [s] and time-to-arrival trigger [s] (none)."""
        return self.time_s, None


Trigger = TimeToArrivalTrigger | TimeTrigger


class EventSpec(Kind):
    """An event placed relative to a cybercar's path."""

    id: Identifier | None = None
    """SUMO id of the person or vehicle (default: the event's type and index)."""
    cybercar: Identifier
    """Whose path the event is placed on."""
    at_path_distance_m: float = Field(gt=0.0, le=100_000.0)
    """Where along that path [m]."""

    @abstractmethod
    def actors(self, name: str, path: PathMessage, cybercar_width_m: float) -> list[Actor]:
        """The actors the event puts in the world, before their triggers.

        Args:
            name: the id of its (main) actor; others are named after it.
            path: its cybercar's planned path, long enough for `at_path_distance_m`.
            cybercar_width_m: that cybercar's width [m].
        """


EVENTS: Registry[EventSpec] = Registry(EventSpec, "event")
"""The scripted event kinds a scenario can list, by name."""

register_event = EVENTS.register
"""Decorator registering an `EventSpec` kind: `@register_event("parked_vehicle")`."""
