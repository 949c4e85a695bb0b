"""Specs to runtime parameters: the one place that turns what a scenario says (degrees,
the user's names, defaults) into what the models run on (SI units, radians).

The runtime parameter classes of the world (physics, sensors) and of the onboard software
(localisation, guidance, control) take every value from here; a default a scenario field
has lives in the schema only (`cosim.scenario`). Those classes have no defaults for what a
scenario can say: their few remaining defaults are internal constants that no scenario field
sets (`tests/test_compile.py` holds them to that list).
"""

from __future__ import annotations

import math

from cosim.clock import Clock
from cosim.onboard.anticollision import AnticollisionConfig
from cosim.onboard.cybercar import OnboardConfig
from cosim.onboard.guidance import PlannerConfig
from cosim.onboard.integrity import IntegrityConfig
from cosim.onboard.laws import OFF, choose_law
from cosim.onboard.localisation import LocalisationConfig, localisation_mode
from cosim.onboard.obstacles import TrackerConfig
from cosim.onboard.odometry import OdometryCalibration
from cosim.onboard.pole_matching import SensorGeometry
from cosim.onboard.pose_filter import FilterModel
from cosim.onboard.progress import ProgressConfig
from cosim.onboard.tracking import ControllerConfig
from cosim.scenario import CybercarSpec, LocalisationSpec, PedestrianReactionSpec, VehicleSpec
from cosim.world.faults import NO_FAULTS, SensorFaults
from cosim.world.pedestrian_reaction import ReactionParams
from cosim.world.physics import VehicleParams
from cosim.world.sensors.gps import GpsParams, OutageZone
from cosim.world.sensors.gyro import GyroParams
from cosim.world.sensors.ladar import LadarParams
from cosim.world.sensors.proximity import ProximityParams, ring_layout
from cosim.world.vehicle import BodyConfig


def reaction_params(spec: PedestrianReactionSpec) -> ReactionParams | None:
    """How pedestrians react to the cybercars; None when they do not (SUMO's model alone)."""
    if not spec.enabled:
        return None
    return ReactionParams(clearance_m=spec.clearance_m,
                          reaction_distance_m=spec.reaction_distance_m,
                          approach_time_s=spec.approach_time_s,
                          step_aside_speed_mps=spec.step_aside_speed_mps,
                          yield_time_s=spec.yield_time_s, give_up_s=spec.give_up_s)


def vehicle_params(spec: VehicleSpec) -> VehicleParams:
    """The true vehicle's geometry and actuator limits in SI units (radians)."""
    return VehicleParams(
        wheelbase_m=spec.wheelbase_m,
        length_m=spec.length_m,
        width_m=spec.width_m,
        rear_overhang_m=spec.rear_overhang_m,
        max_steer_rad=math.radians(spec.max_steer_deg),
        max_steer_rate_radps=math.radians(spec.max_steer_rate_degps),
        steer_time_constant_s=spec.steer_time_constant_s,
        max_accel_mps2=spec.max_accel_mps2,
        max_brake_mps2=spec.max_brake_mps2,
        accel_time_constant_s=spec.accel_time_constant_s,
        max_speed_mps=spec.max_speed_mps,
    )


def calibration_time_s(spec: CybercarSpec) -> float:
    """How long the cybercar stands at its departure while its filter learns the gyro bias
    [s]: none for a mode that reads a perfect pose sensor."""
    loc = spec.localisation
    return 0.0 if localisation_mode(loc.mode).pose_sensor else loc.calibration_s


