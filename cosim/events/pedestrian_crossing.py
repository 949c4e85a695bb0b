"""`pedestrian_crossing`: a pedestrian crossing the cybercar's path (Euro NCAP style).

At a path distance s the path has a position P, a tangent u and a normal n to its left. A
pedestrian that would be struck at `overlap` of the cybercar's width W from its entry side
stands, when struck, at P + l n with l = sigma (W/2 - overlap W), where sigma = -1 for the
near side (entering from the right) and +1 for the far side; it walks along -sigma n.
"""

from __future__ import annotations

import math
from typing import Literal

from pydantic import Field

from cosim.events.actor import Actor, path_frame
from cosim.events.base import (
    ADULT_DIAMETER_M,
    CHILD_DIAMETER_M,
    PARKED_CLEARANCE_M,
    EventSpec,
    TimeToArrivalTrigger,
    Trigger,
    register_event,
)
from cosim.messages import PathMessage

CAR_GAP_M = 1.0
"""Gap between two parked cars [m]."""


@register_event("pedestrian_crossing")
class PedestrianCrossingEvent(EventSpec):
    """A pedestrian crossing the cybercar's path (Euro NCAP style): it waits at the kerb and
    starts walking on its trigger, on a course that meets the cybercar at `overlap` of its
    width if neither reacted."""

    type: Literal["pedestrian_crossing"]
    side: Literal["near", "far"] = "near"
    """`near`: from the right of the cybercar (the kerb side); `far`: from its left."""
    speed_mps: float = Field(1.39, gt=0.0, le=10.0)
    """Walking speed [m/s] (1.39 = 5 km/h, 2.22 = 8 km/h)."""
    overlap: float = Field(0.5, ge=0.0, le=1.0)
    """Where it would be struck, as a fraction of the cybercar's width from its entry side."""
    trigger: Trigger = TimeToArrivalTrigger(time_to_arrival_s=4.0)
    """When it starts walking."""
    occluded_by_parked: bool = False
    """Two parked cars stand beside the path before the crossing point, and the pedestrian
    starts just behind them."""
    pedestrian: Literal["adult", "child"] = "adult"
    """Size: adult (0.48 m) or child (0.35 m)."""
    start_distance_m: float | None = Field(None, gt=0.0, le=100.0)
    """Distance walked from its start to the point where it would be struck [m]; default:
    speed x trigger time to arrival (a collision course), or just behind the parked cars."""

    def actors(self, name: str, path: PathMessage, cybercar_width_m: float) -> list[Actor]:
        sigma = -1.0 if self.side == "near" else 1.0
        frame = path_frame(path, self.at_path_distance_m)
        diameter = CHILD_DIAMETER_M if self.pedestrian == "child" else ADULT_DIAMETER_M
        impact = sigma * (0.5 * cybercar_width_m - self.overlap * cybercar_width_m)
        actors: list[Actor] = []
        distance = self.start_distance_m
        trigger_s, trigger_tta = self.trigger.times()
        if self.occluded_by_parked:
            car_w, car_l = 1.8, 4.5
            lateral = sigma * (0.5 * cybercar_width_m + PARKED_CLEARANCE_M + 0.5 * car_w)
            for k in range(2):
                along = -0.5 - 0.5 * car_l - k * (car_l + CAR_GAP_M)
                x, y = frame.at(along, lateral)
                actors.append(Actor(f"{name}.parked{k}", "vehicle", car_l, car_w,
                                    self.cybercar, x, y, math.atan2(frame.uy, frame.ux)))
            if distance is None:
                outer = abs(lateral) + 0.5 * car_w + 0.5 * diameter + 0.2
                distance = outer - sigma * impact
                if "trigger" not in self.model_fields_set:
                    trigger_s, trigger_tta = None, distance / self.speed_mps
        if distance is None:
            distance = self.speed_mps * (trigger_tta if trigger_tta is not None else 3.0)
        walk_heading = math.atan2(-sigma * frame.normal[1], -sigma * frame.normal[0])
        x, y = frame.at(0.0, impact + sigma * distance)
        actors.append(Actor(name, "person", diameter, diameter, self.cybercar, x, y,
                            walk_heading, self.speed_mps, distance + cybercar_width_m + 3.0,
                            trigger_s, trigger_tta, self.at_path_distance_m))
        return actors
