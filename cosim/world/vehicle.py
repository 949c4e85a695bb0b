"""A cybercar's body in the world: its true state, its physics and its sensors."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from cosim.clock import Clock
from cosim.messages import (
    ActuatorCommand,
    EncoderReading,
    GpsFix,
    GyroReading,
    LadarScan,
    PoseFix,
    ProximityReading,
    SteeringReading,
)
from cosim.world import physics
from cosim.world.faults import SensorFaults
from cosim.world.physics import VehicleParams, VehicleState
from cosim.world.sensors import sensor_rng
from cosim.world.sensors.gps import Gps, GpsParams
from cosim.world.sensors.gyro import Gyro, GyroParams
from cosim.world.sensors.ladar import Ladar, LadarParams, ScanScene
from cosim.world.sensors.odometric import Encoder, SteeringPotentiometer
from cosim.world.sensors.pose import PerfectPoseSensor
from cosim.world.sensors.proximity import ProximityParams, ProximityRing, ring_layout

Measurement = (EncoderReading | SteeringReading | GyroReading | GpsFix | LadarScan | PoseFix
               | ProximityReading)



@dataclass(frozen=True)
class BodyConfig:
    """The true vehicle and its sensors, in SI units (built by `cosim.compile`).

    Attributes:
        id: the cybercar's id (names its sensors' random streams).
        vehicle: true geometry and actuator limits.
        counts_per_rev, wheel_radius_true_m: the encoder, and the true rolling radius [m].
        steering_offset_rad, steering_noise_rad, steering_resolution_rad: the steering
            potentiometer's errors [rad].
        gyro, gps, ladar: the sensors' error models.
        proximity: the proximity ring's, None without a ring.
        pose_sensor: a perfect pose sensor (the `ground_truth` localisation mode).
        placement_std_m, placement_heading_std_rad: how far from the first pose of its path
            the vehicle truly stands at departure [m, rad].
        faults: what the sensors suffer.
    """

    id: str
    vehicle: VehicleParams
    counts_per_rev: int
    wheel_radius_true_m: float
    steering_offset_rad: float
    steering_noise_rad: float
    steering_resolution_rad: float
    gyro: GyroParams
    gps: GpsParams
    ladar: LadarParams
    proximity: ProximityParams | None
    pose_sensor: bool
    placement_std_m: float
    placement_heading_std_rad: float
    faults: SensorFaults


def placed_at_start(config: BodyConfig, x_m: float, y_m: float, heading_rad: float,
                    seed: int) -> VehicleState:
    """Where the vehicle truly stands when told it is at (x, y, heading): a small error."""
    rng = sensor_rng(seed, config.id, "placement")
    dx, dy, dh = rng.standard_normal(3)
    return VehicleState(x_m + config.placement_std_m * float(dx),
                        y_m + config.placement_std_m * float(dy),
                        heading_rad + config.placement_heading_std_rad * float(dh))


def sensor_reach_m(config: BodyConfig) -> float:
    """The farthest from the vehicle's SUMO position (the centre of its front bumper) that
    its scanner or its proximity ring can see a surface [m]."""
    front = config.vehicle.rear_axle_to_front_m
    ladar = config.ladar
    reach = ladar.max_range_m + math.hypot(ladar.mount_x_m - front, ladar.mount_y_m)
    if config.proximity is not None:
        reach = max(reach, config.proximity.max_range_m + max(
            math.hypot(t.x_m - front, t.y_m) for t in ring_layout(config.vehicle)))
    return reach


class CybercarBody:
    """Ground truth of one cybercar: physics plus the sensors that observe it.

    Attributes:
        params: true geometry and actuator limits.
        state: true state now.
        odometer_m: true distance travelled since departure [m].
        yaw_rate_radps: true mean yaw rate over the last tick [rad/s].
    """

    def __init__(self, config: BodyConfig, start: VehicleState, seed: int,
                 clock: Clock) -> None:
        self.params: VehicleParams = config.vehicle
        self.state = start
        self.odometer_m = 0.0
        self.yaw_rate_radps = 0.0
        self.dt_s = dt_s = clock.dt_s
        self.gps_divider = clock.divider("gps")
        self.scan_divider = clock.divider("ladar")
        self.encoder = Encoder(config.counts_per_rev, config.wheel_radius_true_m)
        self.steering_sensor = SteeringPotentiometer(
            config.steering_offset_rad, config.steering_noise_rad,
            config.steering_resolution_rad, sensor_rng(seed, config.id, "steering"))
        self.faults = config.faults
        self.gyro = Gyro(config.gyro, dt_s, sensor_rng(seed, config.id, "gyro"))
        self.gps = Gps(config.gps, sensor_rng(seed, config.id, "gps"))
        self.ladar = Ladar(config.ladar, sensor_rng(seed, config.id, "ladar"))
        self.proximity = (
            ProximityRing(ring_layout(self.params), config.proximity,
                          sensor_rng(seed, config.id, "proximity"))
            if config.proximity is not None else None)
        self.pose_sensor = PerfectPoseSensor() if config.pose_sensor else None

    def sense(self, tick: int, t_s: float, scene: Callable[[], ScanScene]) -> list[Measurement]:
        """The measurements of the sensors due at this base tick.

        Args:
            scene: builds what the scanner and the ring see now; called only on their
                ticks.
        """
        state = self.state
        out: list[Measurement] = [
            self.encoder.read(t_s),
            self.steering_sensor.read(t_s, state.steering_rad),
            self.gyro.read(t_s, self.yaw_rate_radps),
        ]
        if tick % self.gps_divider == 0:
            self.gps.measure(t_s, state.x_m, state.y_m)
        out += self.gps.deliver(t_s)
        if tick % self.scan_divider == 0:
            seen = scene()
            if not self.faults.ladar_out(t_s):
                out.append(self.ladar.scan(t_s, state.x_m, state.y_m, state.heading_rad,
                                           seen))
            if self.proximity is not None:
                out.append(self.proximity.read(t_s, state.x_m, state.y_m, state.heading_rad,
                                               seen))
        if self.pose_sensor is not None:
            out.append(self.pose_sensor.read(t_s, state))
        return out

    def actuate(self, command: ActuatorCommand) -> None:
        """Apply the actuator command for one base tick."""
        before = self.state.heading_rad
        result = physics.step(self.state, command.steering_rate_radps, command.accel_mps2,
                              self.params, self.dt_s)
        self.state = result.state
        self.odometer_m += result.distance_m
        self.yaw_rate_radps = math.remainder(self.state.heading_rad - before,
                                             2.0 * math.pi) / self.dt_s
        slip = self.faults.slip(self.state.x_m, self.state.y_m) if self.faults.encoder_slips \
            else 0.0
        self.encoder.advance(result.distance_m * (1.0 + slip))
