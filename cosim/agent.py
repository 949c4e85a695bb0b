"""One cybercar in a run: its world body, its onboard computer, and what is recorded of it.

The same agent runs inside the SUMO co-simulation (`cosim.simulation`) and on its own on a
test track without traffic (`cosim.track`): each base tick its sensors measure the truth,
the onboard computer answers with a command, physics integrates the tick, and one record
row is kept. The agent is the only place where truth and belief meet, and only to be
recorded side by side.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from enum import Enum
from typing import Any

import numpy as np
import pyarrow as pa

from cosim.clock import Clock
from cosim.onboard.anticollision import AnticollisionConfig
from cosim.onboard.cybercar import OnboardComputer, OnboardConfig
from cosim.onboard.guidance import PlannerConfig
from cosim.onboard.localisation import IntegrityConfig, LocalisationConfig, PoleObservation
from cosim.onboard.obstacles import TrackerConfig
from cosim.onboard.odometry import OdometryCalibration
from cosim.onboard.pole_matching import SensorGeometry
from cosim.onboard.pose_filter import FilterModel
from cosim.onboard.progress import ProgressConfig
from cosim.onboard.tracking import ControllerConfig
from cosim.scenario import CybercarSpec, LocalisationSpec
from cosim.world.central import PathFollower, PlannedPath
from cosim.world.contacts import ContactMonitor
from cosim.world.faults import NO_FAULTS, SensorFaults
from cosim.world.road_users import RoadUsers
from cosim.world.sensors.ladar import ScanScene, TruePoles, build_scene
from cosim.world.sensors.proximity import ring_layout
from cosim.world.vehicle import CybercarBody, placed_at_start
from poles_gis.database import PoleDatabase

TRAJECTORY_SCHEMA = pa.schema([
    ("t", pa.float64()),
    ("cybercar", pa.dictionary(pa.int32(), pa.string())),
    ("x", pa.float64()),
    ("y", pa.float64()),
    ("heading", pa.float64()),
    ("speed", pa.float64()),
    ("steering", pa.float64()),
    ("odometer", pa.float64()),
    ("path_offset", pa.float64()),
    ("est_x", pa.float64()),
    ("est_y", pa.float64()),
    ("est_heading", pa.float64()),
    ("var_x", pa.float64()),
    ("var_y", pa.float64()),
    ("var_heading", pa.float64()),
    ("cov_xy", pa.float64()),
    ("steering_cmd", pa.float64()),
    ("speed_cmd", pa.float64()),
    ("obstacle_gap", pa.float64()),
    ("emergency", pa.bool_()),
])
"""Columns of trajectories.parquet, one row per cybercar per base tick while it drives.

SI units, net frame: x, y of M [m], heading [rad], speed [m/s], steering [rad], odometer
(true distance since departure) [m], path_offset (true signed distance from the path, left
positive) [m]; est_* the onboard belief and var_*/cov_xy its covariance [m^2, rad^2];
*_cmd the tracking-law commands; obstacle_gap the onboard gap from the front bumper to the
nearest obstacle on the path [m] (NaN: none), emergency whether the emergency brake is on.
"""

NEIGHBOUR_SCHEMA = pa.schema([
    ("t", pa.float64()),
    ("cybercar", pa.dictionary(pa.int32(), pa.string())),
    ("other", pa.string()),
    ("kind", pa.dictionary(pa.int32(), pa.string())),
    ("x", pa.float64()),
    ("y", pa.float64()),
    ("heading", pa.float64()),
    ("speed", pa.float64()),
    ("length", pa.float64()),
    ("width", pa.float64()),
])
"""Columns of neighbours.parquet: the true road users around each cybercar, 10 Hz.

