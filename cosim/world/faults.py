"""Faults injected in the world (the `faults:` of a scenario).

Sensor faults change what a cybercar's sensors report; map faults change which poles
stand in the world, while the cybercars' GIS database keeps the layout as it was planned.
The onboard software is never told: it has to find out from its measurements.
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass

import numpy as np

from cosim.messages import PathMessage
from cosim.scenario import (
    EncoderSlipFault,
    Fault,
    GpsMultipathFault,
    GpsOutageFault,
    GyroStuckFault,
    LadarDropoutFault,
    PolesMissingFault,
    PolesMovedFault,
    ReflectiveJacketsFault,
    SpuriousReflectorsFault,
)
from cosim.world.sensors import sensor_rng
from cosim.world.sensors.gps import OutageZone
from cosim.world.sensors.ladar import TruePoles

Window = tuple[float, float]
"""A time window (start, end) [s]."""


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
        return _within(self.ladar_dropouts_s, t_s)

    def slip(self, x_m: float, y_m: float) -> float:
        """Extra encoder rotation, as a fraction of the distance, at (x, y)."""
        return sum(s for z, s in self.encoder_slips
                   if math.hypot(x_m - z.x_m, y_m - z.y_m) <= z.radius_m)


NO_FAULTS = SensorFaults()
"""A cybercar whose sensors work."""


def _within(windows: tuple[Window, ...], t_s: float) -> bool:
    return any(start <= t_s < end for start, end in windows)


def sensor_faults(faults: list[Fault], cybercar_id: str, seed: int = 0) -> SensorFaults:
    """The sensor faults of one cybercar (those naming it, and those naming none), and the
    reflective jackets its scanner sees (drawn from `seed`)."""
    mine = [f for f in faults if getattr(f, "cybercar", cybercar_id) in (None, cybercar_id)]
    outages: list[Window] = []
    zones: list[OutageZone] = []
    jumps: list[tuple[float, float, float, float]] = []
    dropouts: list[Window] = []
    stuck: list[Window] = []
    slips: list[tuple[OutageZone, float]] = []
    jackets = 0.0
    for f in mine:
        if isinstance(f, GpsOutageFault):
            if f.window is not None:
                outages.append((f.window.start_s, f.window.end_s))
            if f.zone is not None:
                zones.append(OutageZone(f.zone.x_m, f.zone.y_m, f.zone.radius_m))
        elif isinstance(f, GpsMultipathFault):
            a = math.radians(f.direction_deg)
            jumps.append((f.window.start_s, f.window.end_s, f.jump_m * math.cos(a),
                          f.jump_m * math.sin(a)))
        elif isinstance(f, LadarDropoutFault):
            dropouts.append((f.window.start_s, f.window.end_s))
        elif isinstance(f, GyroStuckFault):
            stuck.append((f.window.start_s, f.window.end_s))
        elif isinstance(f, EncoderSlipFault):
            slips.append((OutageZone(f.zone.x_m, f.zone.y_m, f.zone.radius_m), f.slip))
        elif isinstance(f, ReflectiveJacketsFault):
            jackets = max(jackets, f.fraction)
    return SensorFaults(tuple(outages), tuple(zones), tuple(jumps), tuple(dropouts),
                        tuple(stuck), tuple(slips), jackets, seed)


def poles_in_the_world(poles: TruePoles, faults: list[Fault], seed: int,
                       paths: tuple[PathMessage, ...] = ()) -> TruePoles:
    """The reflectors that stand in the world once the map faults are applied: the poles
    (some missing, some moved) and spurious reflectors beside the `paths`.

    Which, and where, is drawn from the scenario seed: the same seed, the same faulty world.
    """
    rng = sensor_rng(seed, "world", "poles")
    x, y, r = poles.x_m.copy(), poles.y_m.copy(), poles.radius_m.copy()
    keep = np.ones(len(x), dtype=bool)
    for f in faults:
        if isinstance(f, PolesMovedFault):
            chosen = rng.permutation(len(x))[:round(f.fraction * len(x))]
            direction = rng.uniform(-math.pi, math.pi, len(chosen))
            x[chosen] += f.distance_m * np.cos(direction)
            y[chosen] += f.distance_m * np.sin(direction)
        elif isinstance(f, PolesMissingFault):
            inside = keep.copy()
            if f.zone is not None:
                inside &= np.hypot(x - f.zone.x_m, y - f.zone.y_m) <= f.zone.radius_m
            standing = np.flatnonzero(inside)
            keep[rng.permutation(standing)[:round(f.fraction * len(standing))]] = False
    x, y, r = x[keep], y[keep], r[keep]
    for f in faults:
        if isinstance(f, SpuriousReflectorsFault):
            for path in paths:
                sx, sy = _beside(path, f.per_km, f.offset_m, rng)
                x, y = np.concatenate([x, sx]), np.concatenate([y, sy])
                r = np.concatenate([r, np.full(len(sx), 0.5 * f.diameter_m)])
    return TruePoles(x, y, r)


def _beside(path: PathMessage, per_km: float, offset_m: float, rng: np.random.Generator
            ) -> tuple[np.ndarray, np.ndarray]:
    """Points at random along a path, `offset_m` to its left or right."""
    n = round(per_km * path.length_m / 1000.0)
    s = np.sort(rng.uniform(0.0, path.length_m, n))
    side = np.where(rng.random(n) < 0.5, -1.0, 1.0)
    x = np.interp(s, path.s_m, path.x_m)
    y = np.interp(s, path.s_m, path.y_m)
    h = np.interp(s, path.s_m, np.unwrap(path.heading_rad))
    return x - side * offset_m * np.sin(h), y + side * offset_m * np.cos(h)
