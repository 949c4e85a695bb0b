"""`ladar_dropout`: no scan during a time window."""

from __future__ import annotations

from dataclasses import replace
from typing import Literal

from cosim.faults.base import CybercarFault, SensorFaults, register_fault
from cosim.spec import TimeWindow


@register_fault("ladar_dropout")
class LadarDropoutFault(CybercarFault):
    """The laser scanner delivers no scan during a time window."""

    type: Literal["ladar_dropout"]
    window: TimeWindow
    """When [s]."""

    def on_sensors(self, faults: SensorFaults) -> SensorFaults:
        window = (self.window.start_s, self.window.end_s)
        return replace(faults, ladar_dropouts_s=(*faults.ladar_dropouts_s, window))
