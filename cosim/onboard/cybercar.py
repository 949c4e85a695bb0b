"""The onboard computer of one cybercar: its tasks, its mailboxes, its one output.

Tasks, in the order they run within a base tick:

    perception       10 Hz  LADAR scan -> pole detections
    localisation     30 Hz  encoder + steering -> odometry; gyro, GPS, pole detections
                            (or, in `ground_truth` mode, pose fixes) -> belief
    target_planning  10 Hz  the scan's other returns + belief -> tracked obstacles;
                            belief + path + obstacles + proximity ring -> target pose
                            and allowed speed
    control          30 Hz  belief + target -> tracking law -> PI loops -> actuator command

Messages from the sensors and from central management are posted with `receive`; the
actuator command of the tick is returned by `tick`. On receiving its path the vehicle takes
the path's first pose as its starting belief and stands still for the calibration time, so
that the filter learns the gyro bias before the wheels turn.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

from cosim.clock import Rate
from cosim.messages import (
    ActuatorCommand,
    EncoderReading,
    GpsFix,
    GyroReading,
    LadarScan,
    PathMessage,
    PoseFix,
    ProximityReading,
    SteeringReading,
)
from cosim.onboard.guidance import PlannerConfig, Target, TargetPlanner
from cosim.onboard.integrity import Trust
from cosim.onboard.localisation import (
    LocalisationConfig,
    Localiser,
    PoleObservation,
    PoseEstimate,
    make_localiser,
)
from cosim.onboard.obstacles import (
    Obstacle,
    ObstacleTracker,
    ScanPoints,
    TrackerConfig,
    clusters,
    obstacle_points,
)
from cosim.onboard.odometry import Odometry, OdometryCalibration, OdometryIncrement
from cosim.onboard.perception import PoleDetection, pole_detections
from cosim.onboard.progress import ProgressConfig, ProgressWatch
from cosim.onboard.rtos import Mailbox, PeriodicTask, Scheduler
from cosim.onboard.tracking import Controller, ControllerConfig
from poles_gis.database import PoleDatabase

STALLED = "stalled"
"""The degraded-mode reason of a vehicle that made no progress while free to move."""

Message = (EncoderReading | SteeringReading | GyroReading | GpsFix | LadarScan | PoseFix
           | ProximityReading | PathMessage)


@dataclass(frozen=True, slots=True)
class OnboardConfig:
    """Everything the onboard software is configured with."""

    localisation: LocalisationConfig
    calibration_s: float
    odometry: OdometryCalibration
    planner: PlannerConfig
    controller: ControllerConfig
    base_rate_hz: int
    tracker: TrackerConfig | None
    """Obstacle tracking (None when anticollision is off)."""
    planning_divider: int
    """Perception and target planning run every `planning_divider` ticks (10 Hz at 30 Hz)."""
    progress: ProgressConfig | None
    """The progress watchdog (None: off)."""


@dataclass(frozen=True, slots=True)
class Telemetry:
    """What the onboard software believes and intends, for the recorder and the live view."""

    pose: PoseEstimate | None
    target: Target | None
    steering_cmd_rad: float
    speed_cmd_mps: float
    emergency: bool
    obstacles: Sequence[Obstacle]
    """The obstacles it tracks (net frame), as of its latest scan."""


class OnboardComputer:
    """Tasks and mailboxes of one cybercar's embedded software."""

    def __init__(self, config: OnboardConfig, database: PoleDatabase | None = None) -> None:
        self.config = config
        dt = 1.0 / config.base_rate_hz
        self.localiser: Localiser = make_localiser(config.localisation, database, dt)
        self.odometry = Odometry(config.odometry, dt)
        self.controller = Controller(config.controller, dt)
        self.encoder_box: Mailbox[EncoderReading] = Mailbox("encoder")
        self.steering_box: Mailbox[SteeringReading] = Mailbox("steering")
        self.gyro_box: Mailbox[GyroReading] = Mailbox("gyro")
        self.gps_box: Mailbox[GpsFix] = Mailbox("gps")
        self.scan_box: Mailbox[LadarScan] = Mailbox("ladar", capacity=2)
        self.pole_box: Mailbox[tuple[float, list[PoleDetection]]] = Mailbox("poles")
        self.obstacle_scan_box: Mailbox[LadarScan] = Mailbox("obstacle_scans", capacity=2)
        self.tracker = ObstacleTracker(config.tracker) if config.tracker else None
        self.obstacles: list[Obstacle] = []
        self.points: ScanPoints | None = None
        self.pose_fix_box: Mailbox[PoseFix] = Mailbox("pose_fix")
        self.proximity_box: Mailbox[ProximityReading] = Mailbox("proximity", capacity=1)
        self.target_box: Mailbox[Target] = Mailbox("target", capacity=1)
        self.planner: TargetPlanner | None = None
        self.pose: PoseEstimate | None = None
        self.increment: OdometryIncrement | None = None
        self.hold_until_s = 0.0
        self.last_scan_s: float | None = None
        """Time of the latest scan perception received (None: none yet)."""
        self.degraded: str | None = None
        """Why the vehicle is in degraded mode (slowing down or stopping on its path), None
        when it is not; `STALLED` once it has stalled."""
        self.progress = ProgressWatch(config.progress) if config.progress else None
        self.degraded_limit_mps: float | None = None
        """The speed degraded mode allows (0: stopping), None when not degraded."""
        self._degraded_from = (0.0, 0.0)
        """(time, speed) when degraded mode began."""
        self.command = ActuatorCommand(0.0, 0.0, -config.controller.hold_brake_mps2)
        self.scheduler = Scheduler(config.base_rate_hz)
        planning = Rate(config.planning_divider)
        self.scheduler.add(PeriodicTask("perception", planning, self._perception))
        self.scheduler.add(PeriodicTask("localisation", Rate(1), self._localisation))
        self.scheduler.add(PeriodicTask("target_planning", planning, self._target_planning))
        self.scheduler.add(PeriodicTask("control", Rate(1), self._control))

    def receive(self, message: Message) -> None:
        """Deliver a message from a sensor or from central management."""
        match message:
            case EncoderReading():
                self.encoder_box.post(message)
            case SteeringReading():
                self.steering_box.post(message)
            case GyroReading():
                self.gyro_box.post(message)
            case GpsFix():
                self.gps_box.post(message)
            case LadarScan():
                self.scan_box.post(message)
            case PoseFix():
                self.pose_fix_box.post(message)
            case ProximityReading():
                self.proximity_box.post(message)
            case PathMessage():
                self._take_path(message)
            case _:
                raise TypeError(f"no mailbox for {type(message).__name__}")

    def _take_path(self, path: PathMessage) -> None:
        self.planner = TargetPlanner(path, self.config.planner)
        self.localiser.start(path.t_s, float(path.x_m[0]), float(path.y_m[0]),
                             float(path.heading_rad[0]))
        self.hold_until_s = path.t_s + self.config.calibration_s

    def tick(self, tick: int) -> ActuatorCommand:
        """Run the tasks due at base tick `tick`; returns the actuator command."""
        self.scheduler.run_tick(tick)
        return self.command

    def telemetry(self) -> Telemetry:
        """Current belief and intent."""
        law = self.controller.last
        return Telemetry(self.pose, self.target_box.latest,
                         law.steering_rad if law else 0.0, law.speed_mps if law else 0.0,
                         self.controller.emergency, self.obstacles)

    def drain_observations(self) -> list[PoleObservation]:
        """Pole observations made since the last call (for the records)."""
        return self.localiser.drain_observations()

    # ------------------------------------------------------------------ tasks

    def _perception(self, tick: int, t_s: float) -> None:
        radius = self.config.localisation.pole_radius_m
        for scan in self.scan_box.drain():
            self.last_scan_s = scan.t_s
            self.pole_box.post((scan.t_s, pole_detections(scan, radius)))
            if self.tracker is not None:
                self.obstacle_scan_box.post(scan)

    def _localisation(self, tick: int, t_s: float) -> None:
        localiser = self.localiser
        self.steering_box.clear()
        steering = self.steering_box.latest
        for reading in self.encoder_box.drain():
            self.increment = self.odometry.update(
                reading.count, steering.angle_rad if steering else 0.0)
            localiser.on_odometry(reading.t_s, self.increment)
        for gyro in self.gyro_box.drain():
            localiser.on_gyro(gyro)
        speed = self.increment.speed_mps if self.increment else 0.0
        for fix in self.gps_box.drain():
            localiser.on_gps(fix, speed)
        for scan_time, detections in self.pole_box.drain():
            localiser.on_poles(scan_time, detections)
        for pose_fix in self.pose_fix_box.drain():
            localiser.on_pose_fix(pose_fix)
        self.pose = localiser.estimate()

    def _target_planning(self, tick: int, t_s: float) -> None:
        self.proximity_box.clear()  # only the latest echoes count
        if self.planner is None or self.pose is None:
            return
        tracker = self.tracker
        if tracker is not None:
            mount = self.config.localisation.sensor
            for scan in self.obstacle_scan_box.drain():
                self.points = obstacle_points(scan, self.pose, mount.mount_x_m,
                                              mount.mount_y_m)
                self.obstacles = tracker.update(scan.t_s, clusters(self.points), self.pose)
        speed = self.increment.speed_mps if self.increment else 0.0
        planner = self.planner
        target = planner.plan(t_s, self.pose, speed, self.obstacles, self.points,
                              self.proximity_box.latest)
        reason, limit = self._watchdog(t_s)
        if self.progress is not None:
            free = target.speed_mps if t_s >= self.hold_until_s else 0.0
            if self.progress.update(t_s, planner.distance_m, min(free, limit)):
                reason, limit = STALLED, 0.0
        if reason is None:
            self.degraded = None
            self.degraded_limit_mps = None
        else:  # slow down, or stop on the path comfortably (a ramp at the end-braking rate)
            if self.degraded_limit_mps is None or limit < self.degraded_limit_mps:
                self._degraded_from = (t_s, speed)  # the ramp starts from here
            self.degraded = reason
            self.degraded_limit_mps = limit
            t0, v0 = self._degraded_from
            ramp = max(v0 - self.config.controller.end_brake_mps2 * (t_s - t0), limit)
            target = replace(target, speed_mps=min(target.speed_mps, ramp))
        self.target_box.post(target)

    def _watchdog(self, t_s: float) -> tuple[str | None, float]:
        """Why the vehicle must slow down or stop, and the speed it may keep [m/s]
        ((None, inf) when all is well).

        A localiser that does not trust its pose slows the vehicle down, or stops it.
        Anticollision watches the corridor through the scanner: with no scan for longer
        than the timeout, the vehicle is blind ahead and stops until scans come back.
        """
        if t_s < self.hold_until_s:
            return None, math.inf
        integrity = self.localiser.integrity
        if integrity.trust is Trust.NONE:
            return integrity.reason, 0.0
        ac = self.config.planner.anticollision
        if ac is not None and self.tracker is not None:
            silent = t_s - (self.last_scan_s if self.last_scan_s is not None
                            else self.hold_until_s)
            if silent > ac.scan_timeout_s:
                return f"no laser scan for more than {ac.scan_timeout_s:g} s", 0.0
        if integrity.trust is Trust.CAUTION:
            monitor = self.config.localisation.integrity
            return integrity.reason, monitor.caution_speed_mps if monitor else 0.0
        return None, math.inf

    def _control(self, tick: int, t_s: float) -> None:
        target = self.target_box.latest
        if (target is None or self.pose is None or self.increment is None
                or t_s < self.hold_until_s):
            self.command = self.controller.stop(t_s)
            return
        self.command = self.controller.command(
            t_s, self.pose, target, self.increment.steering_rad, self.increment.speed_mps)
