"""`stopped_vehicle`: a car standing on the cybercar's path."""

from __future__ import annotations

import math
from typing import Literal

from pydantic import Field

from cosim.events.actor import Actor, path_frame
from cosim.events.base import EventSpec, register_event
from cosim.messages import PathMessage


@register_event("stopped_vehicle")
class StoppedVehicleEvent(EventSpec):
    """A car standing on the cybercar's path (broken down, delivering)."""

    type: Literal["stopped_vehicle"]
    lateral_offset_m: float = Field(0.0, ge=-10.0, le=10.0)
    """Offset of its centre from the path, left positive [m]."""
    length_m: float = Field(4.5, gt=0.5, le=20.0)
    """Length [m]."""
    width_m: float = Field(1.8, gt=0.3, le=4.0)
    """Width [m]."""

    def actors(self, name: str, path: PathMessage, cybercar_width_m: float) -> list[Actor]:
        frame = path_frame(path, self.at_path_distance_m)
        x, y = frame.at(0.0, self.lateral_offset_m)
        return [Actor(name, "vehicle", self.length_m, self.width_m, self.cybercar, x, y,
                      math.atan2(frame.uy, frame.ux))]
