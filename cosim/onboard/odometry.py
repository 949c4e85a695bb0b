"""Odometry of eq. 2-3 (Ollivier & Parent 2002) from the encoder and the steering sensor.

    x_k = x_{k-1} + dl cos(psi_{k-1}),  y_k = y_{k-1} + dl sin(psi_{k-1}),
    psi_k = psi_{k-1} + dpsi,           dpsi = dl tan(phi_k) / d

dl comes from the encoder count difference and the *nominal* wheel radius, phi from the
steering potentiometer; both are what the software believes, not the truth. The steering
angle over a tick is taken as the mean of the readings at its two ends (the paper's phi_k is
the reading at its end): while the wheels turn, that halves the error of the increment.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class OdometryCalibration:
    """What the onboard software assumes about its vehicle."""

    wheelbase_m: float
    """Nominal wheelbase d [m]."""
    wheel_radius_m: float
    """Nominal rolling radius of the rear wheels [m]."""
    counts_per_rev: int
    """Encoder quadrature counts per wheel revolution."""

    @property
    def metres_per_count(self) -> float:
        """Distance per encoder count [m]."""
        return 2.0 * math.pi * self.wheel_radius_m / self.counts_per_rev


@dataclass(frozen=True, slots=True)
class OdometryIncrement:
    """Motion between two base ticks, as measured."""

    dl_m: float
    """Distance travelled by M [m]."""
    dpsi_rad: float
    """Heading change [rad] (eq. 3)."""
    steering_rad: float
    """Measured steering angle phi_k [rad]."""
    speed_mps: float
    """Speed estimate [m/s] (distance over the last few ticks)."""


class Odometry:
    """Turns successive encoder and steering readings into odometry increments."""

    def __init__(self, calibration: OdometryCalibration, dt_s: float,
                 speed_window_ticks: int = 3) -> None:
        self.calibration = calibration
        self.dt_s = dt_s
        self._last_count: int | None = None
        self._last_steering: float | None = None
        self._recent: deque[float] = deque(maxlen=speed_window_ticks)

    def update(self, count: int, steering_rad: float) -> OdometryIncrement:
        """Increment since the previous reading (zero motion on the first one)."""
        delta = 0 if self._last_count is None else count - self._last_count
        self._last_count = count
        previous = steering_rad if self._last_steering is None else self._last_steering
        self._last_steering = steering_rad
        dl = delta * self.calibration.metres_per_count
        self._recent.append(dl)
        speed = sum(self._recent) / (len(self._recent) * self.dt_s)
        mean_steering = 0.5 * (previous + steering_rad)
        dpsi = dl * math.tan(mean_steering) / self.calibration.wheelbase_m
        return OdometryIncrement(dl, dpsi, steering_rad, speed)
