"""A cybercar's body in the world: its true state, its physics and its sensors."""

from __future__ import annotations

import math
from collections.abc import Callable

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
from cosim.scenario import CybercarSpec
from cosim.world import physics
from cosim.world.faults import NO_FAULTS, SensorFaults
from cosim.world.physics import VehicleParams, VehicleState
from cosim.world.sensors import sensor_rng
from cosim.world.sensors.gps import Gps, GpsParams, OutageZone
from cosim.world.sensors.gyro import Gyro, GyroParams
from cosim.world.sensors.ladar import Ladar, LadarParams, ScanScene
from cosim.world.sensors.odometric import Encoder, SteeringPotentiometer
from cosim.world.sensors.pose import PerfectPoseSensor
from cosim.world.sensors.proximity import ProximityParams, ProximityRing, ring_layout

Measurement = (EncoderReading | SteeringReading | GyroReading | GpsFix | LadarScan | PoseFix
               | ProximityReading)

LADAR_DIVIDER = 3
"""The scanner and the proximity ring run every 3rd base tick (10 Hz)."""


def gyro_params(spec: CybercarSpec, faults: SensorFaults = NO_FAULTS) -> GyroParams:
    """The gyro's error model in SI units, and its faults."""
    g = spec.sensors.gyro
    return GyroParams(math.radians(g.turn_on_bias_std_degps),
                      math.radians(g.bias_walk_degps_per_sqrt_s),
                      math.radians(g.noise_std_degps), g.scale_error_std, faults.gyro_stuck_s)


def gps_params(spec: CybercarSpec, faults: SensorFaults = NO_FAULTS) -> GpsParams:
    """The GPS receiver's error model, its outages and its faults."""
    g = spec.sensors.gps
    return GpsParams(
        bias_std_m=g.bias_std_m, bias_time_constant_s=g.bias_time_constant_s,
        noise_std_m=g.noise_std_m, latency_s=g.latency_s,
        course_min_distance_m=g.course_min_distance_m,
        outages_s=tuple((w.start_s, w.end_s) for w in g.outages) + faults.gps_outages_s,
        outage_zones=(tuple(OutageZone(z.x_m, z.y_m, z.radius_m) for z in g.outage_zones)
                      + faults.gps_outage_zones),
        jumps=faults.gps_jumps)


def ladar_params(spec: CybercarSpec) -> LadarParams:
    """The scanner's geometry and errors in SI units."""
    s = spec.sensors.ladar
    return LadarParams(math.radians(s.fov_deg), math.radians(s.step_deg), s.max_range_m,
                       s.range_noise_m, s.range_resolution_m, s.mount_x_m, s.mount_y_m)


def proximity_params(spec: CybercarSpec) -> ProximityParams:
    """The proximity ring's cones and errors in SI units."""
    p = spec.sensors.proximity
    return ProximityParams(max_range_m=p.max_range_m,
                           half_angle_rad=math.radians(p.half_angle_deg), noise_m=p.noise_m)


def placed_at_start(spec: CybercarSpec, x_m: float, y_m: float, heading_rad: float,
                    seed: int) -> VehicleState:
    """Where the vehicle truly stands when told it is at (x, y, heading): a small error."""
    rng = sensor_rng(seed, spec.id, "placement")
    v = spec.vehicle
    dx, dy, dh = rng.standard_normal(3)
    return VehicleState(x_m + v.placement_std_m * float(dx), y_m + v.placement_std_m * float(dy),
                        heading_rad + math.radians(v.placement_heading_std_deg) * float(dh))


class CybercarBody:
    """Ground truth of one cybercar: physics plus the sensors that observe it.

    Attributes:
        params: true geometry and actuator limits.
        state: true state now.
        odometer_m: true distance travelled since departure [m].
        yaw_rate_radps: true mean yaw rate over the last tick [rad/s].
    """

    def __init__(self, spec: CybercarSpec, start: VehicleState, seed: int, dt_s: float,
                 gps_divider: int, faults: SensorFaults = NO_FAULTS) -> None:
        self.params: VehicleParams = spec.vehicle.to_params()
        self.state = start
        self.odometer_m = 0.0
        self.yaw_rate_radps = 0.0
        self.dt_s = dt_s
        self.gps_divider = gps_divider
        enc = spec.sensors.encoder
        self.encoder = Encoder(enc.counts_per_rev, enc.wheel_radius_true_m)
        pot = spec.sensors.steering
        self.steering_sensor = SteeringPotentiometer(
            math.radians(pot.offset_deg), math.radians(pot.noise_deg),
            math.radians(pot.resolution_deg), sensor_rng(seed, spec.id, "steering"))
        self.faults = faults
        self.gyro = Gyro(gyro_params(spec, faults), dt_s, sensor_rng(seed, spec.id, "gyro"))
        self.gps = Gps(gps_params(spec, faults), sensor_rng(seed, spec.id, "gps"))
        self.ladar = Ladar(ladar_params(spec), sensor_rng(seed, spec.id, "ladar"))
        self.proximity = (
            ProximityRing(ring_layout(self.params), proximity_params(spec),
                          sensor_rng(seed, spec.id, "proximity"))
            if spec.sensors.proximity.enabled else None)
        self.pose_sensor = (PerfectPoseSensor() if spec.localisation.mode == "ground_truth"
                            else None)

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
        if tick % LADAR_DIVIDER == 0:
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
