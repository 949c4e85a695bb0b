"""Anticollision (10 Hz): the speed the obstacles on the path allow.

The corridor is the path ahead of the vehicle's front bumper, as wide as the vehicle plus a
margin each side, up to the scanner's range (the vehicle's body is its
`cosim.footprints.Outline`, by which the live contacts and the safety metrics place its
footprint too). What is in it now is read from the scan's points themselves (the exact near
face of a parked car, say); what is about to enter it
from the tracks of moving obstacles, continued at their estimated velocity for a few
seconds (a pedestrian about to step onto the lane counts before it is on it). For a
standing vehicle the corridor starts at its rear bumper, and the tracks that have gone out
of sight beside it count too: anything beside it is at gap zero, and it stands until that
has gone. A vehicle that had to stop moves off again only once
the corridor has stayed clear for `restart_delay_s`. The ultrasonic proximity ring guards the
scanner's blind zone beside the vehicle: a stopped vehicle does not move off while it reads
an echo within `proximity_hold_m` ahead or beside, and a moving one stops when an echo ahead
comes within `proximity_stop_m`. For the nearest of these, at a gap d from
the front bumper, the allowed speed follows the stopping-distance law

    v t_r + v^2 / (2 a) = d - d_min   ->   v = sqrt((a t_r)^2 + 2 a (d - d_min)) - a t_r

with reaction time t_r, planned braking a and minimum distance d_min: the allowed speed
falls as the obstacle nears, and the vehicle drives on when the corridor clears (the speed
loop's acceleration limit makes the restart gentle). At 30 Hz the controller brakes with the
constant deceleration that stops the vehicle d_min short of the obstacle,

    a_req = v^2 / (2 (d - d_min - v t_r)),

as soon as it exceeds half the planned braking, so the stop lands where it should; when
a_req exceeds the planned braking by a quarter the law cannot be met and the emergency brake
(the vehicle's full braking) is applied.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from numpy.typing import NDArray

from cosim.footprints import Outline
from cosim.geometry import FloatArray
from cosim.messages import PathMessage, ProximityReading
from cosim.onboard.law import FREE, Decision, LawChoice
from cosim.onboard.obstacles import Obstacle, ScanPoints


@dataclass(frozen=True, slots=True)
class AnticollisionConfig:
    """Parameters of the anticollision law (built by `cosim.compile` from the scenario's
    `AnticollisionSpec` and the vehicle; `moving_above_mps` and `min_hits` are not scenario
    fields)."""

    enabled: bool
    law: LawChoice
    """The law that decides the speed the obstacles allow."""
    outline: Outline
    """The vehicle's footprint about M: the corridor starts at its front bumper (at its rear
    bumper when standing) and is as wide as it plus the margins."""
    margin_m: float
    """Corridor margin each side, beyond the vehicle's half width [m]."""
    min_distance_m: float
    """Gap to keep from an obstacle when stopped [m]."""
    reaction_time_s: float
    """Time between seeing an obstacle and braking [s]."""
    braking_mps2: float
    """Deceleration the law plans with [m/s^2]."""
    range_m: float
    """How far ahead obstacles are considered [m]."""
    prediction_s: float
    """How far ahead moving obstacles' tracks are continued [s]."""
    restart_delay_s: float
    """Time the corridor must stay clear before a stopped vehicle moves off [s]."""
    scan_timeout_s: float
    """With no scan for this long the vehicle stops until scans come back [s]."""
    proximity_groups: tuple[str, ...]
    """Which way each transducer of the proximity ring faces (`front`, `left`, `right`,
    `rear`), in the order of its readings; empty without a ring."""
    proximity_hold_m: float
    """A stopped vehicle does not move off while the ring reads nearer than this ahead or
    beside it [m]."""
    proximity_stop_m: float
    """A moving vehicle stops when the ring reads nearer than this ahead of it [m]."""
    cruise_speed_mps: float
    """The vehicle's cruise speed: the most its path allows anywhere [m/s]."""
    max_braking_mps2: float
    """The vehicle's full braking, the emergency brake [m/s^2]."""
    moving_above_mps: float = 0.3
    """Tracks slower than this are taken as standing still."""
    min_hits: int = 2
    """Scans a track needs before its velocity is trusted."""


