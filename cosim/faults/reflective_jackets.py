"""`reflective_jackets`: pedestrians whose jackets the scanner takes for poles."""

from __future__ import annotations

from dataclasses import replace
from typing import Literal

from pydantic import Field

from cosim.faults.base import FaultSpec, SensorFaults, register_fault


@register_fault("reflective_jackets")
class ReflectiveJacketsFault(FaultSpec):
    """Pedestrians in reflective jackets: moving reflectors that the scanner cannot tell
    from poles by their return."""

    type: Literal["reflective_jackets"]
    fraction: float = Field(gt=0.0, le=1.0)
    """Fraction of the pedestrians who wear one (drawn per pedestrian from the seed)."""

    def on_sensors(self, faults: SensorFaults) -> SensorFaults:
        return replace(faults, jacket_fraction=max(faults.jacket_fraction, self.fraction))
