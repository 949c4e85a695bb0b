"""`pedestrian_along_path`: a pedestrian walking along the cybercar's lane."""

from __future__ import annotations

import math
from typing import Literal

from pydantic import Field

from cosim.events.actor import Actor, path_frame
from cosim.events.base import ADULT_DIAMETER_M, EventSpec, TimeTrigger, Trigger, register_event
from cosim.messages import PathMessage


@register_event("pedestrian_along_path")
class PedestrianAlongPathEvent(EventSpec):
    """A pedestrian walking along the cybercar's lane, ahead of it."""

    type: Literal["pedestrian_along_path"]
    speed_mps: float = Field(1.2, ge=0.0, le=10.0)
    """Walking speed [m/s] (0: standing on the lane)."""
    lateral_offset_m: float = Field(0.0, ge=-10.0, le=10.0)
    """Offset from the path, left positive [m]."""
    direction: Literal["same", "opposite"] = "same"
    """Walking with the cybercar's direction of travel, or towards it."""
    trigger: Trigger = TimeTrigger(time_s=0.0)
    """When it starts walking (it stands there before)."""

    def actors(self, name: str, path: PathMessage, cybercar_width_m: float) -> list[Actor]:
        frame = path_frame(path, self.at_path_distance_m)
        x, y = frame.at(0.0, self.lateral_offset_m)
        heading = math.atan2(frame.uy, frame.ux)
        if self.direction == "opposite":
            heading += math.pi
        remaining = (path.length_m - self.at_path_distance_m if self.direction == "same"
                     else self.at_path_distance_m)
        trigger_s, trigger_tta = self.trigger.times()
        return [Actor(name, "person", ADULT_DIAMETER_M, ADULT_DIAMETER_M, self.cybercar, x, y,
                      heading, self.speed_mps, max(remaining, 0.0), trigger_s, trigger_tta,
                      self.at_path_distance_m)]
