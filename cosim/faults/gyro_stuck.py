"""`gyro_stuck`: the gyro repeats its last reading during a time window."""

from __future__ import annotations

from dataclasses import replace
from typing import Literal

from cosim.faults.base import CybercarFault, SensorFaults, register_fault
from cosim.spec import TimeWindow


@register_fault("gyro_stuck")
class GyroStuckFault(CybercarFault):
    """From a time on, the gyro repeats its last reading."""

    type: Literal["gyro_stuck"]
    window: TimeWindow
    """When [s] (`end_s` beyond the run for a gyro that never recovers)."""

    def on_sensors(self, faults: SensorFaults) -> SensorFaults:
        window = (self.window.start_s, self.window.end_s)
        return replace(faults, gyro_stuck_s=(*faults.gyro_stuck_s, window))
