"""What a fault kind is, and what it can act on.

A kind is a `FaultSpec` registered with `register_fault`; it acts by overriding one or more of
its hooks, each of which the world calls for every fault of the scenario, in the scenario's
order (`cosim.world.faults`):

- `on_sensors`: what the sensors of a cybercar it `concerns` suffer (`SensorFaults`);
- `on_layout`: the layout's poles it moves or removes from the world (`LayoutPoles`);
- `reflectors`: reflectors it adds to the world beside the cybercars' paths.

The onboard software is never told: it has to find out from its measurements (the wall
test keeps it from importing this package).
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from cosim.geometry import FloatArray
from cosim.messages import BoolArray, PathMessage
from cosim.registry import Kind, Registry
from cosim.spec import Zone

Window = tuple[float, float]
"""A time window (start, end) [s]."""


@dataclass(frozen=True, slots=True)
class OutageZone:
    """A disc where a sensor fails: no GPS fix (urban canyon, covered street), a wet patch
    [m]."""

    x_m: float
    y_m: float
    radius_m: float

    @classmethod
    def of(cls, zone: Zone) -> OutageZone:
        """The disc of a scenario's zone."""
        return cls(zone.x_m, zone.y_m, zone.radius_m)


@dataclass(frozen=True, slots=True)
class SensorFaults:
    """What the sensors of one cybercar suffer."""

    gps_outages_s: tuple[Window, ...] = ()
    gps_outage_zones: tuple[OutageZone, ...] = ()
    gps_jumps: tuple[tuple[float, float, float, float], ...] = ()
    """Multipath windows: (start [s], end [s], jump east [m], jump north [m])."""
    ladar_dropouts_s: tuple[Window, ...] = ()
    gyro_stuck_s: tuple[Window, ...] = ()
    encoder_slips: tuple[tuple[OutageZone, float], ...] = ()
    """Wet patches: (zone, slip fraction)."""
    jacket_fraction: float = 0.0
    """Fraction of the pedestrians in reflective jackets."""
    jacket_seed: int = 0
    """Scenario seed, which decides who wears one."""

    def wears_jacket(self, person_id: str) -> bool:
        """Whether a pedestrian's jacket is reflective (the same answer for every cybercar
        and every run of the seed)."""
        if self.jacket_fraction <= 0.0:
            return False
        draw = zlib.crc32(f"{self.jacket_seed}:{person_id}".encode()) / 2**32
        return draw < self.jacket_fraction

    def ladar_out(self, t_s: float) -> bool:
        """The scanner delivers nothing at `t_s`."""
        return any(start <= t_s < end for start, end in self.ladar_dropouts_s)

    def slip(self, x_m: float, y_m: float) -> float:
        """Extra encoder rotation, as a fraction of the distance, at (x, y)."""
        return sum(s for z, s in self.encoder_slips
                   if math.hypot(x_m - z.x_m, y_m - z.y_m) <= z.radius_m)


NO_FAULTS = SensorFaults()
"""A cybercar whose sensors work."""


@dataclass(slots=True, eq=False)
class LayoutPoles:
    """The poles of the layout while the map faults are applied (net frame), edited in place.

    Attributes:
        x_m, y_m: where each pole stands [m].
        radius_m: its radius [m].
        standing: whether it stands in the world at all.
    """

    x_m: FloatArray
    y_m: FloatArray
    radius_m: FloatArray
    standing: BoolArray


Reflectors = tuple[FloatArray, FloatArray, FloatArray]
"""Reflectors added to the world: x [m], y [m], radius [m]."""

NO_REFLECTORS: Reflectors = (np.empty(0), np.empty(0), np.empty(0))


class FaultSpec(Kind):
    """Base of every fault kind: by default a fault concerns every cybercar and does
    nothing; a kind overrides the hooks of what it acts on."""

    needs_poles: ClassVar[bool] = False
    """The fault acts on the scenario's pole layout, which a scenario that lists it must
    have."""

    def concerns(self, cybercar_id: str) -> bool:
        """Whether the fault acts on the sensors of this cybercar."""
        return True

    def on_sensors(self, faults: SensorFaults) -> SensorFaults:
        """What the sensors of a cybercar it concerns suffer, given what they suffer from
        the faults before it."""
        return faults

    def on_layout(self, poles: LayoutPoles, rng: np.random.Generator) -> None:
        """Move or remove poles of the layout, drawing from the world's generator."""

    def reflectors(self, paths: tuple[PathMessage, ...], rng: np.random.Generator
                   ) -> Reflectors:
        """Reflectors that stand in the world beside the cybercars' `paths`, drawn from the
        world's generator (after every fault's `on_layout`)."""
        return NO_REFLECTORS


class CybercarFault(FaultSpec):
    """Base of a sensor fault of one cybercar, or of all."""

    cybercar: str | None = None
    """The cybercar whose sensor fails (every cybercar when omitted)."""

    def concerns(self, cybercar_id: str) -> bool:
        return self.cybercar in (None, cybercar_id)


FAULTS: Registry[FaultSpec] = Registry(FaultSpec, "fault")
"""The fault kinds a scenario can list, by name."""

register_fault = FAULTS.register
"""Decorator registering a `FaultSpec` kind: `@register_fault("gps_outage")`."""
