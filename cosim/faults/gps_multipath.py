"""`gps_multipath`: every fix of a time window off by a fixed jump."""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Literal

from pydantic import Field

from cosim.faults.base import CybercarFault, SensorFaults, register_fault
from cosim.spec import TimeWindow


@register_fault("gps_multipath")
class GpsMultipathFault(CybercarFault):
    """During a time window every fix is off by a fixed jump (a reflected signal)."""

    type: Literal["gps_multipath"]
    window: TimeWindow
    """When [s]."""
    jump_m: float = Field(gt=0.0, le=1000.0)
    """Size of the jump [m]."""
    direction_deg: float = Field(0.0, ge=-360.0, le=360.0)
    """Direction of the jump, counter-clockwise from east [deg]."""

    def on_sensors(self, faults: SensorFaults) -> SensorFaults:
        a = math.radians(self.direction_deg)
        jump = (self.window.start_s, self.window.end_s, self.jump_m * math.cos(a),
                self.jump_m * math.sin(a))
        return replace(faults, gps_jumps=(*faults.gps_jumps, jump))