t [s]; the cybercar; the other road user's id and kind (`pedestrian` or its SUMO vehicle
class); its footprint centre x, y [m], heading [rad], speed [m/s], length and width [m]
(a pedestrian is a circle of diameter `width`).
"""

EMPTY_ROAD = RoadUsers.empty()
"""No road user around (a test track, or before SUMO has been read)."""


class Status(Enum):
    """Life of a cybercar in a run."""

    WAITING = "waiting"
    DRIVING = "driving"
    DONE = "done"


def onboard_config(spec: CybercarSpec, clock: Clock, pole_diameter_m: float = 0.05
                   ) -> OnboardConfig:
    """What the onboard software of a cybercar is configured with (nominal values only)."""
    vehicle = spec.vehicle.to_params()
    g = spec.guidance
    loc = spec.localisation
    m = loc.model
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
        calibration_s=loc.calibration_s if loc.mode != "ground_truth" else 0.0,
        odometry=OdometryCalibration(vehicle.wheelbase_m, spec.sensors.encoder.wheel_radius_m,
                                     spec.sensors.encoder.counts_per_rev),
        planner=PlannerConfig(g.lookahead_min_m, g.lookahead_time_s,
                              lead_time_s=0.5 * steering_response_s,
                              anticollision=anticollision_config(spec)),
        tracker=(TrackerConfig(ladar.mount_x_m, ladar.mount_y_m)
                 if spec.anticollision.enabled else None),
        controller=ControllerConfig(
            k_xy=g.k_xy, k_psi=g.k_psi, steer_kp_per_s=g.steer_kp_per_s,
            steer_ki_per_s2=g.steer_ki_per_s2, speed_kp_per_s=g.speed_kp_per_s,
            speed_ki_per_s2=g.speed_ki_per_s2, wheelbase_m=vehicle.wheelbase_m,
            max_steer_rad=vehicle.max_steer_rad,
            max_steer_rate_radps=vehicle.max_steer_rate_radps,
            steering_response_s=steering_response_s,
            lateral_accel_max_mps2=g.lateral_accel_max_mps2,
            max_accel_mps2=min(vehicle.max_accel_mps2, g.accel_comfort_mps2),
            max_brake_mps2=vehicle.max_brake_mps2, anticollision=anticollision_config(spec),
            end_brake_mps2=0.8 * g.decel_comfort_mps2),
        base_rate_hz=clock.base_rate_hz,
        planning_divider=clock.base_rate_hz // 10,
        progress=ProgressConfig(g.stall_timeout_s),
    )


def integrity_config(spec: LocalisationSpec) -> IntegrityConfig | None:
    """Integrity monitoring of a cybercar's pose (None when it is off)."""
    i = spec.integrity
    enabled = i.enabled if i.enabled is not None else spec.mode == "ekf"
    if not enabled or spec.mode == "ground_truth":
        return None
    return IntegrityConfig(i.caution_position_std_m, i.stop_position_std_m,
                           i.caution_speed_mps, i.window, i.max_outside_gate)


def anticollision_config(spec: CybercarSpec) -> AnticollisionConfig | None:
    """The anticollision law of a cybercar (None when it is off)."""
    a = spec.anticollision
    if not a.enabled:
        return None
    vehicle = spec.vehicle.to_params()
    return AnticollisionConfig(
        enabled=True, half_width_m=0.5 * vehicle.width_m,
        front_m=vehicle.rear_axle_to_front_m, rear_m=vehicle.rear_overhang_m,
        margin_m=a.corridor_margin_m,
        min_distance_m=a.min_distance_m, reaction_time_s=a.reaction_time_s,
        braking_mps2=a.braking_mps2, range_m=a.range_m, prediction_s=a.prediction_s,
        restart_delay_s=a.restart_delay_s, scan_timeout_s=a.scan_timeout_s,
        proximity_groups=(tuple(t.group for t in ring_layout(vehicle))
                          if spec.sensors.proximity.enabled else ()),
        proximity_hold_m=a.proximity_hold_m, proximity_stop_m=a.proximity_stop_m)