BRAKE_START_FRACTION = 0.5
"""The controller brakes for an obstacle once it needs this fraction of the planned braking."""
EMERGENCY_FRACTION = 1.25
"""Above this multiple of the planned braking the emergency brake is applied."""




def stopping_deceleration(gap_m: float, speed_mps: float, config: AnticollisionConfig
                          ) -> float:
    """Constant deceleration that stops the vehicle d_min short of the obstacle [m/s^2]
    (after the reaction time); inf when that is no longer possible."""
    room = gap_m - config.min_distance_m - speed_mps * config.reaction_time_s
    if speed_mps <= 0.0:
        return 0.0
    return math.inf if room <= 0.0 else speed_mps * speed_mps / (2.0 * room)


def allowed_speed(gap_m: float, config: AnticollisionConfig) -> float:
    """The stopping-distance law: the speed from which the vehicle stops d_min short."""
    room = gap_m - config.min_distance_m
    if room <= 0.0:
        return 0.0
    a, tr = config.braking_mps2, config.reaction_time_s
    return math.sqrt((a * tr) ** 2 + 2.0 * a * room) - a * tr


class _Segments:
    """A path's segments, computed once per path for the corridor projections."""

    __slots__ = ("ax", "ay", "ds", "ex", "ey", "inv_seg2", "s")

    def __init__(self, path: PathMessage) -> None:
        self.s = path.s_m
        self.ax, self.ay = path.x_m[:-1], path.y_m[:-1]
        self.ex, self.ey = np.diff(path.x_m), np.diff(path.y_m)
        self.inv_seg2 = 1.0 / np.maximum(self.ex * self.ex + self.ey * self.ey, 1e-12)
        self.ds = np.diff(path.s_m)


_SEGMENTS: dict[int, tuple[PathMessage, _Segments]] = {}


def _segments(path: PathMessage) -> _Segments:
    entry = _SEGMENTS.get(id(path))
    if entry is None or entry[0] is not path:
        if len(_SEGMENTS) > 256:
            _SEGMENTS.clear()
        entry = (path, _Segments(path))
        _SEGMENTS[id(path)] = entry
    return entry[1]


@njit(cache=True, nogil=True)
def _along_and_across(s: FloatArray, ax: FloatArray, ay: FloatArray, ex: FloatArray,
                      ey: FloatArray, inv_seg2: FloatArray, ds: FloatArray, s_from: float,
                      s_to: float, x: FloatArray, y: FloatArray, reach_m: float
                      ) -> tuple[FloatArray, FloatArray]:
    """Arc length and lateral offset of points near the stretch [s_from, s_to] of a path
    (its segments as `_Segments` holds them).

    Points farther than `reach_m` from the stretch's bounding box are not projected: both
    their coordinates are inf.
    """
    lo = max(int(np.searchsorted(s, s_from)) - 1, 0)
    hi = min(int(np.searchsorted(s, s_to)) + 1, s.shape[0] - 1)
    along = np.full(x.shape[0], np.inf)
    across = np.full(x.shape[0], np.inf)
    if hi > lo:
        _project_kernel(s, ax, ay, ex, ey, inv_seg2, ds, lo, hi, x, y, reach_m, along,
                        across)
    return along, across


@njit(cache=True, nogil=True)
def _corridor(s: FloatArray, ax: FloatArray, ay: FloatArray, ex: FloatArray,
              ey: FloatArray, inv_seg2: FloatArray, ds: FloatArray, loop: bool,
              length_m: float, start_m: float, end_m: float, x: FloatArray, y: FloatArray,
              reach_m: float) -> tuple[FloatArray, FloatArray]:
    """`corridor_coordinates` on a path's segments."""
    along, across = _along_and_across(s, ax, ay, ex, ey, inv_seg2, ds, start_m - 1.0, end_m,
                                      x, y, reach_m)
    if loop and end_m > length_m:  # the corridor runs on past the seam
        along2, across2 = _along_and_across(s, ax, ay, ex, ey, inv_seg2, ds, 0.0,
                                            end_m - length_m, x, y, reach_m)
        for p in range(x.shape[0]):
            if across2[p] < across[p]:
                along[p] = along2[p] + length_m
                across[p] = across2[p]
    return along, across


