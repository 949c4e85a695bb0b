"""Trajectory following: the tracking law of eq. 10-11 and the PI loops of eq. 12 (30 Hz).

High level (eq. 10-11, after Kanayama et al. 1991). The target pose expressed in the vehicle
frame gives the errors (e_x, e_y, e_psi), and

    omega_c = v_max (K_xy e_y / e_x + K_psi sin e_psi),      v_c = v_max cos e_psi.

We read the left-hand side of eq. 11 as Kanayama's *yaw-rate* command omega_c. (Taken
literally as a steering-rate command d(phi_c)/dt, the law feeds back only lateral and
heading errors and no steering term: the linearised closed loop y''' + a1 y' + a0 y = 0 has
no damping term and is unstable.) As omega_c = v_max kappa_c, the law commands the curvature

    kappa_c = K_xy e_y / e_x + K_psi sin e_psi,      phi_c = atan(d kappa_c),

which does not depend on speed. With the gains written relative to the lookahead L
(K_xy = k_xy / L, K_psi = k_psi / L), a vehicle on a circular arc of curvature kappa sees
e_y / e_x ~ kappa L / 2 and e_psi ~ kappa L, so the law returns kappa exactly when
k_xy / 2 + k_psi = 1: no steady offset in bends. On a straight path the lateral error obeys
y'' + v (k_xy + k_psi) / L y' + v^2 k_xy / L^2 y = 0, with damping
zeta = (k_xy + k_psi) / (2 sqrt(k_xy)); the defaults k_xy = 1.6, k_psi = 0.2 give 0.71.

Low level (eq. 12). The steering PI drives the steering motor (a rate command) from the
steering-angle error; the speed PI drives traction and brakes (an acceleration command)
from the speed error.

Large errors. The linear analysis above holds only while the steering can follow the law:
the steering motor has a lag and a rate limit, and the angle a mechanical limit. Far from
the path (after a corner taken wide, a re-acquired pose) the law as written asks for full
lock and then for the opposite lock faster than the motor turns, and the vehicle swings
about its path for good (a limit cycle: +-1.6 m at 5 m/s from a 2 m offset). Three
additions keep the law the nominal one near the path and make it converge from far off:

- *Delay compensation*: the errors are taken from the pose the vehicle will have once its
  steering has answered, predicted along its present arc (measured speed and steering) over
  the steering's response time (motor time constant + 1 / K_P of the steering PI) plus
  half the time the motor needs, at its rate limit, to reach the last command. The target
  is planned that much further ahead (half of it: see `guidance`).
- *Normalisation by the distance to the target* (K_xy = k_xy / D, K_psi = k_psi / D with D
  the distance from the vehicle to the target) instead of the planned lookahead: on an arc
  the law stays exact (e_y / e_x = tan(kappa D / 2), e_psi = kappa D), and far from the
  path D grows with the offset, so the gains fall off smoothly instead of saturating.
- *Speed from the curvature commanded*: v_c = min(v_max cos e_psi, sqrt(a_lat / |kappa_c|)),
  the lateral-acceleration bound of the path's speed profile applied to the curvature the
  law actually asks for, so that a vehicle far from its path slows down while it returns.

With a heading error of 90 degrees or more eq. 11 commands v_c = 0: a vehicle facing away
from its path stops rather than swing round on its turning circle into whatever is beside
the road. That happens only on a path it cannot follow, and the progress watchdog
(`progress`) then reports the stall.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from cosim.geometry import arc_move, to_vehicle_frame, wrap_angle
from cosim.messages import ActuatorCommand
from cosim.onboard.anticollision import (
    BRAKE_START_FRACTION,
    EMERGENCY_FRACTION,
    AnticollisionConfig,
    stopping_deceleration,
)
from cosim.onboard.guidance import Target
from cosim.onboard.localisation import PoseEstimate
from cosim.onboard.pi import PI

CREEP_MPS = 0.5
"""Below this speed the end of a stop is braked at the planned rate, never as an emergency."""
_MIN_EX_FRACTION = 0.25
"""e_x is floored at this fraction of the lookahead, for a target that fell beside or behind."""


@dataclass(frozen=True, slots=True)
class ControllerConfig:
    """Tracking-law gains, PI gains and the limits the software drives within."""

    k_xy: float
    """Lateral gain, relative to the lookahead (K_xy L)."""
    k_psi: float
    """Heading gain, relative to the lookahead (K_psi L)."""
    steer_kp_per_s: float
    steer_ki_per_s2: float
    speed_kp_per_s: float
    speed_ki_per_s2: float
    wheelbase_m: float
    """Nominal wheelbase d [m]."""
    max_steer_rad: float
    max_steer_rate_radps: float
    steering_response_s: float
    """Time the steering takes to answer a command: motor time constant + 1 / steer_kp [s]."""
    lateral_accel_max_mps2: float
    """Largest lateral acceleration of the curvature commanded [m/s^2]."""
    max_accel_mps2: float
    max_brake_mps2: float
    anticollision: AnticollisionConfig | None
    """The obstacle law the speed loop brakes by (None: off)."""
    end_brake_mps2: float
    """The constant deceleration that lands the vehicle on the end of its path takes over
    from the speed loop once it exceeds this [m/s^2]."""
    hold_brake_mps2: float = 1.0
    """Braking command that holds the vehicle at standstill [m/s^2] (not a scenario
    field)."""


@dataclass(frozen=True, slots=True)
class TrackingCommand:
    """Output of the high-level law."""

    steering_rad: float
    """Steering angle command phi_c [rad]."""
    speed_mps: float
    """Speed command v_c [m/s]."""


def tracking_law(pose: PoseEstimate, target: Target, k_xy: float, k_psi: float,
                 wheelbase_m: float, max_steer_rad: float,
                 lateral_accel_max_mps2: float = math.inf) -> TrackingCommand:
    """Eq. 10-11: steering and speed commands towards the target pose, with the gains
    normalised by the distance to the target and the speed bounded by the lateral
    acceleration of the curvature commanded (see the module doc)."""
    e_x, e_y = to_vehicle_frame(pose.x_m, pose.y_m, pose.heading_rad, target.x_m, target.y_m)
    e_psi = wrap_angle(target.heading_rad - pose.heading_rad)
    distance = max(math.hypot(e_x, e_y), _MIN_EX_FRACTION * target.lookahead_m, 1e-3)
    e_x = max(e_x, _MIN_EX_FRACTION * distance)
    curvature = (k_xy * e_y / e_x + k_psi * math.sin(e_psi)) / distance
    steering = max(-max_steer_rad, min(max_steer_rad, math.atan(wheelbase_m * curvature)))
    speed = target.speed_mps * math.cos(e_psi)
    if curvature != 0.0:
        speed = min(speed, math.sqrt(lateral_accel_max_mps2 / abs(curvature)))
    return TrackingCommand(steering, max(speed, 0.0))


def predicted_pose(pose: PoseEstimate, steering_rad: float, speed_mps: float,
                   wheelbase_m: float, horizon_s: float) -> PoseEstimate:
    """Where the vehicle will be after `horizon_s` on its present arc (measured steering
    and speed), with the same uncertainty."""
    x, y, heading = arc_move(pose.x_m, pose.y_m, pose.heading_rad, speed_mps * horizon_s,
                             math.tan(steering_rad) / wheelbase_m)
    return PoseEstimate(pose.t_s, x, y, heading, pose.covariance)


class Controller:
    """The tracking law and the two PI loops of one vehicle."""

    def __init__(self, config: ControllerConfig, dt_s: float) -> None:
        self.config = config
        self.dt_s = dt_s
        self.steering_pi = PI(config.steer_kp_per_s, config.steer_ki_per_s2,
                              -config.max_steer_rate_radps, config.max_steer_rate_radps)
        self.speed_pi = PI(config.speed_kp_per_s, config.speed_ki_per_s2,
                           -config.max_brake_mps2, config.max_accel_mps2)
        self.last: TrackingCommand | None = None
        self.emergency = False
        """The emergency brake is on."""

    def command(self, t_s: float, pose: PoseEstimate, target: Target,
                steering_rad: float, speed_mps: float) -> ActuatorCommand:
        """Actuator command from the belief (pose, measured steering and speed)."""
        cfg = self.config
        horizon = cfg.steering_response_s
        if self.last is not None:
            horizon += 0.5 * abs(self.last.steering_rad - steering_rad) / cfg.max_steer_rate_radps
        ahead = predicted_pose(pose, steering_rad, speed_mps, cfg.wheelbase_m, horizon)
        law = tracking_law(ahead, target, cfg.k_xy, cfg.k_psi, cfg.wheelbase_m,
                           cfg.max_steer_rad, cfg.lateral_accel_max_mps2)
        self.last = law
        rate = self.steering_pi.update(law.steering_rad - steering_rad, self.dt_s)
        demand = self._obstacle_braking(t_s, target, speed_mps)
        self.emergency = demand >= cfg.max_brake_mps2 and speed_mps > 0.1
        if self.emergency:
            self.speed_pi.reset()
            return ActuatorCommand(t_s, rate, -cfg.max_brake_mps2)
        if target.finished or (law.speed_mps < 0.01 and speed_mps < 0.05):
            self.speed_pi.reset()
            return ActuatorCommand(t_s, rate, -cfg.hold_brake_mps2)
        accel = self.speed_pi.update(law.speed_mps - speed_mps, self.dt_s)
        demand = max(demand, self._end_braking(t_s, target, speed_mps))
        if demand > 0.0:
            accel = min(accel, -demand)
        return ActuatorCommand(t_s, rate, accel)

    def _end_braking(self, t_s: float, target: Target, speed_mps: float) -> float:
        """Deceleration that stops the vehicle on the end of its path [m/s^2] (0 until it
        exceeds `end_brake_mps2`): the speed loop alone lags its profile and overshoots."""
        if not math.isfinite(target.remaining_m) or speed_mps <= 0.0:
            return 0.0
        left = target.remaining_m - speed_mps * max(t_s - target.t_s, 0.0)
        needed = speed_mps * speed_mps / (2.0 * max(left, 1e-3))
        return min(needed, self.config.max_brake_mps2) if (
            needed >= self.config.end_brake_mps2) else 0.0

    def _obstacle_braking(self, t_s: float, target: Target, speed_mps: float) -> float:
        """Deceleration the nearest obstacle asks for now [m/s^2] (0: none; the vehicle's
        full braking when the law cannot be met), or the one the law asks for if more."""
        ac = self.config.anticollision
        gap = target.clearance.gap_m
        if ac is None:
            return 0.0
        asked = min(target.clearance.deceleration_mps2, self.config.max_brake_mps2)
        if not math.isfinite(gap):
            return asked
        gap_now = gap - speed_mps * max(t_s - target.t_s, 0.0)
        needed = stopping_deceleration(gap_now, speed_mps, ac)
        if needed > EMERGENCY_FRACTION * ac.braking_mps2:
            # creeping the last centimetres of a stop is no emergency
            return self.config.max_brake_mps2 if speed_mps > CREEP_MPS else ac.braking_mps2
        return max(needed if needed >= BRAKE_START_FRACTION * ac.braking_mps2 else 0.0, asked)

    def stop(self, t_s: float) -> ActuatorCommand:
        """Hold still with the wheels as they are (no target yet, or path done)."""
        self.speed_pi.reset()
        self.steering_pi.reset()
        return ActuatorCommand(t_s, 0.0, -self.config.hold_brake_mps2)