def onboard_config(spec: CybercarSpec, clock: Clock, pole_diameter_m: float = 0.05
                   ) -> OnboardConfig:
    """What the onboard software of a cybercar is configured with (nominal values only).

    Raises:
        LawConfigError: its anticollision law cannot be loaded.
    """
    vehicle = vehicle_params(spec.vehicle)
    g = spec.guidance
    loc = spec.localisation
    m = loc.model
    anticollision = anticollision_config(spec)
    ladar = spec.sensors.ladar
    steering_response_s = vehicle.steer_time_constant_s + 1.0 / g.steer_kp_per_s
    model = FilterModel(
        wheelbase_m=vehicle.wheelbase_m,
        steering_noise_rad=math.radians(m.steering_noise_deg),
        turn_noise_fraction=m.turn_noise_fraction,
        position_noise_m_per_sqrt_m=m.position_noise_m_per_sqrt_m,
        odometry_scale_std=m.odometry_scale_std,
        gyro_noise_radps=math.radians(m.gyro_noise_degps),
        gyro_bias_std_radps=math.radians(m.gyro_bias_std_degps),
        gyro_bias_walk_radps_per_sqrt_s=math.radians(m.gyro_bias_walk_degps_per_sqrt_s),
        gyro_scale_std=m.gyro_scale_std,
        gps_bias_std_m=m.gps_bias_std_m,
        gps_bias_time_constant_s=m.gps_bias_time_constant_s,
        gps_noise_std_m=m.gps_noise_std_m,
    )
    sensor = SensorGeometry(ladar.mount_x_m, ladar.mount_y_m, m.pole_range_std_m,
                            math.radians(m.pole_bearing_std_deg), ladar.max_range_m)
    return OnboardConfig(
        localisation=LocalisationConfig(
            mode=loc.mode, model=model, sensor=sensor, pole_radius_m=0.5 * pole_diameter_m,
            gate_probability=m.gate_probability,
            relocalise_after_scans=m.relocalise_after_scans,
            initial_position_std_m=loc.initial_position_std_m,
            initial_heading_std_rad=math.radians(loc.initial_heading_std_deg),
            integrity=integrity_config(loc)),
        calibration_s=calibration_time_s(spec),
        odometry=OdometryCalibration(vehicle.wheelbase_m, spec.sensors.encoder.wheel_radius_m,
                                     spec.sensors.encoder.counts_per_rev),
        planner=PlannerConfig(g.lookahead_min_m, g.lookahead_time_s,
                              lead_time_s=0.5 * steering_response_s,
                              anticollision=anticollision),
        tracker=(TrackerConfig(ladar.mount_x_m, ladar.mount_y_m)
                 if anticollision is not None else None),
        controller=ControllerConfig(
            k_xy=g.k_xy, k_psi=g.k_psi, steer_kp_per_s=g.steer_kp_per_s,
            steer_ki_per_s2=g.steer_ki_per_s2, speed_kp_per_s=g.speed_kp_per_s,
            speed_ki_per_s2=g.speed_ki_per_s2, wheelbase_m=vehicle.wheelbase_m,
            max_steer_rad=vehicle.max_steer_rad,
            max_steer_rate_radps=vehicle.max_steer_rate_radps,
            steering_response_s=steering_response_s,
            lateral_accel_max_mps2=g.lateral_accel_max_mps2,
            max_accel_mps2=min(vehicle.max_accel_mps2, g.accel_comfort_mps2),
            max_brake_mps2=vehicle.max_brake_mps2, anticollision=anticollision,
            end_brake_mps2=0.8 * g.decel_comfort_mps2),
        base_rate_hz=clock.base_rate_hz,
        planning_divider=clock.divider("planning"),
        progress=ProgressConfig(g.stall_timeout_s),
    )


def integrity_config(spec: LocalisationSpec) -> IntegrityConfig | None:
    """Integrity monitoring of a cybercar's pose (None when it is off)."""
    i, mode = spec.integrity, localisation_mode(spec.mode)
    enabled = i.enabled if i.enabled is not None else mode.monitored
    if not enabled or mode.pose_sensor:
        return None
    return IntegrityConfig(i.caution_position_std_m, i.stop_position_std_m,
                           i.caution_speed_mps, i.window, i.max_outside_gate)


def anticollision_config(spec: CybercarSpec) -> AnticollisionConfig | None:
    """The anticollision law of a cybercar (None when it is off).

    Raises:
        LawConfigError: a law that cannot be loaded (see `cosim.onboard.laws.resolve_law`).
    """
    a = spec.anticollision
    if not a.enabled or a.law == OFF:
        return None
    vehicle = vehicle_params(spec.vehicle)
    return AnticollisionConfig(
        enabled=True, law=choose_law(a.law, a.params), outline=vehicle.outline,
        cruise_speed_mps=spec.cruise_speed_mps, max_braking_mps2=vehicle.max_brake_mps2,
        margin_m=a.corridor_margin_m,
        min_distance_m=a.min_distance_m, reaction_time_s=a.reaction_time_s,
        braking_mps2=a.braking_mps2, range_m=a.range_m, prediction_s=a.prediction_s,
        restart_delay_s=a.restart_delay_s, scan_timeout_s=a.scan_timeout_s,
        proximity_groups=(tuple(t.group for t in ring_layout(vehicle))
                          if spec.sensors.proximity.enabled else ()),
        proximity_hold_m=a.proximity_hold_m, proximity_stop_m=a.proximity_stop_m)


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


def body_config(spec: CybercarSpec, faults: SensorFaults = NO_FAULTS) -> BodyConfig:
    """The true vehicle and its sensors, with their faults."""
    enc, pot, v = spec.sensors.encoder, spec.sensors.steering, spec.vehicle
    return BodyConfig(
        id=spec.id, vehicle=vehicle_params(v), counts_per_rev=enc.counts_per_rev,
        wheel_radius_true_m=enc.wheel_radius_true_m,
        steering_offset_rad=math.radians(pot.offset_deg),
        steering_noise_rad=math.radians(pot.noise_deg),
        steering_resolution_rad=math.radians(pot.resolution_deg),
        gyro=gyro_params(spec, faults), gps=gps_params(spec, faults), ladar=ladar_params(spec),
        proximity=proximity_params(spec) if spec.sensors.proximity.enabled else None,
        pose_sensor=localisation_mode(spec.localisation.mode).pose_sensor,
        placement_std_m=v.placement_std_m,
        placement_heading_std_rad=math.radians(v.placement_heading_std_deg), faults=faults)