@njit(cache=True, nogil=True)
def _project_kernel(s: FloatArray, ax: FloatArray, ay: FloatArray, ex: FloatArray,
                    ey: FloatArray, inv_seg2: FloatArray, ds: FloatArray, lo: int, hi: int,
                    x: FloatArray, y: FloatArray, reach: float, along: FloatArray,
                    across: FloatArray) -> None:
    """Foot point of each point on the segments lo..hi-1: the nearest, first on ties."""
    x0, x1 = ax[lo] + min(ex[lo], 0.0), ax[lo] + max(ex[lo], 0.0)
    y0, y1 = ay[lo] + min(ey[lo], 0.0), ay[lo] + max(ey[lo], 0.0)
    for k in range(lo + 1, hi):
        x0, x1 = min(x0, ax[k] + min(ex[k], 0.0)), max(x1, ax[k] + max(ex[k], 0.0))
        y0, y1 = min(y0, ay[k] + min(ey[k], 0.0)), max(y1, ay[k] + max(ey[k], 0.0))
    x0, x1, y0, y1 = x0 - reach, x1 + reach, y0 - reach, y1 + reach
    for p in range(x.shape[0]):
        if x[p] < x0 or x[p] > x1 or y[p] < y0 or y[p] > y1:
            continue
        best = math.inf
        for k in range(lo, hi):
            wx, wy = x[p] - ax[k], y[p] - ay[k]
            t = min(max((wx * ex[k] + wy * ey[k]) * inv_seg2[k], 0.0), 1.0)
            wx -= t * ex[k]
            wy -= t * ey[k]
            d2 = wx * wx + wy * wy
            if d2 < best:
                best = d2
                along[p] = s[k] + t * ds[k]
        across[p] = math.sqrt(best)


def clearance(path: PathMessage, progress_m: float, obstacles: list[Obstacle],
              points: ScanPoints | None, config: AnticollisionConfig,
              standing: bool = False) -> Decision:
    """The speed the obstacles allow, for a vehicle `progress_m` along its path.

    The corridor starts at the front bumper of a moving vehicle (it does not close on what
    is beside it) and at the rear bumper of a `standing` one (it does not move off beside
    someone)."""
    if not config.enabled:
        return FREE
    body = config.outline
    front = progress_m + body.front_m
    rear = progress_m - body.rear_m if standing else front
    end = front + config.range_m
    half = body.half_width_m + config.margin_m
    best = FREE
    if points is not None and len(points.x_m):
        along, across = corridor_coordinates(path, rear, end, points.x_m, points.y_m, half)
        nearest = _nearest_inside(along, across, half, rear, end)
        if nearest < math.inf:
            gap = max(nearest - front, 0.0)
            best = Decision(allowed_speed(gap, config), gap, None)
    # every obstacle that counts, each at its predicted positions: one projection for all
    if not obstacles:
        return best
    table = np.array([(ob.x_m, ob.y_m, ob.vx_mps, ob.vy_mps, ob.radius_m, ob.hits,
                       ob.speed_mps, ob.seen) for ob in obstacles], dtype=np.float64)
    x, y, r, which = _predicted_positions(table, _prediction_steps(config.prediction_s),
                                          config.min_hits, config.moving_above_mps)
    if not len(x):
        return best
    along, across = corridor_coordinates(path, rear, end, x, y, half + float(r.max()))
    k, gap = _nearest_gap(along, across, r, which, half, rear, end, front, len(obstacles))
    if k >= 0 and max(gap, 0.0) < best.gap_m:
        gap = max(gap, 0.0)
        best = Decision(allowed_speed(gap, config), gap, obstacles[k].id)
    return best


@njit(cache=True, nogil=True)
def _nearest_inside(along: FloatArray, across: FloatArray, half: float, rear: float,
                    end: float) -> float:
    """The least arc length of the points inside the corridor [m] (inf if none)."""
    nearest = np.inf
    for p in range(along.shape[0]):
        if across[p] <= half and rear < along[p] < end:
            nearest = min(nearest, along[p])
    return nearest


