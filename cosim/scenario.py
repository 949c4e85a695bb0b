"""Scenario files: the typed schema, and loading a file into it with one-line errors.

A scenario is a YAML file validated against `Scenario` (pydantic, unknown keys refused,
numbers range-checked, strict types). Relative paths inside it are resolved against the
directory of the scenario file. Angles are given in degrees in the file (`*_deg`) and
converted to radians when the schema hands parameters to the code.

The sections' building blocks live in `cosim.spec`, the fault and event kinds in
`cosim.faults` and `cosim.events` (one module per kind, registered by name: the `faults` and
`events` lists hold any registered kind), the YAML reading in `cosim.yaml_input`, the error
messages in `cosim.input_errors` and the input fingerprint in `cosim.fingerprint`; their
public names are importable from here as well.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Annotated, Any, Self

from pydantic import Field, ValidationError, ValidationInfo, field_validator, model_validator

from cosim.clock import BASE_RATE_HZ, ticks_per_step
from cosim.errors import InputError
from cosim.events import EVENTS as EVENTS
from cosim.events import Event as Event
from cosim.events import EventSpec as EventSpec
from cosim.events import TimeToArrivalTrigger as TimeToArrivalTrigger
from cosim.events import TimeTrigger as TimeTrigger
from cosim.events import Trigger as Trigger
from cosim.events.parked_vehicle import ParkedVehicleEvent as ParkedVehicleEvent
from cosim.events.pedestrian_along_path import PedestrianAlongPathEvent as PedestrianAlongPathEvent
from cosim.events.pedestrian_crossing import PedestrianCrossingEvent as PedestrianCrossingEvent
from cosim.events.stopped_vehicle import StoppedVehicleEvent as StoppedVehicleEvent
from cosim.faults import FAULTS as FAULTS
from cosim.faults import Fault as Fault
from cosim.faults import FaultSpec as FaultSpec
from cosim.faults.encoder_slip import EncoderSlipFault as EncoderSlipFault
from cosim.faults.gps_multipath import GpsMultipathFault as GpsMultipathFault
from cosim.faults.gps_outage import GpsOutageFault as GpsOutageFault
from cosim.faults.gyro_stuck import GyroStuckFault as GyroStuckFault
from cosim.faults.ladar_dropout import LadarDropoutFault as LadarDropoutFault
from cosim.faults.poles_missing import PolesMissingFault as PolesMissingFault
from cosim.faults.poles_moved import PolesMovedFault as PolesMovedFault
from cosim.faults.reflective_jackets import ReflectiveJacketsFault as ReflectiveJacketsFault
from cosim.faults.spurious_reflectors import SpuriousReflectorsFault as SpuriousReflectorsFault
from cosim.fingerprint import file_sha256 as file_sha256
from cosim.fingerprint import input_files as input_files
from cosim.fingerprint import input_fingerprint as input_fingerprint
from cosim.input_errors import input_error
from cosim.registry import LOCALISATION_MODES, check_law_name
from cosim.spec import EdgeId as EdgeId
from cosim.spec import Identifier as Identifier
from cosim.spec import InputFile as InputFile
from cosim.spec import StrictModel as StrictModel
from cosim.spec import TimeWindow as TimeWindow
from cosim.spec import Zone as Zone
from cosim.yaml_input import read_yaml
from cosim.yaml_input import set_field as set_field

# ----------------------------------------------------------------------------- sections


class RouteSpec(StrictModel):
    """The route of a cybercar: a pair of edges to route between, or an explicit edge list."""

    from_edge: EdgeId | None = None
    """Edge where the route starts (routed with SUMO's network for the cybercar class)."""
    to_edge: EdgeId | None = None
    """Edge where the route ends."""
    edges: list[EdgeId] | None = Field(default=None, min_length=1)
    """Explicit list of consecutive edges (instead of from_edge/to_edge)."""
    loop: bool = False
    """Drive the route again and again: its last edge must lead into its first."""

    @model_validator(mode="after")
    def _one_form(self) -> Self:
        pair = self.from_edge is not None or self.to_edge is not None
        if pair and self.edges is not None:
            raise ValueError("give either from_edge/to_edge or edges, not both")
        if not pair and self.edges is None:
            raise ValueError("give from_edge and to_edge, or edges")
        if pair and (self.from_edge is None or self.to_edge is None):
            raise ValueError("from_edge and to_edge go together")
        return self


LocalisationMode = Annotated[str, LOCALISATION_MODES]
"""A registered localisation mode, by name (`cosim.onboard.localisation.register_mode`)."""


class FilterModelSpec(StrictModel):
    """What the onboard pose filter assumes about its sensors (its tuning).

    The defaults describe the default sensors honestly; change them to study a filter whose
    model does not match its sensors.
    """

    steering_noise_deg: float = Field(0.04, gt=0.0, le=5.0)
    """Steering-reading error behind the odometric heading increment [deg]."""
    turn_noise_fraction: float = Field(0.01, ge=0.0, le=1.0)
    """Error of the odometric heading increment in bends, as a fraction of it."""
    position_noise_m_per_sqrt_m: float = Field(0.001, ge=0.0, le=1.0)
    """Odometric position error growth, along and across the path [m/sqrt(m)]."""
    odometry_scale_std: float = Field(0.01, ge=0.0, le=0.2)
    """Prior uncertainty of the odometric scale (wheel radius) error (fraction)."""
    gyro_noise_degps: float = Field(0.1, gt=0.0, le=10.0)
    """White noise of one gyro reading [deg/s]."""
    gyro_bias_std_degps: float = Field(1.0, gt=0.0, le=10.0)
    """Prior uncertainty of the gyro bias [deg/s]."""
    gyro_bias_walk_degps_per_sqrt_s: float = Field(0.005, ge=0.0, le=1.0)
    """Random walk of the gyro bias [deg/s/sqrt(s)]."""
    gyro_scale_std: float = Field(0.005, ge=0.0, le=0.2)
    """Prior uncertainty of the gyro's scale-factor error (fraction)."""
    gps_bias_std_m: float = Field(2.5, gt=0.0, le=100.0)
    """Correlated GPS error per axis, modelled as a Gauss-Markov state [m]."""
    gps_bias_time_constant_s: float = Field(60.0, gt=0.0, le=3600.0)
    """Correlation time of that error [s]."""
    gps_noise_std_m: float = Field(0.4, gt=0.0, le=100.0)
    """White GPS error per axis [m]."""
    pole_range_std_m: float = Field(0.021, gt=0.0, le=1.0)
    """Range error of a pole seen by one beam [m] (k beams: divided by sqrt(k))."""
    pole_bearing_std_deg: float = Field(0.055, gt=0.0, le=5.0)
    """Bearing error of a pole detection [deg]."""
    gate_probability: float = Field(0.99, gt=0.5, lt=1.0)
    """Probability of the chi-square gates of pole matching and GPS updates."""
    relocalise_after_scans: int = Field(10, ge=1, le=1000)
    """Scans in a row with poles seen but none matched before the filter admits it is lost
    and widens its position uncertainty to re-acquire them."""


class IntegritySpec(StrictModel):
    """When the pose can be trusted, from the filter's covariance and its pole innovations.

    A pose whose position uncertainty grows beyond `caution_position_std_m` slows the
    cybercar down; beyond `stop_position_std_m` it stops on its path until pole matches
    bring the uncertainty back. Pole detections near a database pole but outside the gate
    are counted: when too many of the latest ones disagree with the pose (spread over
    several poles, so that one misplaced pole is not enough), the filter admits it is lost.
    """

    enabled: bool | None = None
    """Watch the pose (default: on in `ekf` mode; off in the other modes, whose drift is
    what ablation studies look at)."""
    caution_position_std_m: float = Field(0.2, gt=0.0, le=100.0)
    """Position uncertainty (1 sigma, largest axis) above which the cybercar slows down [m]."""
    stop_position_std_m: float = Field(0.3, gt=0.0, le=100.0)
    """Position uncertainty above which it stops on its path [m] (3 sigma: 0.9 m, about
    the clearance of a golf cart in a 3 m lane)."""
    caution_speed_mps: float = Field(1.0, gt=0.0, le=20.0)
    """Speed limit while the pose is uncertain [m/s]."""
    window: int = Field(10, ge=2, le=1000)
    """Latest pole detections near a database pole that the consistency test looks at."""
    max_outside_gate: int = Field(5, ge=1, le=1000)
    """How many of them may fall outside the gate before the pose is declared inconsistent
    with the map (at a 0.99 gate, 5 of 10 by chance: once in 40 million windows)."""

    @model_validator(mode="after")
    def _ordered(self) -> Self:
        if self.caution_position_std_m >= self.stop_position_std_m:
            raise ValueError("caution_position_std_m must be below stop_position_std_m")
        if self.max_outside_gate > self.window:
            raise ValueError("max_outside_gate cannot exceed window")
        return self


class LocalisationSpec(StrictModel):
    """How the cybercar estimates its pose."""

    mode: LocalisationMode = "ekf"
    """`ekf`: odometry, gyro, GPS and pole matching; `gps_odometry`: no poles; `odometry`:
    dead reckoning from encoder, steering and gyro; `ground_truth`: a perfect pose sensor
    (for ablation studies)."""
    calibration_s: float = Field(5.0, ge=0.0, le=600.0)
    """Time the cybercar stands still after departure while the filter learns the gyro bias
    [s]."""
    initial_position_std_m: float = Field(0.1, gt=0.0, le=100.0)
    """Uncertainty of the starting position the software is given [m]."""
    initial_heading_std_deg: float = Field(0.5, gt=0.0, le=180.0)
    """Uncertainty of the starting heading [deg]."""
    model: FilterModelSpec = FilterModelSpec()
    """Noise model of the pose filter."""
    integrity: IntegritySpec = IntegritySpec()
    """Integrity monitoring: when the pose is trusted, and what the cybercar does when not."""


class VehicleSpec(StrictModel):
    """True geometry and actuator limits of a cybercar (golf-cart defaults)."""

    wheelbase_m: float = Field(1.65, gt=0.5, le=5.0)
    """Distance from the rear axle to the front axle [m]."""
    length_m: float = Field(2.4, gt=0.5, le=10.0)
    """Overall length [m]."""
    width_m: float = Field(1.2, gt=0.3, le=3.0)
    """Overall width [m]."""
    rear_overhang_m: float = Field(0.35, ge=0.0, le=3.0)
    """Rear bumper to rear axle [m]."""
    max_steer_deg: float = Field(35.0, gt=1.0, le=60.0)
    """Steering limit either side [deg]."""
    max_steer_rate_degps: float = Field(60.0, gt=1.0, le=720.0)
    """Steering motor rate limit [deg/s]."""
    steer_time_constant_s: float = Field(0.08, ge=0.0, le=2.0)
    """First-order lag of the steering motor [s]."""
    max_accel_mps2: float = Field(1.5, gt=0.0, le=10.0)
    """Traction limit [m/s^2]."""
    max_brake_mps2: float = Field(4.0, gt=0.0, le=12.0)
    """Braking limit [m/s^2]."""
    accel_time_constant_s: float = Field(0.25, ge=0.0, le=5.0)
    """First-order lag of traction and brakes [s]."""
    max_speed_mps: float = Field(5.0, gt=0.0, le=20.0)
    """Top speed [m/s]."""
    placement_std_m: float = Field(0.1, ge=0.0, le=10.0)
    """How far from the first pose of its path the vehicle truly stands at departure, per
    axis [m]."""
    placement_heading_std_deg: float = Field(0.5, ge=0.0, le=45.0)
    """Heading error of that placement [deg]."""

    @model_validator(mode="after")
    def _fits(self) -> Self:
        if self.rear_overhang_m + self.wheelbase_m >= self.length_m:
            raise ValueError(
                "rear_overhang_m + wheelbase_m must be shorter than length_m "
                f"({self.rear_overhang_m} + {self.wheelbase_m} >= {self.length_m})"
            )
        return self


class EncoderSpec(StrictModel):
    """Quadrature encoder on the rear differential."""

    counts_per_rev: int = Field(2048, ge=16, le=1_000_000)
    """Quadrature counts per wheel revolution (4 x the lines of the disc)."""
    wheel_radius_m: float = Field(0.23, gt=0.05, le=1.0)
    """Nominal rolling radius the onboard software assumes [m]."""
    wheel_radius_true_m: float = Field(0.231, gt=0.05, le=1.0)
    """True rolling radius [m] (tyre wear, load): a 0.4 % odometric scale error by default."""


class SteeringSensorSpec(StrictModel):
    """Steering potentiometer and its ADC."""

    offset_deg: float = Field(0.0, ge=-10.0, le=10.0)
    """Constant mounting offset [deg]."""
    noise_deg: float = Field(0.05, ge=0.0, le=5.0)
    """Standard deviation of the white reading noise [deg]."""
    resolution_deg: float = Field(0.07, ge=0.0, le=5.0)
    """ADC step [deg] (0: no quantisation); 0.07 deg is 10 bits over +-35 deg."""


class GyroSpec(StrictModel):
    """Yaw-rate gyro (Murata Gyrostar class), read at 30 Hz."""

    turn_on_bias_std_degps: float = Field(1.0, ge=0.0, le=10.0)
    """Standard deviation of the bias at power-on [deg/s]."""
    bias_walk_degps_per_sqrt_s: float = Field(0.005, ge=0.0, le=1.0)
    """Random walk of the bias [deg/s/sqrt(s)]."""
    noise_std_degps: float = Field(0.1, ge=0.0, le=10.0)
    """White noise of one reading [deg/s]."""
    scale_error_std: float = Field(0.005, ge=0.0, le=0.2)
    """Standard deviation of the scale-factor error (fraction)."""


class GpsSpec(StrictModel):
    """GPS receiver (Trimble Lassen SK8 class), 1 Hz."""

    bias_std_m: float = Field(2.5, ge=0.0, le=100.0)
    """Correlated (first-order Gauss-Markov) error per axis [m]."""
    bias_time_constant_s: float = Field(60.0, gt=0.0, le=3600.0)
    """Correlation time of that error [s]."""
    noise_std_m: float = Field(0.4, ge=0.0, le=100.0)
    """White error per axis [m]."""
    latency_s: float = Field(0.0, ge=0.0, le=5.0)
    """Delay of each fix [s]."""
    course_min_distance_m: float = Field(3.0, gt=0.0, le=100.0)
    """Shortest move between two fixes for the course to be reported [m]."""
    outages: list[TimeWindow] = []  # noqa: RUF012 (a pydantic default: copied)
    """Time windows without fixes."""
    outage_zones: list[Zone] = []  # noqa: RUF012 (a pydantic default: copied)
    """Places without fixes (urban canyons)."""


class LadarSpec(StrictModel):
    """Laser scanner (IBEO class), 10 Hz."""

    fov_deg: float = Field(180.0, gt=1.0, le=360.0)
    """Field of view, centred ahead [deg]."""
    step_deg: float = Field(0.25, gt=0.01, le=5.0)
    """Angle between beams [deg]."""
    max_range_m: float = Field(20.0, gt=1.0, le=200.0)
    """Largest range [m]."""
    range_noise_m: float = Field(0.02, ge=0.0, le=1.0)
    """Range noise standard deviation [m]."""
    range_resolution_m: float = Field(0.0039, ge=0.0, le=0.5)
    """Range quantisation [m]."""
    mount_x_m: float = Field(1.95, ge=-5.0, le=10.0)
    """Scanner position ahead of the rear axle [m]."""
    mount_y_m: float = Field(0.0, ge=-3.0, le=3.0)
    """Scanner position left of the centre line [m]."""


class ProximitySpec(StrictModel):
    """Ultrasonic proximity ring (12 transducers: 3 front, 3 each side, 3 rear), 10 Hz."""

    enabled: bool = True
    """Fit the ring (its readings guard the blind zone of the LADAR beside the vehicle)."""
    max_range_m: float = Field(2.0, gt=0.2, le=6.0)
    """Farthest echo reported [m]."""
    half_angle_deg: float = Field(30.0, gt=1.0, le=80.0)
    """Half the opening of a transducer's cone [deg]."""
    noise_m: float = Field(0.01, ge=0.0, le=0.5)
    """Range noise standard deviation [m]."""


class SensorsSpec(StrictModel):
    """The cybercar's sensors (each with its own random generator)."""

    encoder: EncoderSpec = EncoderSpec()
    """Rear-differential encoder."""
    steering: SteeringSensorSpec = SteeringSensorSpec()
    """Steering potentiometer."""
    gyro: GyroSpec = GyroSpec()
    """Yaw-rate gyro."""
    gps: GpsSpec = GpsSpec()
    """GPS receiver."""
    ladar: LadarSpec = LadarSpec()
    """Laser scanner."""
    proximity: ProximitySpec = ProximitySpec()
    """Ultrasonic proximity ring."""


class GuidanceSpec(StrictModel):
    """Target planning (10 Hz), tracking law (eq. 10-11) and PI loops (eq. 12, 30 Hz)."""

    lookahead_min_m: float = Field(1.5, gt=0.2, le=20.0)
    """Shortest distance from the vehicle to the target pose along the path [m]."""
    lookahead_time_s: float = Field(0.55, ge=0.0, le=5.0)
    """Lookahead distance per unit of speed [s]: lookahead = max(min, time * v)."""
    k_xy: float = Field(1.6, ge=0.0, le=2.0)
    """Lateral gain of the tracking law, normalised by the lookahead (K_xy * lookahead)."""
    k_psi: float = Field(0.2, ge=0.0, le=1.0)
    """Heading gain of the tracking law, normalised by the lookahead (K_psi * lookahead)."""
    steer_kp_per_s: float = Field(8.0, gt=0.0, le=100.0)
    """Proportional gain of the steering PI: steering rate per steering error [1/s]."""
    steer_ki_per_s2: float = Field(4.0, ge=0.0, le=100.0)
    """Integral gain of the steering PI [1/s^2]."""
    speed_kp_per_s: float = Field(1.2, gt=0.0, le=20.0)
    """Proportional gain of the speed PI: acceleration per speed error [1/s]."""
    speed_ki_per_s2: float = Field(0.3, ge=0.0, le=20.0)
    """Integral gain of the speed PI [1/s^2]."""
    lateral_accel_max_mps2: float = Field(1.0, gt=0.05, le=5.0)
    """Largest lateral acceleration the speed profile allows in curves [m/s^2]."""
    accel_comfort_mps2: float = Field(0.8, gt=0.05, le=5.0)
    """Largest acceleration the speed loop asks for [m/s^2]."""
    decel_comfort_mps2: float = Field(1.0, gt=0.05, le=5.0)
    """Deceleration the speed profile plans with (curves, end of path) [m/s^2]."""
    stall_timeout_s: float = Field(10.0, gt=0.0, le=3600.0)
    """With nothing holding it back (no obstacle in its corridor, no degraded mode, not at
    the end), a cybercar whose position along its path has not advanced 0.5 m in this time
    has stalled: it stops for good, with a `degraded` event of reason `stalled` [s]."""
    turn_radius_margin: float = Field(0.15, ge=0.0, le=2.0)
    """Paths turn no tighter than the vehicle's turning radius times (1 + this): the
    steering keeps some lock in hand to correct errors in the tightest bends."""

    @model_validator(mode="after")
    def _arc_exact(self) -> Self:
        if not 0.5 <= 0.5 * self.k_xy + self.k_psi <= 1.5:
            raise ValueError(
                "k_xy / 2 + k_psi must be close to 1 (between 0.5 and 1.5) for the law to "
                f"hold a constant-curvature path; got {0.5 * self.k_xy + self.k_psi:.2f}"
            )
        return self


class AnticollisionSpec(StrictModel):
    """The LADAR-based anticollision of the target planning (10 Hz)."""

    enabled: bool = True
    """Slow down and stop for obstacles on the path (`false`: as `law: off`)."""
    law: str = "stop_in_corridor"
    """The law that decides the speed the obstacles allow: `stop_in_corridor` (stop short
    of anything in the corridor ahead, move off once it has stayed clear), `careful`
    (anticipate: predicted paths of the road users, passing speed from the lateral
    clearance, following, comfortable braking), `off` (no anticollision), a law registered
    by a package (entry point `cosim.anticollision_laws`), or `package.module:Class`."""
    params: dict[str, float | int | bool | str | list[float]] = Field(default_factory=dict)
    """Parameters passed to the law's constructor by name."""
    min_distance_m: float = Field(1.5, ge=0.2, le=20.0)
    """Gap kept from an obstacle when stopped (minimum collision distance) [m]."""
    corridor_margin_m: float = Field(0.4, ge=0.0, le=3.0)
    """Corridor width beyond the vehicle's half width, each side [m]."""
    reaction_time_s: float = Field(0.3, ge=0.0, le=3.0)
    """Reaction time of the stopping-distance law [s]."""
    braking_mps2: float = Field(2.5, gt=0.1, le=10.0)
    """Deceleration the law plans with [m/s^2]; above it the emergency brake is used."""
    range_m: float = Field(20.0, gt=1.0, le=200.0)
    """How far ahead obstacles count [m]."""
    prediction_s: float = Field(3.0, ge=0.0, le=20.0)
    """How far ahead the tracks of moving obstacles are continued [s]."""
    restart_delay_s: float = Field(1.0, ge=0.0, le=30.0)
    """Time the corridor must stay clear before a stopped cybercar moves off [s]."""
    scan_timeout_s: float = Field(0.35, gt=0.1, le=10.0)
    """With no scan for this long the corridor cannot be watched: the cybercar stops
    (comfortably, on its path) until scans come back [s]."""
    proximity_hold_m: float = Field(0.4, ge=0.0, le=3.0)
    """A stopped cybercar does not move off while the proximity ring reads anything nearer
    than this ahead or beside it [m]."""
    proximity_stop_m: float = Field(0.25, ge=0.0, le=3.0)
    """A moving cybercar stops when the ring reads anything nearer than this ahead of it
    [m]."""

    @field_validator("law", mode="before")
    @classmethod
    def _off_is_a_name(cls, value: Any) -> Any:
        # YAML 1.1 reads a bare `off` as false: `law: off` and `--set ...law=off` mean the
        # law named off
        return "off" if value is False else value

    @field_validator("law")
    @classmethod
    def _known_law(cls, name: str) -> str:
        return check_law_name(name)

    @model_validator(mode="after")
    def _stop_within_hold(self) -> Self:
        if self.proximity_stop_m > self.proximity_hold_m:
            raise ValueError(
                "proximity_stop_m must not exceed proximity_hold_m (a cybercar would move "
                f"off only to stop again); got {self.proximity_stop_m} > "
                f"{self.proximity_hold_m}")
        return self


class CybercarSpec(StrictModel):
    """One automated vehicle."""

    id: Identifier
    """Vehicle id, also its SUMO vehicle id."""
    route: RouteSpec
    """Where it drives."""
    depart_s: float = Field(0.0, ge=0.0)
    """Departure time [s]."""
    cruise_speed_mps: float = Field(4.0, gt=0.0, le=20.0)
    """Speed the cybercar drives at where the path allows it [m/s]."""
    localisation: LocalisationSpec = LocalisationSpec()
    """How it estimates its pose."""
    vehicle: VehicleSpec = VehicleSpec()
    """Its true geometry and actuators."""
    sensors: SensorsSpec = SensorsSpec()
    """Its sensors."""
    guidance: GuidanceSpec = GuidanceSpec()
    """Its guidance and control gains."""
    anticollision: AnticollisionSpec = AnticollisionSpec()
    """Its anticollision law."""

    @model_validator(mode="after")
    def _braking_within_the_brakes(self) -> Self:
        if self.anticollision.braking_mps2 > self.vehicle.max_brake_mps2:
            raise ValueError(
                f"anticollision.braking_mps2 {self.anticollision.braking_mps2} exceeds the "
                f"vehicle's max_brake_mps2 {self.vehicle.max_brake_mps2}"
            )
        return self

    @model_validator(mode="after")
    def _cruise_within_top_speed(self) -> Self:
        if self.cruise_speed_mps > self.vehicle.max_speed_mps:
            raise ValueError(
                f"cruise_speed_mps {self.cruise_speed_mps} exceeds the vehicle's "
                f"max_speed_mps {self.vehicle.max_speed_mps}"
            )
        return self


class PedestrianReactionSpec(StrictModel):
    """How SUMO's pedestrians react to the cybercars' true bodies, on top of SUMO's own
    model (`cosim.world.pedestrian_reaction`): within `reaction_distance_m` of a cybercar,
    a pedestrian walking towards it slows down, waits short of `clearance_m`, or steps round
    it where SUMO allows a person to be moved; off, SUMO's model alone moves them."""

    enabled: bool = True
    """React to the cybercars; false leaves the pedestrians to SUMO's model alone."""
    clearance_m: float = Field(0.5, ge=0.0, le=3.0)
    """Least distance a pedestrian's own step leaves between its body and a cybercar's
    body [m]."""
    reaction_distance_m: float = Field(5.0, gt=0.0, le=30.0)
    """Pedestrians nearer than this to a cybercar's body react to it [m]."""
    approach_time_s: float = Field(1.0, gt=0.0, le=10.0)
    """A pedestrian walking towards a cybercar walks at most its free distance divided by
    this: it slows down as it comes near [s]."""
    step_aside_speed_mps: float = Field(0.5, ge=0.0, le=2.0)
    """Speed at which a pedestrian held in front of a cybercar steps round it [m/s]."""
    yield_time_s: float = Field(2.0, ge=0.0, le=10.0)
    """A pedestrian does not step into the space a moving cybercar covers in this time
    [s]; 0: it keeps clear of the cybercar's body only."""
    give_up_s: float = Field(10.0, gt=0.0, le=3600.0)
    """A pedestrian held this long in front of a cybercar it cannot be moved round (SUMO
    cannot move persons on walking areas and crossings) goes another way: it leaves the
    simulation [s] (counted in the summary)."""


class DemandSpec(StrictModel):
    """SUMO background traffic, generated reproducibly from the scenario seed."""

    pedestrians_per_hour: float = Field(0.0, ge=0.0, le=100_000.0)
    """Pedestrians starting a walk per hour, between random sidewalk edges."""
    vehicles_per_hour: float = Field(0.0, ge=0.0, le=50_000.0)
    """Cars (`passenger` class) departing per hour, on random routable trips."""
    bicycles_per_hour: float = Field(0.0, ge=0.0, le=50_000.0)
    """Bicycles departing per hour, on random routable trips."""
    route_files: list[InputFile] = []  # noqa: RUF012 (a pydantic default: copied)
    """Extra SUMO route files, loaded as they are."""
    pedestrian_jam_time_s: float = Field(10.0, gt=0.0, le=3600.0)
    """Time a SUMO pedestrian blocked in a jam (by other pedestrians, or by a standing
    vehicle on a shared lane) waits before squeezing past [s]; SUMO's own default, 300 s,
    lets a pedestrian and a cybercar that wait for each other stand for five minutes."""
    pedestrian_reaction: PedestrianReactionSpec = PedestrianReactionSpec()
    """How pedestrians react to the cybercars."""


class Scenario(StrictModel):
    """A co-simulation scenario."""

    name: Identifier
    """Name of the scenario (letters, digits, `_ . -`); names the default run directory."""
    network: InputFile
    """The SUMO network (.net.xml), relative to the scenario file."""
    poles: InputFile | None = None
    """Reflective-pole layout (GeoJSON or CSV, see `cosim poles`): the poles that stand in the
    world, and the cybercars' GIS pole database."""
    duration_s: float = Field(600.0, gt=0.0, le=7 * 86_400.0)
    """Simulated time [s]; the background demand departs over it."""
    stop_at_s: float | None = Field(None, gt=0.0, le=7 * 86_400.0)
    """Stop the run at this time [s], at most `duration_s` (`cosim run --duration`): the
    demand is still made for `duration_s`, so the run is the beginning of the full run,
    record for record. None: run to `duration_s`."""
    seed: int = Field(1, ge=0, le=2**31 - 1)
    """Seed of every random generator of the run, SUMO's included."""
    step_length_s: float = Field(0.1, gt=0.0, le=1.0)
    """SUMO step [s]: a whole number of 1/30 s base ticks."""
    demand: DemandSpec = DemandSpec()
    """Background traffic."""
    cybercars: list[CybercarSpec] = Field(default_factory=list, max_length=500)
    """The automated vehicles."""
    events: list[Event] = Field(default_factory=list, max_length=1000)
    """Scripted pedestrians and vehicles, placed relative to a cybercar's path; each is a
    real SUMO person or vehicle moved by the co-simulation."""
    faults: list[Fault] = Field(default_factory=list, max_length=1000)
    """Sensor and map faults injected in the world (the onboard software is not told)."""

    @field_validator("faults")
    @classmethod
    def _faults_name_cybercars(cls, faults: list[FaultSpec], info: ValidationInfo
                               ) -> list[FaultSpec]:
        cars = {c.id for c in info.data.get("cybercars", [])}
        for i, fault in enumerate(faults):
            car = getattr(fault, "cybercar", None)
            if car is not None and car not in cars:
                raise ValueError(f"faults[{i}].cybercar: no cybercar {car!r} "
                                 f"(cybercars: {', '.join(sorted(cars)) or 'none'})")
            if fault.needs_poles and info.data.get("poles") is None:
                raise ValueError(f"faults[{i}]: {fault.kind} needs the scenario's poles")
        return faults

    @field_validator("events")
    @classmethod
    def _events_name_cybercars(cls, events: list[EventSpec], info: ValidationInfo
                               ) -> list[EventSpec]:
        cars = {c.id for c in info.data.get("cybercars", [])}
        ids: set[str] = set()
        for i, event in enumerate(events):
            if event.cybercar not in cars:
                raise ValueError(f"events[{i}].cybercar: no cybercar {event.cybercar!r} "
                                 f"(cybercars: {', '.join(sorted(cars)) or 'none'})")
            name = event.id or f"{event.kind}{i}"
            if name in ids or name in cars:
                raise ValueError(f"events[{i}].id: {name!r} is used twice")
            ids.add(name)
        return events

    @field_validator("stop_at_s")
    @classmethod
    def _stop_within_the_run(cls, value: float | None, info: ValidationInfo) -> float | None:
        duration = info.data.get("duration_s")
        if value is not None and duration is not None and value > duration:
            raise ValueError(f"stop_at_s {value:g} s is after the end of the run (duration_s "
                             f"{duration:g} s): a run can only be stopped early")
        return value

    @property
    def end_s(self) -> float:
        """When the run stops [s]: `stop_at_s`, or `duration_s` without it."""
        return self.stop_at_s if self.stop_at_s is not None else self.duration_s

    @field_validator("step_length_s")
    @classmethod
    def _whole_ticks(cls, value: float) -> float:
        ticks_per_step(value, BASE_RATE_HZ)
        return value

    @field_validator("cybercars")
    @classmethod
    def _distinct_and_in_time(
        cls, cars: list[CybercarSpec], info: ValidationInfo
    ) -> list[CybercarSpec]:
        has_poles = info.data.get("poles") is not None
        seen: set[str] = set()
        for i, car in enumerate(cars):
            if car.id in seen:
                raise ValueError(f"cybercars[{i}]: id {car.id!r} is used twice")
            seen.add(car.id)
            if car.localisation.mode == "ekf" and not has_poles:
                raise ValueError(
                    f"cybercars[{i}].localisation.mode: 'ekf' matches poles, but the scenario "
                    "has no pole layout (give 'poles:', or use mode gps_odometry)"
                )
        return cars

    @model_validator(mode="after")
    def _whole_steps(self) -> Scenario:
        """The run lasts whole SUMO steps, at least one, and each cybercar departs in one
        of them (at the first step that starts at or after its ``depart_s``)."""
        h = self.step_length_s
        for name, value in (("duration_s", self.duration_s), ("stop_at_s", self.stop_at_s)):
            if value is None:
                continue
            steps = value / h
            if steps < 1.0 - 1e-9:
                raise ValueError(f"{name}: {value:g} s is shorter than one SUMO step "
                                 f"(step_length_s {h:g} s)")
            # a step length is a whole number of ticks to 1e-9 (`ticks_per_step`), so
            # allow 1e-8 of the steps, and 1e-6 of a step at least: half a step is refused
            if abs(steps - round(steps)) > max(1e-6, 1e-8 * steps):
                raise ValueError(f"{name}: {value:.10g} s is not a whole number of SUMO steps "
                                 f"of {h:g} s (say {round(steps) * h:.10g} s)")
        last_step_s = (round(self.duration_s / h) - 1) * h
        for i, car in enumerate(self.cybercars):
            if car.depart_s > last_step_s + 1e-9:
                raise ValueError(
                    f"cybercars[{i}].depart_s: {car.id!r} departs at {car.depart_s:g} s, after "
                    f"the last step of the run has begun ({last_step_s:g} s; duration_s "
                    f"{self.duration_s:g} s): it would never drive")
        return self


FAULTS.used_by(Scenario)
LOCALISATION_MODES.used_by(LocalisationSpec)  # innermost first: each embeds the one before
LOCALISATION_MODES.used_by(CybercarSpec)
LOCALISATION_MODES.used_by(Scenario)
EVENTS.used_by(Scenario)


def load_scenario(path: str | Path, overrides: Mapping[str, Any] | None = None) -> Scenario:
    """Read and validate a scenario file.

    Args:
        path: the YAML file.
        overrides: fields replacing those of the file, by dotted path (see `set_field`),
            e.g. ``{"seed": 3, "cybercars.*.localisation.mode": "odometry"}``; validated
            like the file's own.

    Raises:
        InputError: naming the file, the line and the field, for any bad input.
    """
    path = Path(path)
    data, node = read_yaml(path)
    if not isinstance(data, dict):
        raise InputError("a scenario file must be a YAML mapping (key: value lines)",
                         source=path, line=1)
    for dotted, value in (overrides or {}).items():
        try:
            set_field(data, dotted, value)
        except InputError as exc:
            raise InputError(exc.message, source=path, field=exc.field) from None
    try:
        return Scenario.model_validate(data, context={"base_dir": path.parent.resolve()})
    except ValidationError as exc:
        raise input_error(exc, Scenario, path, node) from None


def scenario_json_schema() -> dict[str, Any]:
    """JSON Schema of scenario files."""
    return Scenario.model_json_schema()
