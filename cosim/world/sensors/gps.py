"""The GPS receiver (Trimble Lassen SK8 class): 1 Hz fixes with a time-correlated error.

    fix = true position + b(t) + white noise,  b a first-order Gauss-Markov process per axis:
    b_k = exp(-T / tau) b_{k-1} + sqrt(1 - exp(-2 T / tau)) sigma_b w_k

so the error wanders by a few metres over tens of seconds: fed to a filter as white noise it
makes the filter overconfident, which is the trap the onboard filter is designed against.
The course is computed from successive fixes, and only when they are far enough apart
(standing or crawling, it would be noise). Fixes can lag (latency) and can be missing
(outage windows, outage zones).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from cosim.faults import OutageZone as OutageZone
from cosim.messages import GpsFix


@dataclass(frozen=True, slots=True)
class GpsParams:
    """Error model, rate, latency and outages of the receiver (built by `cosim.compile`
    from the scenario's `GpsSpec` and faults)."""

    bias_std_m: float
    """Standard deviation of the correlated error, per axis [m]."""
    bias_time_constant_s: float
    """Correlation time of the correlated error [s]."""
    noise_std_m: float
    """Standard deviation of the white part of the error, per axis [m]."""
    latency_s: float
    """Delay between the time a fix refers to and its delivery [s]."""
    course_min_distance_m: float
    """Shortest distance between two fixes for the course to be reported [m] (4 sigma of the
    difference of two fixes of a standing receiver with the default errors)."""
    outages_s: tuple[tuple[float, float], ...]
    """Time windows (start, end) without fixes [s]."""
    outage_zones: tuple[OutageZone, ...]
    """Places without fixes."""
    jumps: tuple[tuple[float, float, float, float], ...]
    """Multipath: (start [s], end [s], east [m], north [m]) added to every fix between."""
    period_s: float = 1.0
    """Time between fixes [s]: the receiver's 1 Hz, not a scenario field (the pose filter
    assumes the same, `FilterModel.gps_period_s`)."""


class Gps:
    """A GPS receiver with its own random generator."""

    def __init__(self, params: GpsParams, rng: np.random.Generator) -> None:
        self.params = params
        self._rng = rng
        self._bias = params.bias_std_m * rng.standard_normal(2)
        self._last_fix: tuple[float, float] | None = None
        self._pending: deque[GpsFix] = deque()

    def _in_outage(self, t_s: float, x_m: float, y_m: float) -> bool:
        p = self.params
        if any(start <= t_s < end for start, end in p.outages_s):
            return True
        return any(math.hypot(x_m - z.x_m, y_m - z.y_m) <= z.radius_m for z in p.outage_zones)

    def measure(self, t_s: float, x_m: float, y_m: float) -> None:
        """Take a fix of the true antenna position now (called once per period)."""
        p = self.params
        phi = math.exp(-p.period_s / p.bias_time_constant_s)
        draws = self._rng.standard_normal(4)
        self._bias = phi * self._bias + math.sqrt(1.0 - phi * phi) * p.bias_std_m * draws[:2]
        if self._in_outage(t_s, x_m, y_m):
            self._last_fix = None
            return
        fx = x_m + float(self._bias[0]) + p.noise_std_m * float(draws[2])
        fy = y_m + float(self._bias[1]) + p.noise_std_m * float(draws[3])
        for start, end, jx, jy in p.jumps:
            if start <= t_s < end:
                fx, fy = fx + jx, fy + jy
        course = None
        if self._last_fix is not None:
            dx, dy = fx - self._last_fix[0], fy - self._last_fix[1]
            if math.hypot(dx, dy) >= p.course_min_distance_m:
                course = math.atan2(dy, dx)
        self._last_fix = (fx, fy)
        self._pending.append(GpsFix(t_s, fx, fy, course))

    def deliver(self, t_s: float) -> list[GpsFix]:
        """Fixes whose latency has elapsed by `t_s`."""
        out = []
        while self._pending and self._pending[0].t_s + self.params.latency_s <= t_s + 1e-9:
            out.append(self._pending.popleft())
        return out

    @property
    def error_m(self) -> tuple[float, float]:
        """Current correlated error (for tests and diagnostics) [m]."""
        return float(self._bias[0]), float(self._bias[1])
