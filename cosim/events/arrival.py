"""Time to arrival: how long a vehicle takes to reach a point of its path, driving its planned
speed profile (what a time-to-arrival trigger fires on).

The time is driven along the planned speed profile (`SpeedPlan`, `time_to_reach`): from the
vehicle's present speed at its comfortable acceleration up to the profile, then on the profile
(its slowing for bends included). On a straight at cruise speed it is the Euro NCAP gap / v.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from cosim.geometry import FloatArray
from cosim.messages import PathMessage

MOVING_MPS = 0.1
"""A vehicle slower than this is standing [m/s]: it has no time to arrival (see
`time_to_reach`)."""


@dataclass(frozen=True, slots=True)
class SpeedPlan:
    """The speeds a vehicle is expected to drive along its path, and how long it takes.

    The planned profile v_p (times `speed_scale`, see `speed_plan`) capped by what the vehicle
    can reach accelerating at a from anywhere before: v(s)^2 = min over s' <= s of
    v_p(s')^2 + 2 a (s - s'), the vehicle's own braking being already in v_p. Between two nodes
    v^2 is linear in s (a constant acceleration), so a stretch ds from v1 to v2 takes
    2 ds / (v1 + v2). An open path's arrays are its poses; a loop's span two laps from its
    first pose (the first lap's speeds are those of a vehicle that has driven a lap before), so
    that every point within a lap ahead is on them.

    Attributes:
        s_m: path distance of each node [m], increasing from 0.
        speed_mps: expected speed at each node [m/s].
        launch_m2ps2: v^2 - 2 a s at each node [m^2/s^2]. It stays constant along a launch
            at a and never increases along the profile, so a vehicle launched from (s0, v0)
            joins the profile where this falls to v0^2 - 2 a s0.
        time_s: time from the first node to each node along the profile [s] (segments it
            never leaves counted as 0).
        stops: number of segments before each node that the profile never leaves (zero speed
            at both ends).
        accel_mps2: the vehicle's acceleration a [m/s^2].
        lap_m: lap length of a loop [m]; None for an open path.
    """

    s_m: FloatArray
    speed_mps: FloatArray
    launch_m2ps2: FloatArray
    time_s: FloatArray
    stops: NDArray[np.int64]
    accel_mps2: float
    lap_m: float | None

    def _segment(self, s_m: float) -> int:
        """Index of the segment [s_i, s_i+1] that holds `s_m`."""
        i = int(np.searchsorted(self.s_m, s_m, side="right")) - 1
        return min(max(i, 0), len(self.s_m) - 2)

    def _launch_at(self, s_m: float, i: int) -> float:
        """v^2 - 2 a s at `s_m` on segment `i` [m^2/s^2]."""
        s0, s1 = float(self.s_m[i]), float(self.s_m[i + 1])
        l0, l1 = float(self.launch_m2ps2[i]), float(self.launch_m2ps2[i + 1])
        return l0 + (l1 - l0) * (s_m - s0) / (s1 - s0)

    def _speed_at(self, s_m: float, i: int) -> float:
        """Expected speed at `s_m` on segment `i` [m/s]."""
        return math.sqrt(max(self._launch_at(s_m, i) + 2.0 * self.accel_mps2 * s_m, 0.0))

    def ride_s(self, from_m: float, to_m: float) -> float:
        """Time to drive the profile from `from_m` to `to_m` >= `from_m` [s] (inf if it stops
        on the way)."""
        i, j = self._segment(from_m), self._segment(to_m)
        v_from, v_to = self._speed_at(from_m, i), self._speed_at(to_m, j)
        if i == j:
            return _stretch_s(to_m - from_m, v_from, v_to)
        if self.stops[j] > self.stops[i + 1]:
            return math.inf
        head = _stretch_s(float(self.s_m[i + 1]) - from_m, v_from, float(self.speed_mps[i + 1]))
        tail = _stretch_s(to_m - float(self.s_m[j]), float(self.speed_mps[j]), v_to)
        return head + float(self.time_s[j] - self.time_s[i + 1]) + tail

    def join_m(self, s_m: float, speed_mps: float) -> float:
        """Where a vehicle at `s_m` launched at `speed_mps` joins the profile [m]: `s_m` if it
        is already on or above it, inf if it never does."""
        level = speed_mps * speed_mps - 2.0 * self.accel_mps2 * s_m
        i = self._segment(s_m)
        if level >= self._launch_at(s_m, i):
            return s_m
        launch = self.launch_m2ps2
        j = int(np.searchsorted(-launch, -level, side="left"))
        if j >= len(launch):
            return math.inf
        # launch[j - 1] > level >= launch[j], and j - 1 >= i (launch[i] > level too)
        lk, lj = float(launch[j - 1]), float(launch[j])
        sk, sj = float(self.s_m[j - 1]), float(self.s_m[j])
        return max(sk + (lk - level) / (lk - lj) * (sj - sk), s_m)


def _stretch_s(distance_m: float, v1_mps: float, v2_mps: float) -> float:
    """Time to drive `distance_m` at constant acceleration from `v1_mps` to `v2_mps` [s]."""
    if distance_m <= 0.0:
        return 0.0
    if v1_mps + v2_mps <= 0.0:
        return math.inf
    return 2.0 * distance_m / (v1_mps + v2_mps)


def speed_plan(path: PathMessage, accel_mps2: float, speed_scale: float = 1.0) -> SpeedPlan:
    """The speeds a vehicle drives along `path` (see `SpeedPlan`).

    Args:
        path: the planned path; its `speed_mps` is the profile.
        accel_mps2: the vehicle's acceleration [m/s^2] (a cybercar: the lower of its
            guidance's comfortable acceleration and its traction limit).
        speed_scale: true speed per unit of planned speed. A cybercar's speed loop holds its
            *measured* speed on the profile, so a wheel whose true rolling radius differs
            from the nominal one makes it drive true radius / nominal radius times faster.

    Raises:
        ValueError: a non-positive acceleration or scale.
    """
    if accel_mps2 <= 0.0 or speed_scale <= 0.0:
        raise ValueError(f"acceleration {accel_mps2} and speed scale {speed_scale} must be > 0")
    s = np.asarray(path.s_m, dtype=np.float64)
    v = np.asarray(path.speed_mps, dtype=np.float64) * speed_scale
    lap: float | None = None
    if path.loop:
        lap = path.length_m
        s_lap, v_lap = s[:-1], v[:-1]
        s = np.concatenate([s_lap - lap, s_lap, s_lap + lap, [2.0 * lap]])
        v = np.concatenate([v_lap, v_lap, v_lap, v_lap[:1]])
    launch = np.minimum.accumulate(v * v - 2.0 * accel_mps2 * s)
    if lap is not None:
        first = len(s) // 3
        s, launch = s[first:], launch[first:]
    speed = np.sqrt(np.maximum(launch + 2.0 * accel_mps2 * s, 0.0))
    ends = speed[:-1] + speed[1:]
    stopped = ends <= 0.0
    seconds = np.where(stopped, 0.0, 2.0 * np.diff(s) / np.where(stopped, 1.0, ends))
    time = np.concatenate([[0.0], np.cumsum(seconds)])
    stops = np.concatenate([[0], np.cumsum(stopped)]).astype(np.int64)
    for a in (s, speed, launch, time, stops):
        a.flags.writeable = False
    return SpeedPlan(s, speed, launch, time, stops, accel_mps2, lap)


def time_to_reach(plan: SpeedPlan, s_m: float, speed_mps: float, target_m: float) -> float:
    """Time for a vehicle at path distance `s_m` moving at `speed_mps` to reach `target_m` [s].

    The vehicle accelerates at the plan's acceleration from its present speed until it meets
    the planned speeds, then drives them (a vehicle at or above them is taken to be on them),
    so that on a straight at the planned speed this is distance / speed.

    Returns:
        the time [s]; 0 at the target; inf when the vehicle is standing (slower than
        `MOVING_MPS`: one waiting at its departure, behind an obstacle or in degraded mode
        says nothing about when it will go on, and must not trigger anything), when the
        target is behind it on an open path (a loop's target is always within a lap ahead)
        or beyond the path's end, and when the profile stops before it.
    """
    if speed_mps < MOVING_MPS:
        return math.inf
    start = max(s_m, 0.0)
    if plan.lap_m is not None:
        start %= plan.lap_m
        target = start + (target_m - start) % plan.lap_m
    elif target_m < start or target_m > float(plan.s_m[-1]):
        return math.inf
    else:
        target = target_m
    if target <= start:
        return 0.0
    join = plan.join_m(start, speed_mps)
    launch_end = min(join, target)
    distance = launch_end - start
    reach = math.sqrt(speed_mps * speed_mps + 2.0 * plan.accel_mps2 * distance)
    launch_s = _stretch_s(distance, speed_mps, reach)
    return launch_s if join >= target else launch_s + plan.ride_s(join, target)

