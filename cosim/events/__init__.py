"""Scripted events, one module per kind (`cosim/events/<kind>.py`), each its scenario spec and
the actors it puts in the world, registered by name (`register_event`, `EVENTS`).

A scenario's `events:` list validates as the union of the registered kinds (`Event`); the
world places their actors on the cybercars' paths (`cosim.world.actors.actors_of`) and moves
them (`cosim.world.scripted`). The package needs neither the world nor the scenario, so that
the schema can list the kinds without loading the simulator.
"""

from typing import Annotated

# isort: off
from cosim.events import (  # noqa: F401 -- each registers its kind, in the schema's order
    pedestrian_crossing,
    parked_vehicle,
    stopped_vehicle,
    pedestrian_along_path,
)
# isort: on
from cosim.events.actor import Actor, ActorState, PathFrame, path_frame
from cosim.events.base import (
    EVENTS,
    EventSpec,
    TimeToArrivalTrigger,
    TimeTrigger,
    Trigger,
    register_event,
)

Event = Annotated[EventSpec, EVENTS]
"""One item of a scenario's `events:`: any registered kind, told apart by its `type`."""

__all__ = ["EVENTS", "Actor", "ActorState", "Event", "EventSpec", "PathFrame",
           "TimeToArrivalTrigger", "TimeTrigger", "Trigger", "path_frame", "register_event"]
