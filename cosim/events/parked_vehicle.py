"""`parked_vehicle`: a car parked beside the cybercar's path."""

from __future__ import annotations

import math
from typing import Literal

from pydantic import Field

from cosim.events.actor import Actor, path_frame
from cosim.events.base import PARKED_CLEARANCE_M, EventSpec, register_event
from cosim.messages import PathMessage


@register_event("parked_vehicle")
class ParkedVehicleEvent(EventSpec):
    """A car parked beside the cybercar's path (present for the whole run)."""

    type: Literal["parked_vehicle"]
    side: Literal["near", "far"] = "near"
    """Which side of the path: `near` right, `far` left."""
    lateral_offset_m: float | None = Field(None, ge=0.0, le=20.0)
    """Distance of its centre from the path [m]; default: parked 0.5 m clear of the
    cybercar's width."""
    length_m: float = Field(4.5, gt=0.5, le=20.0)
    """Length [m]."""
    width_m: float = Field(1.8, gt=0.3, le=4.0)
    """Width [m]."""

    def actors(self, name: str, path: PathMessage, cybercar_width_m: float) -> list[Actor]:
        frame = path_frame(path, self.at_path_distance_m)
        sigma = -1.0 if self.side == "near" else 1.0
        offset = self.lateral_offset_m
        if offset is None:
            offset = 0.5 * cybercar_width_m + PARKED_CLEARANCE_M + 0.5 * self.width_m
        x, y = frame.at(0.0, sigma * offset)
        return [Actor(name, "vehicle", self.length_m, self.width_m, self.cybercar, x, y,
                      math.atan2(frame.uy, frame.ux))]
