"""The yaw-rate gyro (Murata Gyrostar class), read at the 30 Hz base rate.

    measured = (1 + scale_error) * true_rate + bias + white noise

The bias starts at a random turn-on value (1-3 deg/s for a MEMS or piezo gyro, 1 deg/s scale
by default) and then drifts as a random walk.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cosim.messages import GyroReading


@dataclass(frozen=True, slots=True)
class GyroParams:
    """Error model of the gyro (built by `cosim.compile` from the scenario's `GyroSpec`
    and faults)."""

    turn_on_bias_std_radps: float
    """Standard deviation of the bias at power-on [rad/s]."""
    bias_walk_radps_per_sqrt_s: float
    """Random-walk intensity of the bias [rad/s/sqrt(s)]."""
    noise_std_radps: float
    """Standard deviation of the white noise of one reading [rad/s]."""
    scale_error_std: float
    """Standard deviation of the scale-factor error (fraction)."""
    stuck_s: tuple[tuple[float, float], ...]
    """Windows (start, end) [s] during which the gyro repeats its last reading (a fault)."""


class Gyro:
    """A yaw-rate gyro with its own random generator."""

    def __init__(self, params: GyroParams, dt_s: float, rng: np.random.Generator) -> None:
        self.params = params
        self.dt_s = dt_s
        self._rng = rng
        self.bias_radps = params.turn_on_bias_std_radps * float(rng.standard_normal())
        self.scale = 1.0 + params.scale_error_std * float(rng.standard_normal())
        self._last = 0.0

    def read(self, t_s: float, true_rate_radps: float) -> GyroReading:
        """One reading; the bias walks by one base period first."""
        p = self.params
        walk, noise = self._rng.standard_normal(2).tolist()
        self.bias_radps += p.bias_walk_radps_per_sqrt_s * math.sqrt(self.dt_s) * walk
        value = self.scale * true_rate_radps + self.bias_radps + p.noise_std_radps * noise
        if p.stuck_s and any(start <= t_s < end for start, end in p.stuck_s):
            value = self._last
        self._last = value
        return GyroReading(t_s, value)
