"""Odometric sensors: the quadrature encoder on the rear differential and the steering
potentiometer."""

from __future__ import annotations

import math

import numpy as np

from cosim.messages import EncoderReading, SteeringReading


class Encoder:
    """Quadrature encoder on the rear differential (mean rotation of the rear wheels).

    The count is the whole number of quadrature steps the wheels have turned: the true
    distance divided by the *true* wheel circumference, floored. The software converts
    counts back with its nominal radius, so a radius error is a scale error on odometry.
    """

    def __init__(self, counts_per_rev: int, wheel_radius_true_m: float) -> None:
        self.counts_per_metre = counts_per_rev / (2.0 * math.pi * wheel_radius_true_m)
        self._distance_m = 0.0

    def advance(self, distance_m: float) -> None:
        """The rear axle rolled `distance_m` [m] (>= 0) since the last call."""
        self._distance_m += distance_m

    def read(self, t_s: float) -> EncoderReading:
        """Cumulative count now."""
        return EncoderReading(t_s, math.floor(self._distance_m * self.counts_per_metre))


class SteeringPotentiometer:
    """Potentiometer on the steering shaft: offset, white noise, ADC quantisation."""

    def __init__(self, offset_rad: float, noise_rad: float, resolution_rad: float,
                 rng: np.random.Generator) -> None:
        self.offset_rad = offset_rad
        self.noise_rad = noise_rad
        self.resolution_rad = resolution_rad
        self._rng = rng

    def read(self, t_s: float, steering_rad: float) -> SteeringReading:
        """Measured steering angle now."""
        value = steering_rad + self.offset_rad
        if self.noise_rad > 0.0:
            value += self.noise_rad * float(self._rng.standard_normal())
        if self.resolution_rad > 0.0:
            value = self.resolution_rad * round(value / self.resolution_rad)
        return SteeringReading(t_s, value)
