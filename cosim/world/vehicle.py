"""A cybercar's body in the world: its true state, its physics and its sensors."""

from __future__ import annotations

import math

from cosim.messages import ActuatorCommand, EncoderReading, PoseFix, SteeringReading
from cosim.scenario import CybercarSpec
from cosim.world import physics
from cosim.world.physics import VehicleParams, VehicleState
from cosim.world.sensors import sensor_rng
from cosim.world.sensors.odometric import Encoder, SteeringPotentiometer
from cosim.world.sensors.pose import PerfectPoseSensor

Measurement = EncoderReading | SteeringReading | PoseFix


class CybercarBody:
    """Ground truth of one cybercar: physics plus the sensors that observe it.

    Attributes:
        params: true geometry and actuator limits.
        state: true state now.
        odometer_m: true distance travelled since departure [m].
    """

    def __init__(self, spec: CybercarSpec, start: VehicleState, seed: int) -> None:
        self.params: VehicleParams = spec.vehicle.to_params()
        self.state = start
        self.odometer_m = 0.0
        enc = spec.sensors.encoder
        self.encoder = Encoder(enc.counts_per_rev, enc.wheel_radius_true_m or enc.wheel_radius_m)
        pot = spec.sensors.steering
        self.steering_sensor = SteeringPotentiometer(
            math.radians(pot.offset_deg), math.radians(pot.noise_deg),
            math.radians(pot.resolution_deg), sensor_rng(seed, spec.id, "steering"))
        self.pose_sensor = (PerfectPoseSensor() if spec.localisation.mode == "ground_truth"
                            else None)

    def sense(self, t_s: float) -> list[Measurement]:
        """The measurements of the sensors due at this base tick."""
        out: list[Measurement] = [self.encoder.read(t_s),
                                  self.steering_sensor.read(t_s, self.state.steering_rad)]
        if self.pose_sensor is not None:
            out.append(self.pose_sensor.read(t_s, self.state))
        return out

    def actuate(self, command: ActuatorCommand, dt_s: float) -> None:
        """Apply the actuator command for one base tick."""
        result = physics.step(self.state, command.steering_rate_radps, command.accel_mps2,
                              self.params, dt_s)
        self.state = result.state
        self.odometer_m += result.distance_m
        self.encoder.advance(result.distance_m)
