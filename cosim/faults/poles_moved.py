"""`poles_moved`: poles that stand away from where the database puts them."""

from __future__ import annotations

import math
from typing import ClassVar, Literal

import numpy as np
from pydantic import Field

from cosim.faults.base import FaultSpec, LayoutPoles, register_fault


@register_fault("poles_moved")
class PolesMovedFault(FaultSpec):
    """Poles that stand away from where the database puts them."""

    needs_poles: ClassVar[bool] = True
    type: Literal["poles_moved"]
    fraction: float = Field(gt=0.0, le=1.0)
    """Fraction of the poles, drawn at random from the scenario seed."""
    distance_m: float = Field(gt=0.0, le=50.0)
    """How far each of them stands from its database position, in a random direction [m]."""

    def on_layout(self, poles: LayoutPoles, rng: np.random.Generator) -> None:
        n = len(poles.x_m)
        chosen = rng.permutation(n)[:round(self.fraction * n)]
        direction = rng.uniform(-math.pi, math.pi, len(chosen))
        poles.x_m[chosen] += self.distance_m * np.cos(direction)
        poles.y_m[chosen] += self.distance_m * np.sin(direction)
