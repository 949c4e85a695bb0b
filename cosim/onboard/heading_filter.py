"""The heading model of eq. 4-5 (Ollivier & Parent 2002), with a gyro-bias state.

    model (eq. 4):        [psi_k, omega_k] = [psi_{k-1} + dpsi, dpsi / dt] + beta
    observations (eq. 5): [psi_gps, omega_gyro] = [psi, omega + b] + chi

The odometric heading increment dpsi (eq. 3) drives the model; the gyro observes the yaw
rate plus its bias b (a MEMS or piezo gyro's bias is 1-3 deg/s at power-on, so it must be a
state); the GPS course observes the heading. The odometric increment is in error by e
(steering-reading noise times distance travelled), and the same e is in both rows of the
model, so the process noise of (psi, omega) is fully correlated: Q = var(e) [[1, 1/dt],
[1/dt, 1/dt^2]]. Through that correlation each gyro reading corrects the heading.

These blocks are embedded in the pose filter (`pose_filter.py`), whose error state starts
with (dx, dy) and continues with this model's (dpsi, domega, db): a heading error and a
position error grow from the same causes, and only one covariance can hold both honestly.
Indices below are into the pose filter's state.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from cosim.geometry import FloatArray

PSI, OMEGA, BIAS = 2, 3, 4
"""Positions of the heading, yaw rate and gyro bias in the pose filter's error state."""
GYRO_SCALE = 8
"""Position of the gyro's scale-factor error."""


@njit(cache=True, nogil=True)
def heading_increment_std(distance_m: float, increment_rad: float, steering_noise_rad: float,
                          wheelbase_m: float, turn_fraction: float,
                          floor_rad: float = 1e-6) -> float:
    """Standard deviation of the odometric heading increment of eq. 3 [rad].

    dpsi = dl tan(phi) / d, so a steering error s gives an error of about dl s / d; in
    bends the increment is also wrong by a fraction of itself (steering linkage, tyre slip,
    the wheels' and the gyro's scale errors), `turn_fraction`.
    """
    steering = abs(distance_m) * steering_noise_rad / wheelbase_m
    turning = turn_fraction * abs(increment_rad)
    return math.sqrt(steering * steering + turning * turning) + floor_rad


def increment_error_gain(dt_s: float) -> tuple[float, float]:
    """How an error e in the odometric increment enters (psi, omega): (1, 1/dt).

    Eq. 4's beta is this column times e, so Q = var(e) g g^T on the heading block.
    """
    return 1.0, 1.0 / dt_s


def gyro_row(n: int, omega_radps: float, scale_error: float) -> FloatArray:
    """Observation row of the gyro: (1 + s) omega + b (eq. 5, second row, with the gyro's
    bias b and scale-factor error s)."""
    H = np.zeros((1, n))
    H[0, OMEGA] = 1.0 + scale_error
    H[0, BIAS] = 1.0
    H[0, GYRO_SCALE] = omega_radps
    return H


def course_row(n: int, lag_s: float) -> FloatArray:
    """Observation row of the GPS course (eq. 5, first row).

    A course from two fixes `lag_s` apart is the heading of the chord, which is about the
    heading half-way between them: psi - omega lag / 2.
    """
    H = np.zeros((1, n))
    H[0, PSI] = 1.0
    H[0, OMEGA] = -0.5 * lag_s
    return H


def course_std(speed_mps: float, lag_s: float, fix_noise_m: float,
               bias_change_m: float) -> float:
    """Standard deviation of a course from two fixes [rad].

    The across-track error of the chord is that of two independent white errors plus the
    change of the correlated error between the fixes, over the distance travelled.
    """
    chord = max(speed_mps * lag_s, 1e-3)
    across = math.sqrt(2.0 * fix_noise_m * fix_noise_m + bias_change_m * bias_change_m)
    return min(across / chord, math.pi)
