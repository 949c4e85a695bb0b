"""`poles_missing`: poles of the layout that do not stand in the world."""

from __future__ import annotations

from typing import ClassVar, Literal

import numpy as np
from pydantic import Field

from cosim.faults.base import FaultSpec, LayoutPoles, register_fault
from cosim.spec import Zone


@register_fault("poles_missing")
class PolesMissingFault(FaultSpec):
    """Poles of the layout that do not stand in the world (the database still has them):
    knocked down at random, or all those of a street under road works."""

    needs_poles: ClassVar[bool] = True
    type: Literal["poles_missing"]
    fraction: float = Field(1.0, gt=0.0, le=1.0)
    """Fraction of the poles, drawn at random from the scenario seed."""
    zone: Zone | None = None
    """Only the poles inside this zone (everywhere when omitted)."""

    def on_layout(self, poles: LayoutPoles, rng: np.random.Generator) -> None:
        inside = poles.standing.copy()
        if self.zone is not None:
            inside &= (np.hypot(poles.x_m - self.zone.x_m, poles.y_m - self.zone.y_m)
                       <= self.zone.radius_m)
        standing = np.flatnonzero(inside)
        poles.standing[rng.permutation(standing)[:round(self.fraction * len(standing))]] = False
