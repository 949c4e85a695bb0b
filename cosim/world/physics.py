"""True vehicle physics: the kinematic bicycle model at the rear axle, with actuators.

The model is the one of Ollivier & Parent (2002), eq. 1, at the middle of the rear axle M:

    dx/dt = v cos(psi),  dy/dt = v sin(psi),  dpsi/dt = v tan(phi) / d

with d the wheelbase and phi the steering angle of the virtual front wheel. Two actuators
stand between the onboard commands and the wheels:

- steering motor: the command is a steering *rate*; the actual rate follows it with a
  first-order lag, within a rate limit, and the angle stops at the mechanical limit;
- traction and brakes: the command is an acceleration; the actual acceleration follows it
  with a first-order lag within the traction and braking limits; the speed stays in
  [0, max_speed] (no reverse).

Each base tick the actuators are integrated in closed form, then the vehicle moves along the
circular arc of the mean steering angle of the tick, which is exact for a constant steering
angle (a full circle closes to machine precision).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from cosim.footprints import Outline
from cosim.geometry import arc_move


@dataclass(frozen=True, slots=True)
class VehicleParams:
    """Geometry and actuator limits of a cybercar (built by `cosim.compile` from the
    scenario's `VehicleSpec`, which holds the defaults)."""

    wheelbase_m: float
    """Distance from the rear axle M to the front axle [m]."""
    length_m: float
    """Overall length, bumper to bumper [m]."""
    width_m: float
    """Overall width [m]."""
    rear_overhang_m: float
    """Distance from the rear bumper to the rear axle [m]."""
    max_steer_rad: float
    """Mechanical steering limit, either side [rad]."""
    max_steer_rate_radps: float
    """Steering motor rate limit [rad/s]."""
    steer_time_constant_s: float
    """First-order lag of the steering motor [s]."""
    max_accel_mps2: float
    """Traction limit [m/s^2]."""
    max_brake_mps2: float
    """Braking limit (emergency brake) [m/s^2], positive."""
    accel_time_constant_s: float
    """First-order lag of traction and brakes [s]."""
    max_speed_mps: float
    """Top speed [m/s]."""

    @property
    def front_overhang_m(self) -> float:
        """Distance from the front axle to the front bumper [m]."""
        return self.length_m - self.rear_overhang_m - self.wheelbase_m

    @property
    def outline(self) -> Outline:
        """The body's footprint about M."""
        return Outline(self.length_m, self.width_m, self.rear_overhang_m)

    @property
    def rear_axle_to_front_m(self) -> float:
        """Distance from M to the front bumper centre (SUMO's reference point) [m]."""
        return self.outline.front_m

    @property
    def rear_axle_to_centre_m(self) -> float:
        """Distance from M to the centre of the footprint [m]."""
        return self.outline.centre_offset_m

    @property
    def min_turn_radius_m(self) -> float:
        """Turning radius of M at full lock [m]."""
        return self.wheelbase_m / math.tan(self.max_steer_rad)


@dataclass(frozen=True, slots=True)
class VehicleState:
    """True state of a cybercar, at M."""

    x_m: float
    """Position of M, east [m]."""
    y_m: float
    """Position of M, north [m]."""
    heading_rad: float
    """Heading [rad], counter-clockwise from +x."""
    speed_mps: float = 0.0
    """Longitudinal speed of M [m/s], >= 0."""
    steering_rad: float = 0.0
    """Steering angle of the virtual front wheel [rad], positive left."""
    steering_rate_radps: float = 0.0
    """Actual steering rate [rad/s]."""
    accel_mps2: float = 0.0
    """Actual longitudinal acceleration [m/s^2]."""


@dataclass(frozen=True, slots=True)
class StepResult:
    """Outcome of one physics step."""

    state: VehicleState
    """State at the end of the step."""
    distance_m: float
    """Distance travelled by M during the step [m], >= 0."""


def _clamp(value: float, lo: float, hi: float) -> float:
    return lo if value < lo else hi if value > hi else value


def _lag(
    current: float, target: float, dt_s: float, tau_s: float
) -> tuple[float, float, float]:
    """First-order lag towards `target` over dt, in closed form.

    Returns (value at the end, integral of the value over dt, double integral over dt).
    """
    if tau_s <= 0.0:
        return target, target * dt_s, 0.5 * target * dt_s * dt_s
    decay = math.exp(-dt_s / tau_s)
    gap = current - target
    end = target + gap * decay
    integral = target * dt_s + gap * tau_s * (1.0 - decay)
    double = 0.5 * target * dt_s * dt_s + gap * tau_s * (dt_s - tau_s * (1.0 - decay))
    return end, integral, double


def steering_step(
    state: VehicleState, rate_cmd_radps: float, params: VehicleParams, dt_s: float
) -> tuple[float, float]:
    """Steering motor over one step: (angle at the end [rad], actual rate at the end [rad/s])."""
    limit = params.max_steer_rate_radps
    rate_cmd = _clamp(rate_cmd_radps, -limit, limit)
    rate, swept, _ = _lag(
        state.steering_rate_radps, rate_cmd, dt_s, params.steer_time_constant_s
    )
    angle = state.steering_rad + swept
    if abs(angle) >= params.max_steer_rad:
        angle = math.copysign(params.max_steer_rad, angle)
        if rate * angle > 0.0:
            rate = 0.0
    return angle, rate


def speed_step(
    state: VehicleState, accel_cmd_mps2: float, params: VehicleParams, dt_s: float
) -> tuple[float, float, float]:
    """Traction and brakes over one step: (speed at the end, acceleration at the end, distance).

    The speed is kept within [0, max_speed]; at a bound the acceleration that would push
    past it is cut, so the vehicle holds still under a braking command and holds top speed
    under a traction command.
    """
    accel_cmd = _clamp(accel_cmd_mps2, -params.max_brake_mps2, params.max_accel_mps2)
    accel, dv, dl = _lag(state.accel_mps2, accel_cmd, dt_s, params.accel_time_constant_s)
    v0 = state.speed_mps
    v1 = v0 + dv
    if v1 < 0.0:
        # Stops within the step: the speed falls to 0 and stays there.
        t_stop = dt_s * v0 / (v0 - v1)
        return 0.0, 0.0, 0.5 * v0 * t_stop
    if v1 > params.max_speed_mps:
        t_top = dt_s * (params.max_speed_mps - v0) / (v1 - v0) if v1 > v0 else 0.0
        distance = 0.5 * (v0 + params.max_speed_mps) * t_top
        distance += params.max_speed_mps * (dt_s - t_top)
        return params.max_speed_mps, min(accel, 0.0), distance
    return v1, accel, v0 * dt_s + dl


def step(
    state: VehicleState, steering_rate_cmd_radps: float, accel_cmd_mps2: float,
    params: VehicleParams, dt_s: float,
) -> StepResult:
    """Advance the true vehicle by one step of `dt_s` [s] under the given actuator commands."""
    steering, steering_rate = steering_step(state, steering_rate_cmd_radps, params, dt_s)
    speed, accel, distance = speed_step(state, accel_cmd_mps2, params, dt_s)
    curvature = math.tan(0.5 * (state.steering_rad + steering)) / params.wheelbase_m
    x, y, heading = arc_move(state.x_m, state.y_m, state.heading_rad, distance, curvature)
    return StepResult(
        VehicleState(x, y, math.remainder(heading, 2.0 * math.pi), speed, steering,
                     steering_rate, accel),
        distance,
    )