@njit(cache=True, nogil=True)
def _predicted_positions(table: FloatArray, steps: FloatArray, min_hits: int,
                         moving_above_mps: float
                         ) -> tuple[FloatArray, FloatArray, FloatArray, NDArray[np.intp]]:
    """The predicted positions that count of the obstacles (rows of `table`: x, y, vx, vy,
    radius, hits, speed, seen), with their radii and the row each comes from.

    A moving obstacle counts at every predicted instant (from the next one if its points
    are in this scan), an unseen standing one where it is; a seen standing one not at all
    (its points speak for it)."""
    n, m = table.shape[0], steps.shape[0]
    x = np.empty(n * m)
    y = np.empty(n * m)
    r = np.empty(n * m)
    which = np.empty(n * m, dtype=np.intp)
    used = 0
    for i in range(n):
        moving = table[i, 5] >= min_hits and table[i, 6] > moving_above_mps
        seen = table[i, 7] != 0.0
        for j in range(m):
            if (moving and (j > 0 or not seen)) or (j == 0 and not moving and not seen):
                x[used] = table[i, 0] + table[i, 2] * steps[j]
                y[used] = table[i, 1] + table[i, 3] * steps[j]
                r[used] = table[i, 4]
                which[used] = i
                used += 1
    return x[:used], y[:used], r[:used], which[:used]


@njit(cache=True, nogil=True)
def _nearest_gap(along: FloatArray, across: FloatArray, r: FloatArray,
                 which: NDArray[np.intp], half: float, rear: float, end: float,
                 front: float, n: int) -> tuple[int, float]:
    """The obstacle whose predicted body comes nearest in the corridor, and its gap ahead
    of the front bumper [m] ((-1, inf) if none enters the corridor)."""
    gaps = np.full(n, np.inf)
    for p in range(along.shape[0]):
        if across[p] - r[p] <= half and along[p] + r[p] > rear and along[p] < end:
            gaps[which[p]] = min(gaps[which[p]], along[p] - r[p] - front)
    best, k = np.inf, -1
    for i in range(n):
        if gaps[i] < best:
            best, k = gaps[i], i
    return k, best


_STEPS: dict[float, FloatArray] = {}


def _prediction_steps(prediction_s: float) -> FloatArray:
    """Instants at which the obstacles' positions are predicted: every 0.25 s [s]."""
    steps = _STEPS.get(prediction_s)
    if steps is None:
        steps = np.linspace(0.0, prediction_s, int(prediction_s / 0.25) + 1)
        _STEPS[prediction_s] = steps
    return steps


def nearest_echo(reading: ProximityReading | None, config: AnticollisionConfig,
                 groups: tuple[str, ...] = ("front", "left", "right")) -> float:
    """The nearest echo of the proximity ring's transducers facing `groups` [m] (inf if
    none)."""
    if reading is None or not config.proximity_groups:
        return math.inf
    near = [r for r, g in zip(reading.ranges_m.tolist(), config.proximity_groups, strict=True)
            if g in groups and not math.isnan(r)]
    return min(near) if near else math.inf


def proximity_guard(clear: Decision, reading: ProximityReading | None, speed_mps: float,
                    config: AnticollisionConfig) -> Decision:
    """The clearance once the proximity ring has had its say.

    A standing vehicle does not move off while an echo ahead or beside it is within the
    hold distance. A moving one stops (gap zero: the emergency brake) when an echo ahead
    comes within the stop distance; echoes beside a moving vehicle do not stop it, as it
    does not close on them and braking would not keep off someone walking into its side.
    """
    if speed_mps < 0.05:
        if nearest_echo(reading, config) < config.proximity_hold_m:
            return Decision(0.0, 0.0, None)
    elif nearest_echo(reading, config, ("front",)) < config.proximity_stop_m:
        return Decision(0.0, 0.0, None)
    return clear


def corridor_coordinates(path: PathMessage, start_m: float, end_m: float, x: FloatArray,
                          y: FloatArray, reach_m: float = math.inf
                          ) -> tuple[FloatArray, FloatArray]:
    """Arc length and distance from the path of points, over the corridor's stretch (inf
    for points beyond `reach_m` of it, which cannot be in the corridor)."""
    g = _segments(path)
    return _corridor(g.s, g.ax, g.ay, g.ex, g.ey, g.inv_seg2, g.ds, path.loop, path.length_m,
                     start_m, end_m, np.ascontiguousarray(x, dtype=np.float64),
                     np.ascontiguousarray(y, dtype=np.float64), reach_m)
