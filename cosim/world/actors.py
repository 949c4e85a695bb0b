"""The scripted events' actors placed in the world, and their truth in the road users.

Every event of a scenario becomes one or more actors (`cosim.events`), placed relative to
its cybercar's path so that one scenario works on any network; each is a real SUMO person or
vehicle that the co-simulation moves itself (`cosim.world.scripted`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

from cosim.errors import InputError
from cosim.events import Actor, ActorState, EventSpec
from cosim.messages import PathMessage
from cosim.world.road_users import RoadUsers


def actors_of(events: Sequence[EventSpec], paths: dict[str, PathMessage],
              widths: dict[str, float], *, source: Path | None = None) -> list[Actor]:
    """The actors of a scenario's events, in their order.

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
        out += event.actors(event.id or f"{event.kind}{i}", path, widths[event.cybercar])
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
