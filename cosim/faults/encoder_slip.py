"""`encoder_slip`: a wet patch where the driven wheels slip."""

from __future__ import annotations

from dataclasses import replace
from typing import Literal

from pydantic import Field

from cosim.faults.base import CybercarFault, OutageZone, SensorFaults, register_fault
from cosim.spec import Zone


@register_fault("encoder_slip")
class EncoderSlipFault(CybercarFault):
    """On a wet patch the driven wheels slip: the encoder counts more than the distance
    travelled."""

    type: Literal["encoder_slip"]
    zone: Zone
    """Where."""
    slip: float = Field(gt=0.0, le=1.0)
    """Extra rotation as a fraction of the distance travelled (0.1: 10 % more counts)."""

    def on_sensors(self, faults: SensorFaults) -> SensorFaults:
        patch = (OutageZone.of(self.zone), self.slip)
        return replace(faults, encoder_slips=(*faults.encoder_slips, patch))
