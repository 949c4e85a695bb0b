"""`spurious_reflectors`: reflective objects that are not poles, beside the paths."""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field

from cosim.faults.base import FaultSpec, Reflectors, register_fault
from cosim.geometry import FloatArray
from cosim.messages import PathMessage


@register_fault("spurious_reflectors")
class SpuriousReflectorsFault(FaultSpec):
    """Reflective objects that are not poles (shop signs, a reflective jacket on a bollard)
    beside the cybercars' paths: in the world, not in the database."""

    type: Literal["spurious_reflectors"]
    per_km: float = Field(gt=0.0, le=1000.0)
    """How many per kilometre of path."""
    offset_m: float = Field(2.0, gt=0.0, le=20.0)
    """Distance from the path, on either side at random [m]."""
    diameter_m: float = Field(0.05, gt=0.0, le=2.0)
    """Their width [m] (a pole-sized reflector by default)."""

    def reflectors(self, paths: tuple[PathMessage, ...], rng: np.random.Generator
                   ) -> Reflectors:
        beside = [_beside(path, self.per_km, self.offset_m, rng) for path in paths]
        x = np.concatenate([np.empty(0), *(b[0] for b in beside)])
        y = np.concatenate([np.empty(0), *(b[1] for b in beside)])
        return x, y, np.full(len(x), 0.5 * self.diameter_m)


def _beside(path: PathMessage, per_km: float, offset_m: float, rng: np.random.Generator
            ) -> tuple[FloatArray, FloatArray]:
    """Points at random along a path, `offset_m` to its left or right."""
    n = round(per_km * path.length_m / 1000.0)
    s = np.sort(rng.uniform(0.0, path.length_m, n))
    side = np.where(rng.random(n) < 0.5, -1.0, 1.0)
    x = np.interp(s, path.s_m, path.x_m)
    y = np.interp(s, path.s_m, path.y_m)
    h = np.interp(s, path.s_m, np.unwrap(path.heading_rad))
    return x - side * offset_m * np.sin(h), y + side * offset_m * np.cos(h)
