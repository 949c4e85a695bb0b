"""The ultrasonic proximity ring: short-range echoes all around the body, 10 Hz.

The LADAR of the emulated vehicle looks ahead only: whatever stands beside or behind the
body is out of its sight. Low-speed automated shuttles carry a ring of ultrasonic
transducers for that blind zone, and so does the cybercar here (a design addition to the
2002 vehicle): three on the front bumper, three on each side and three on the rear bumper.

Each transducer reports the distance to the nearest surface in its cone (a fan of rays over
the true scene: persons, vehicles, poles, other cybercars), with Gaussian noise; nothing
nearer than its blind distance is resolved, and nothing beyond its range is reported.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from cosim.geometry import FloatArray
from cosim.messages import ProximityReading
from cosim.world.physics import VehicleParams
from cosim.world.raycast import cast_near_at
from cosim.world.sensors.ladar import ScanScene

GROUPS = ("front", "left", "right", "rear")
"""Which way a transducer faces, in the order of the layout."""


@dataclass(frozen=True, slots=True)
class Transducer:
    """One transducer on the body, in the vehicle frame (origin M, x forward, y left)."""

    group: str
    x_m: float
    y_m: float
    boresight_rad: float


@dataclass(frozen=True, slots=True)
class ProximityParams:
    """Cone, range and errors of every transducer of the ring (built by `cosim.compile`
    from the scenario's `ProximitySpec`; `blind_m` and `rays` are not scenario fields)."""

    max_range_m: float
    """Farthest echo reported [m]."""
    half_angle_rad: float
    """Half the opening of a transducer's cone [rad]."""
    noise_m: float
    """Standard deviation of the range noise [m]."""
    blind_m: float = 0.15
    """Nearer echoes read as this distance [m]."""
    rays: int = 7
    """Rays cast over a cone."""


def ring_layout(params: VehicleParams) -> tuple[Transducer, ...]:
    """Where the twelve transducers sit on a body of these dimensions."""
    front, rear = params.rear_axle_to_front_m, -params.rear_overhang_m
    half = 0.5 * params.width_m
    corner = max(half - 0.1, 0.0)
    inset = min(0.4, 0.25 * (front - rear))
    side_x = (rear + inset, 0.5 * (front + rear), front - inset)
    tilt = math.radians(35.0)
    out = [Transducer("front", front, y, a) for y, a in ((corner, tilt), (0.0, 0.0),
                                                         (-corner, -tilt))]
    out += [Transducer("left", x, half, 0.5 * math.pi) for x in side_x]
    out += [Transducer("right", x, -half, -0.5 * math.pi) for x in side_x]
    out += [Transducer("rear", rear, y, a) for y, a in ((corner, math.pi - tilt),
                                                        (0.0, math.pi),
                                                        (-corner, tilt - math.pi))]
    return tuple(out)


class ProximityRing:
    """The ring of ultrasonic transducers of one body, with its own random generator."""

    def __init__(self, layout: tuple[Transducer, ...], params: ProximityParams,
                 rng: np.random.Generator) -> None:
        self.layout = layout
        self.params = params
        self._rng = rng
        fan = np.linspace(-params.half_angle_rad, params.half_angle_rad, params.rays)
        # every ray of every transducer, in the vehicle frame: origin and direction
        self._ray_x: FloatArray = np.repeat([t.x_m for t in layout], params.rays)
        self._ray_y: FloatArray = np.repeat([t.y_m for t in layout], params.rays)
        self._ray_angle: FloatArray = (np.repeat([t.boresight_rad for t in layout],
                                                 params.rays) + np.tile(fan, len(layout)))
        # nothing farther than this from M can echo
        self._reach_m = params.max_range_m + max(
            (math.hypot(t.x_m, t.y_m) for t in layout), default=0.0)

    def ray_geometry(self) -> tuple[float, FloatArray, FloatArray, FloatArray]:
        """The rays it casts, in the vehicle frame: how far from M anything can echo [m],
        then each ray's origin x, y [m] and direction [rad] (the arguments of
        `cast_near_at` after the pose)."""
        return self._reach_m, self._ray_x, self._ray_y, self._ray_angle

    def read(self, t_s: float, x_m: float, y_m: float, heading_rad: float,
             scene: ScanScene) -> ProximityReading:
        """One reading of every transducer for a body at pose (x, y, heading) of M."""
        p = self.params
        hits, _ = cast_near_at(x_m, y_m, heading_rad, self._reach_m, self._ray_x, self._ray_y,
                               self._ray_angle, scene.scene, p.max_range_m)
        # one draw per transducer and reading, echo or not: the stream does not depend on
        # what is around
        noise = self._rng.standard_normal(len(self.layout))
        noisy = _echoes(hits, p.rays, noise, p.noise_m, p.blind_m, p.max_range_m)
        return ProximityReading(t_s, noisy)


@njit(cache=True, nogil=True)
def _echoes(hits: FloatArray, rays: int, noise: FloatArray, noise_m: float, blind_m: float,
            max_range_m: float) -> FloatArray:
    """What each transducer reports of its rays' hits (NaN: no hit): the nearest hit, with
    its noise, within the blind distance and the range; NaN when none came back."""
    out = np.full(noise.shape[0], np.nan)
    for t in range(noise.shape[0]):
        nearest = np.nan
        for k in range(t * rays, (t + 1) * rays):
            if not math.isnan(hits[k]) and (math.isnan(nearest) or hits[k] < nearest):
                nearest = hits[k]
        if not math.isnan(nearest):
            out[t] = min(max(nearest + noise_m * noise[t], blind_m), max_range_m)
    return out