@dataclass
class CybercarAgent:
    """One cybercar: world body, onboard computer and bookkeeping."""

    spec: CybercarSpec
    planned: PlannedPath
    clock: Clock
    seed: int
    poles: TruePoles
    database: PoleDatabase | None
    onboard: OnboardComputer = field(init=False)
    follower: PathFollower = field(init=False)
    body: CybercarBody | None = None
    status: Status = Status.WAITING
    depart_time_s: float | None = None
    arrival_time_s: float | None = None
    contacts: ContactMonitor = field(default_factory=ContactMonitor)
    contact_log: list[dict[str, Any]] = field(default_factory=list)
    """The collision events of this cybercar."""
    users: RoadUsers = EMPTY_ROAD
    faults: SensorFaults = NO_FAULTS
    """What its sensors suffer (the scenario's faults)."""

    def __post_init__(self) -> None:
        diameter = (float(np.median(self.database.diameter_m))
                    if self.database is not None and len(self.database) else 0.05)
        self.onboard = OnboardComputer(onboard_config(self.spec, self.clock, diameter),
                                       self.database)
        self.follower = PathFollower(self.planned)

    @property
    def id(self) -> str:
        """The cybercar's id."""
        return self.spec.id

    def depart(self, t_s: float) -> None:
        """Stand the body at the start of the path and send the path to the vehicle."""
        path = self.planned.message
        start = placed_at_start(self.spec, float(path.x_m[0]), float(path.y_m[0]),
                                float(path.heading_rad[0]), self.seed)
        self.body = CybercarBody(self.spec, start, self.seed, self.clock.dt_s,
                                 self.clock.base_rate_hz, self.faults)
        self.status = Status.DRIVING
        self.depart_time_s = t_s
        self.onboard.receive(replace(path, t_s=t_s))

    def _scene(self) -> ScanScene:
        body = self.body
        assert body is not None
        state = body.state
        reach = body.ladar.params.max_range_m + body.ladar.params.mount_x_m + 1.0
        jackets = None
        if self.faults.jacket_fraction > 0.0:
            jackets = np.array([self.faults.wears_jacket(p) for p in self.users.person_ids],
                               dtype=bool)
        return build_scene(state.x_m, state.y_m, reach, self.poles, self.users, jackets)

    def tick(self, tick: int, t_s: float) -> tuple[Any, ...]:
        """One base tick: sense, think, act. Returns the record row of the tick."""
        body = self.body
        assert body is not None
        for message in body.sense(tick, t_s, self._scene):
            self.onboard.receive(message)
        command = self.onboard.tick(tick)
        state, odometer = body.state, body.odometer_m
        offset = self.follower.update(state.x_m, state.y_m)
        tel = self.onboard.telemetry()
        pose = tel.pose
        body.actuate(command)
        if pose is None:
            est: tuple[float, ...] = (math.nan,) * 7
        else:
            c = pose.covariance
            est = (pose.x_m, pose.y_m, pose.heading_rad, float(c[0, 0]), float(c[1, 1]),
                   float(c[2, 2]), float(c[0, 1]))
        target = tel.target
        gap = target.clearance.gap_m if target is not None else math.inf
        return (t_s, self.spec.id, state.x_m, state.y_m, state.heading_rad, state.speed_mps,
                state.steering_rad, odometer, offset, *est, tel.steering_cmd_rad,
                tel.speed_cmd_mps, gap if math.isfinite(gap) else math.nan, tel.emergency)

    def neighbour_rows(self, t_s: float) -> list[tuple[Any, ...]]:
        """Record rows of the road users around the cybercar now (truth)."""
        u = self.users
        rows: list[tuple[Any, ...]] = [
            (t_s, self.spec.id, u.vehicle_ids[i], u.vehicle_class[i], float(u.vehicle_x_m[i]),
             float(u.vehicle_y_m[i]), float(u.vehicle_heading_rad[i]),
             float(u.vehicle_speed_mps[i]), float(u.vehicle_length_m[i]),
             float(u.vehicle_width_m[i]))
            for i in range(len(u.vehicle_ids))]
        rows += [
            (t_s, self.spec.id, u.person_ids[i], "pedestrian", float(u.person_x_m[i]),
             float(u.person_y_m[i]), float(u.person_heading_rad[i]),
             float(u.person_speed_mps[i]), 2.0 * float(u.person_radius_m[i]),
             2.0 * float(u.person_radius_m[i]))
            for i in range(len(u.person_ids))]
        return rows

    def observations(self) -> list[PoleObservation]:
        """Pole observations of the onboard software since the last call."""
        return self.onboard.drain_observations()
