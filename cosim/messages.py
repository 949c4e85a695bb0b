"""The truth/belief contract: the only data that cross from the world to the onboard software.

Each message is a small frozen dataclass stamped with the time it was measured (`t_s`, seconds
of simulation time). Sensors in `cosim.world.sensors` produce them from the ground truth; the
onboard software in `cosim.onboard` consumes them and answers with `ActuatorCommand`s.
Frames: net coordinates (x east, y north, metres); headings in radians counter-clockwise
from +x; the vehicle frame has x forward and y to the left, origin at the middle of the
rear axle (point M of Ollivier & Parent 2002).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]


@dataclass(frozen=True, slots=True)
class EncoderReading:
    """Quadrature encoder on the rear differential.

    Attributes:
        t_s: measurement time [s].
        count: cumulative quadrature count since power-on (mean of the two rear wheels).
    """

    t_s: float
    count: int


@dataclass(frozen=True, slots=True)
class SteeringReading:
    """Steering potentiometer on the steering shaft, after the ADC.

    Attributes:
        t_s: measurement time [s].
        angle_rad: measured steering angle of the virtual front wheel [rad], positive left.
    """

    t_s: float
    angle_rad: float


@dataclass(frozen=True, slots=True)
class GyroReading:
    """Yaw-rate gyro (Murata Gyrostar class), 30 Hz.

    Attributes:
        t_s: measurement time [s].
        rate_radps: measured yaw rate [rad/s], counter-clockwise positive (bias, scale-factor
            error and noise included).
    """

    t_s: float
    rate_radps: float


@dataclass(frozen=True, slots=True)
class GpsFix:
    """A GPS fix (Trimble Lassen SK8 class), 1 Hz, in net coordinates.

    Attributes:
        t_s: time the fix refers to [s] (earlier than its delivery when the receiver lags).
        x_m, y_m: antenna position [m] (the antenna is above M).
        course_rad: heading from this fix and the previous one [rad], or None when the two
            are too close (standing or slow vehicle).
    """

    t_s: float
    x_m: float
    y_m: float
    course_rad: float | None


@dataclass(frozen=True, slots=True, eq=False)
class LadarScan:
    """One scan of the laser scanner (IBEO class), 10 Hz, in the scanner frame.

    Beam i points at bearing ``angle_min_rad + i * angle_step_rad`` (counter-clockwise from
    the vehicle's forward axis). Arrays are read-only.

    Attributes:
        t_s: measurement time [s].
        angle_min_rad: bearing of the first beam [rad].
        angle_step_rad: angular step between beams [rad].
        ranges_m: range of each return [m]; NaN where the beam met nothing within range.
        reflective: True where the return came from a reflective surface.
    """

    t_s: float
    angle_min_rad: float
    angle_step_rad: float
    ranges_m: FloatArray
    reflective: BoolArray

    def __post_init__(self) -> None:
        if len(self.ranges_m) != len(self.reflective):
            raise ValueError("ranges and reflectivity flags must have the same length")
        self.ranges_m.flags.writeable = False
        self.reflective.flags.writeable = False

    @property
    def bearings_rad(self) -> FloatArray:
        """Bearing of every beam [rad]."""
        return self.angle_min_rad + self.angle_step_rad * np.arange(len(self.ranges_m),
                                                                    dtype=np.float64)


@dataclass(frozen=True, slots=True, eq=False)
class ProximityReading:
    """One reading of the ultrasonic proximity ring, 10 Hz.

    Transducer i is the i-th of the ring's layout (`cosim.world.sensors.proximity`), which
    the onboard software knows from its configuration. The array is read-only.

    Attributes:
        t_s: measurement time [s].
        ranges_m: distance from each transducer to the nearest echo in its cone [m]; NaN
            where there is none within range.
    """

    t_s: float
    ranges_m: FloatArray

    def __post_init__(self) -> None:
        self.ranges_m.flags.writeable = False


@dataclass(frozen=True, slots=True)
class PoseFix:
    """A pose measured by a perfect pose sensor (the `ground_truth` localisation mode).

    Attributes:
        t_s: measurement time [s].
        x_m: position of M, east [m].
        y_m: position of M, north [m].
        heading_rad: heading [rad], counter-clockwise from +x.
    """

    t_s: float
    x_m: float
    y_m: float
    heading_rad: float


@dataclass(frozen=True, slots=True, eq=False)
class PathMessage:
    """The path sent by central management: poses every few decimetres with allowed speeds.

    All arrays have the same length N >= 2 and are read-only.

    Attributes:
        t_s: time the path was sent [s].
        s_m: arc length along the path [m], strictly increasing from 0.
        x_m: pose position, east [m].
        y_m: pose position, north [m].
        heading_rad: path tangent direction [rad].
        curvature_1pm: signed curvature [1/m], positive to the left.
        speed_mps: allowed speed at each pose [m/s] (lane limit, curvature, braking), the
            last one 0 unless the path loops.
        loop: True if the path is closed: after the last pose comes the first.
    """

    t_s: float
    s_m: FloatArray
    x_m: FloatArray
    y_m: FloatArray
    heading_rad: FloatArray
    curvature_1pm: FloatArray
    speed_mps: FloatArray
    loop: bool

    def __post_init__(self) -> None:
        n = len(self.s_m)
        arrays = (self.x_m, self.y_m, self.heading_rad, self.curvature_1pm, self.speed_mps)
        if n < 2 or any(len(a) != n for a in arrays):
            raise ValueError("path arrays must all have the same length >= 2")
        for a in (self.s_m, *arrays):
            a.flags.writeable = False

    @property
    def length_m(self) -> float:
        """Total path length [m] (for a loop, one lap, closing segment included)."""
        return float(self.s_m[-1])


@dataclass(frozen=True, slots=True)
class ActuatorCommand:
    """What the onboard software asks of the actuators for the next base tick.

    Attributes:
        t_s: time the command was computed [s].
        steering_rate_radps: steering motor command [rad/s] (rate of the steering angle).
        accel_mps2: traction (positive) or braking (negative) command [m/s^2].
    """

    t_s: float
    steering_rate_radps: float
    accel_mps2: float
