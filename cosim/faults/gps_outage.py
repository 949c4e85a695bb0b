"""`gps_outage`: no GPS fix during a time window, or inside a zone."""

from __future__ import annotations

from dataclasses import replace
from typing import Literal, Self

from pydantic import model_validator

from cosim.faults.base import CybercarFault, OutageZone, SensorFaults, register_fault
from cosim.spec import TimeWindow, Zone


@register_fault("gps_outage")
class GpsOutageFault(CybercarFault):
    """No GPS fix during a time window, or inside a zone (an urban canyon)."""

    type: Literal["gps_outage"]
    window: TimeWindow | None = None
    """When [s]."""
    zone: Zone | None = None
    """Where."""

    @model_validator(mode="after")
    def _when_or_where(self) -> Self:
        if (self.window is None) == (self.zone is None):
            raise ValueError("give either window or zone")
        return self

    def on_sensors(self, faults: SensorFaults) -> SensorFaults:
        if self.window is not None:
            window = (self.window.start_s, self.window.end_s)
            return replace(faults, gps_outages_s=(*faults.gps_outages_s, window))
        assert self.zone is not None
        zones = (*faults.gps_outage_zones, OutageZone.of(self.zone))
        return replace(faults, gps_outage_zones=zones)
