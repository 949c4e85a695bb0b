"""What each collision of a cybercar was: its class, from the facts its `collision` event
records (speeds at the onset, the other road user's kind, the type of lane it was on and
whether SUMO had it jammed).

The classes, the first that applies:

1. ``cybercar_at_fault``: the cybercar drove into the other road user (`at_fault`: its own
   velocity along the contact normal above 0.1 m/s), whoever the other was and wherever;
2. ``vehicle_into_cybercar``: a vehicle touched a cybercar that was not driving into it
   (rear-ended it, cut into its side, or drove into it standing);
3. ``jammed_pedestrian``: a pedestrian that SUMO had jammed (stuck for the jam time, it then
   walks through everything at a quarter of its speed) squeezed into the cybercar;
4. ``on_crossing``: a pedestrian walked into the cybercar on a crossing (SUMO's pedestrians on
   a zebra see only vehicles its junction model reports at the crossing);
5. ``pedestrian_into_standing``: a pedestrian walked into a standing cybercar (below 0.1 m/s);
6. ``pedestrian_into_moving``: a pedestrian and a moving cybercar that was not driving into
   it (the pedestrian walked into its side or back, or the body swung into a standing one).

An event of an older run without the lane type or the jam flag is classified by what it
has: it cannot be ``jammed_pedestrian`` or ``on_crossing``.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any, Literal, get_args

from cosim.footprints import PEDESTRIAN

CollisionClass = Literal["cybercar_at_fault", "vehicle_into_cybercar", "jammed_pedestrian",
                         "on_crossing", "pedestrian_into_standing", "pedestrian_into_moving"]
"""What a collision was (see the module's docstring for the rules, in order)."""
COLLISION_CLASSES: tuple[CollisionClass, ...] = get_args(CollisionClass)
"""Every class, in the order the rules are tried."""

AT_FAULT_SPEED_MPS = 0.1
"""A contact counts against the cybercar when it was moving towards the other road user
faster than this [m/s] (``cybercar_closing_mps`` of the contact event; its speed, for events
that do not carry it)."""
STANDING_MPS = 0.1
"""A cybercar slower than this at the onset of a contact was standing [m/s]."""
CROSSING = "crossing"
"""The lane type of a pedestrian crossing (a zebra), as the events record it."""


def at_fault(event: Mapping[str, Any]) -> bool:
    """Whether a contact event counts against the cybercar: it drove into the other road
    user, rather than standing or being walked or driven into from the side."""
    closing = event.get("cybercar_closing_mps")
    if closing is None:
        closing = event.get("cybercar_speed_mps")
    return float(closing or 0.0) > AT_FAULT_SPEED_MPS


def classify(event: Mapping[str, Any]) -> CollisionClass:
    """The class of a contact, from the fields of its `collision` event: ``kind``,
    ``cybercar_speed_mps``, ``cybercar_closing_mps``, ``lane_type`` and ``jammed`` (the last
    two may be missing or None)."""
    if at_fault(event):
        return "cybercar_at_fault"
    if event.get("kind") != PEDESTRIAN:
        return "vehicle_into_cybercar"
    if event.get("jammed"):
        return "jammed_pedestrian"
    if event.get("lane_type") == CROSSING:
        return "on_crossing"
    if float(event.get("cybercar_speed_mps") or 0.0) < STANDING_MPS:
        return "pedestrian_into_standing"
    return "pedestrian_into_moving"


def class_counts(events: Iterable[Mapping[str, Any]]) -> dict[str, int]:
    """How many of the contact events fall in each class: every class a key, in the order
    of `COLLISION_CLASSES`."""
    counts: dict[str, int] = dict.fromkeys(COLLISION_CLASSES, 0)
    for event in events:
        counts[classify(event)] += 1
    return counts
