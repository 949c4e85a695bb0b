"""The laser scanner (IBEO class): a ray caster over the true scene, 10 Hz.

Beams every `step` over the field of view, centred on the vehicle's forward axis, from a
scanner mounted `mount_x_m` ahead of M. Each beam returns the distance to the first surface
it meets (poles, pedestrians, vehicles, other cybercars: whatever comes first occludes the
rest), with Gaussian range noise and the scanner's range quantisation, and a reflectivity
flag. Nothing limits the detection range of a pole but geometry: a 5 cm pole falls between
two 0.25 deg beams beyond about 11.5 m, as on the real scanner.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from numpy.typing import NDArray

from cosim.geometry import FloatArray
from cosim.messages import BoolArray, LadarScan
from cosim.world.raycast import NO_HIT, Scene, cast_fan_at
from cosim.world.road_users import RoadUsers


@dataclass(frozen=True, slots=True)
class LadarParams:
    """Scanner geometry and errors (built by `cosim.compile` from the scenario's
    `LadarSpec`)."""

    fov_rad: float
    """Field of view, centred ahead [rad]."""
    step_rad: float
    """Angular step between beams [rad]."""
    max_range_m: float
    """Largest range reported [m]."""
    range_noise_m: float
    """Standard deviation of the range noise [m] (+-5 cm class at 2.5 sigma)."""
    range_resolution_m: float
    """Range quantisation step [m]."""
    mount_x_m: float
    """Scanner position ahead of M [m]."""
    mount_y_m: float
    """Scanner position left of M [m]."""

    @property
    def beam_count(self) -> int:
        """Beams per scan (both ends of the field of view included)."""
        return round(self.fov_rad / self.step_rad) + 1


@dataclass(frozen=True, slots=True, eq=False)
class TruePoles:
    """The reflective poles as they stand in the world (net frame)."""

    x_m: FloatArray
    y_m: FloatArray
    radius_m: FloatArray


@dataclass(frozen=True, slots=True, eq=False)
class ScanScene:
    """A scene around one scanner with, per object, whether its surface is reflective."""

    scene: Scene
    reflective: BoolArray


def build_scene(x_m: float, y_m: float, radius_m: float, poles: TruePoles,
                users: RoadUsers, reflective_persons: BoolArray | None = None) -> ScanScene:
    """The objects within `radius_m` of (x, y): poles, persons (circles), vehicles (sides).

    Object indices run over the poles kept, then the persons, then the vehicles. Poles are
    reflective, and the persons flagged in `reflective_persons` (reflective jackets).
    """
    (circle_x, circle_y, circle_r, circle_owner, ax, ay, bx, by, segment_owner,
     n_poles) = _scene_kernel(poles.x_m, poles.y_m, poles.radius_m, x_m, y_m,
                              radius_m * radius_m, users.person_x_m, users.person_y_m,
                              users.person_radius_m, users.vehicle_x_m, users.vehicle_y_m,
                              users.vehicle_heading_rad, users.vehicle_length_m,
                              users.vehicle_width_m)
    scene = Scene(circle_x, circle_y, circle_r, circle_owner, ax, ay, bx, by, segment_owner)
    n_persons = len(users.person_ids)
    reflective = np.zeros(n_poles + n_persons + len(users.vehicle_ids), dtype=bool)
    reflective[:n_poles] = True
    if reflective_persons is not None:
        reflective[n_poles:n_poles + n_persons] = reflective_persons
    return ScanScene(scene, reflective)


@njit(cache=True, nogil=True)
def _scene_kernel(pole_x: FloatArray, pole_y: FloatArray, pole_r: FloatArray, cx: float,
                  cy: float, radius2: float, person_x: FloatArray, person_y: FloatArray,
                  person_r: FloatArray, vehicle_x: FloatArray, vehicle_y: FloatArray,
                  vehicle_heading: FloatArray, vehicle_length: FloatArray,
                  vehicle_width: FloatArray
                  ) -> tuple[FloatArray, FloatArray, FloatArray, NDArray[np.int64], FloatArray,
                             FloatArray, FloatArray, FloatArray, NDArray[np.int64], int]:
    """`build_scene`'s primitives in one call: the circles (the poles within
    sqrt(radius2) of (cx, cy), then the persons), their owners, the vehicles' sides, and
    how many poles were kept."""
    near = _near(pole_x, pole_y, cx, cy, radius2)
    n_poles = 0
    for i in range(near.shape[0]):
        n_poles += near[i]
    n_persons = person_x.shape[0]
    n = n_poles + n_persons
    circle_x, circle_y, circle_r = np.empty(n), np.empty(n), np.empty(n)
    k = 0
    for i in range(near.shape[0]):
        if near[i]:
            circle_x[k], circle_y[k], circle_r[k] = pole_x[i], pole_y[i], pole_r[i]
            k += 1
    for i in range(n_persons):
        circle_x[k], circle_y[k], circle_r[k] = person_x[i], person_y[i], person_r[i]
        k += 1
    m = vehicle_heading.shape[0]
    c, s = np.empty(m), np.empty(m)
    for i in range(m):
        c[i], s[i] = math.cos(vehicle_heading[i]), math.sin(vehicle_heading[i])
    ax, ay, bx, by, owner = _vehicle_sides(vehicle_x, vehicle_y, c, s, vehicle_length,
                                           vehicle_width, n)
    return (circle_x, circle_y, circle_r, np.arange(n), ax, ay, bx, by, owner, n_poles)


@njit(cache=True, nogil=True)
def _near(x: FloatArray, y: FloatArray, cx: float, cy: float, radius2: float
          ) -> BoolArray:
    """Which points (x, y) lie within sqrt(radius2) of (cx, cy)."""
    out = np.empty(x.shape[0], dtype=np.bool_)
    for i in range(x.shape[0]):
        out[i] = (x[i] - cx) ** 2 + (y[i] - cy) ** 2 <= radius2
    return out


@njit(cache=True, nogil=True)
def _vehicle_sides(x: FloatArray, y: FloatArray, c: FloatArray, s: FloatArray,
                   length: FloatArray, width: FloatArray, first_owner: int
                   ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray,
                              NDArray[np.int64]]:
    """The four sides of each vehicle's rectangle (heading cosine c, sine s), corner k to
    corner k + 1 of `cosim.geometry.rectangle_corners`, owned by first_owner + vehicle."""
    n = x.shape[0]
    ax, ay = np.empty(4 * n), np.empty(4 * n)
    bx, by = np.empty(4 * n), np.empty(4 * n)
    owner = np.empty(4 * n, dtype=np.int64)
    along = (1.0, 1.0, -1.0, -1.0)
    across = (-1.0, 1.0, 1.0, -1.0)
    for i in range(n):
        hl, hw = 0.5 * length[i], 0.5 * width[i]
        ux, uy, vx, vy = c[i] * hl, s[i] * hl, -s[i] * hw, c[i] * hw
        for k in range(4):
            j = (k + 1) % 4
            ax[4 * i + k] = x[i] + ux * along[k] + vx * across[k]
            ay[4 * i + k] = y[i] + uy * along[k] + vy * across[k]
            bx[4 * i + k] = x[i] + ux * along[j] + vx * across[j]
            by[4 * i + k] = y[i] + uy * along[j] + vy * across[j]
            owner[4 * i + k] = first_owner + i
    return ax, ay, bx, by, owner


class Ladar:
    """A 2-D laser scanner with its own random generator."""

    def __init__(self, params: LadarParams, rng: np.random.Generator) -> None:
        self.params = params
        self._rng = rng
        n = params.beam_count
        self._bearings: FloatArray = -0.5 * params.fov_rad + params.step_rad * np.arange(
            n, dtype=np.float64)

    def origin(self, x_m: float, y_m: float, heading_rad: float) -> tuple[float, float]:
        """Scanner position in the net frame for a vehicle pose at M."""
        p = self.params
        c, s = math.cos(heading_rad), math.sin(heading_rad)
        return x_m + c * p.mount_x_m - s * p.mount_y_m, y_m + s * p.mount_x_m + c * p.mount_y_m

    def scan(self, t_s: float, x_m: float, y_m: float, heading_rad: float,
             scene: ScanScene) -> LadarScan:
        """One scan from a vehicle at pose (x, y, heading) of M."""
        p = self.params
        ox, oy = self.origin(x_m, y_m, heading_rad)
        ranges, owner = cast_fan_at(ox, oy, heading_rad, self._bearings, p.step_rad,
                                    scene.scene, p.max_range_m)
        noise = self._rng.standard_normal(len(ranges))
        noisy = np.empty(len(ranges))
        reflective: NDArray[np.bool_] = np.zeros(len(ranges), dtype=bool)
        _measure(ranges, owner, noise, p.range_noise_m, p.max_range_m, p.range_resolution_m,
                 scene.reflective, noisy, reflective)
        return LadarScan(t_s, float(self._bearings[0]), p.step_rad, noisy, reflective)


@njit(cache=True, nogil=True)
def _measure(ranges: FloatArray, owner: NDArray[np.int64], noise: FloatArray, noise_m: float,
             max_range_m: float, resolution_m: float, reflective_owner: BoolArray,
             out: FloatArray, reflective: BoolArray) -> None:
    """What the scanner reports of the true ranges: noise, clipping, quantisation; NaN
    where no beam came back; whether the surface met is reflective."""
    for k in range(ranges.shape[0]):
        if owner[k] == NO_HIT:
            out[k] = math.nan
            continue
        r = min(max(ranges[k] + noise_m * noise[k], 0.0), max_range_m)
        if resolution_m > 0.0:
            r = resolution_m * np.round(r / resolution_m)
        out[k] = r
        reflective[k] = reflective_owner[owner[k]]
