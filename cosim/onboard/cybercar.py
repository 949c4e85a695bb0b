"""The onboard computer of one cybercar: its tasks, its mailboxes, its one output.

Tasks, in the order they run within a base tick:

    localisation     30 Hz  encoder + steering -> odometry; pose fixes -> belief
    target_planning  10 Hz  belief + path -> target pose and allowed speed
    control          30 Hz  belief + target -> tracking law -> PI loops -> actuator command

Messages from the sensors and from central management are posted with `receive`; the
actuator command of the tick is returned by `tick`.
"""

from __future__ import annotations

from dataclasses import dataclass

from cosim.clock import Rate
from cosim.messages import (
    ActuatorCommand,
    EncoderReading,
    PathMessage,
    PoseFix,
    SteeringReading,
)
from cosim.onboard.guidance import PlannerConfig, Target, TargetPlanner
from cosim.onboard.localisation import Localiser, PoseEstimate, make_localiser
from cosim.onboard.odometry import Odometry, OdometryCalibration, OdometryIncrement
from cosim.onboard.rtos import Mailbox, PeriodicTask, Scheduler
from cosim.onboard.tracking import Controller, ControllerConfig

Message = EncoderReading | SteeringReading | PoseFix | PathMessage


@dataclass(frozen=True, slots=True)
class OnboardConfig:
    """Everything the onboard software is configured with."""

    localisation_mode: str
    odometry: OdometryCalibration
    planner: PlannerConfig
    controller: ControllerConfig
    base_rate_hz: int
    planning_divider: int = 3
    """Target planning runs every `planning_divider` base ticks (10 Hz at 30 Hz)."""


@dataclass(frozen=True, slots=True)
class Telemetry:
    """What the onboard software believes and intends, for the recorder."""

    pose: PoseEstimate | None
    target: Target | None
    steering_cmd_rad: float
    speed_cmd_mps: float


class OnboardComputer:
    """Tasks and mailboxes of one cybercar's embedded software."""

    def __init__(self, config: OnboardConfig) -> None:
        self.config = config
        dt = 1.0 / config.base_rate_hz
        self.localiser: Localiser = make_localiser(config.localisation_mode)
        self.odometry = Odometry(config.odometry, dt)
        self.controller = Controller(config.controller, dt)
        self.encoder_box: Mailbox[EncoderReading] = Mailbox("encoder")
        self.steering_box: Mailbox[SteeringReading] = Mailbox("steering")
        self.pose_fix_box: Mailbox[PoseFix] = Mailbox("pose_fix")
        self.target_box: Mailbox[Target] = Mailbox("target", capacity=1)
        self.planner: TargetPlanner | None = None
        self.pose: PoseEstimate | None = None
        self.increment: OdometryIncrement | None = None
        self.command = ActuatorCommand(0.0, 0.0, -config.controller.hold_brake_mps2)
        self.scheduler = Scheduler(config.base_rate_hz)
        self.scheduler.add(PeriodicTask("localisation", Rate(1), self._localisation))
        self.scheduler.add(PeriodicTask("target_planning", Rate(config.planning_divider),
                                        self._target_planning))
        self.scheduler.add(PeriodicTask("control", Rate(1), self._control))

    def receive(self, message: Message) -> None:
        """Deliver a message from a sensor or from central management."""
        match message:
            case EncoderReading():
                self.encoder_box.post(message)
            case SteeringReading():
                self.steering_box.post(message)
            case PoseFix():
                self.pose_fix_box.post(message)
            case PathMessage():
                self.planner = TargetPlanner(message, self.config.planner)
            case _:
                raise TypeError(f"no mailbox for {type(message).__name__}")

    def tick(self, tick: int) -> ActuatorCommand:
        """Run the tasks due at base tick `tick`; returns the actuator command."""
        self.scheduler.run_tick(tick)
        return self.command

    def telemetry(self) -> Telemetry:
        """Current belief and intent."""
        target = self.target_box.latest
        law = self.controller.last
        return Telemetry(
            self.pose, target,
            law.steering_rad if law else 0.0, law.speed_mps if law else 0.0,
        )

    # ------------------------------------------------------------------ tasks

    def _localisation(self, tick: int, t_s: float) -> None:
        self.steering_box.clear()
        steering = self.steering_box.latest
        for reading in self.encoder_box.drain():
            self.increment = self.odometry.update(
                reading.count, steering.angle_rad if steering else 0.0)
            self.localiser.on_odometry(reading.t_s, self.increment)
        for fix in self.pose_fix_box.drain():
            self.localiser.on_pose_fix(fix)
        self.pose = self.localiser.estimate()

    def _target_planning(self, tick: int, t_s: float) -> None:
        if self.planner is None or self.pose is None:
            return
        speed = self.increment.speed_mps if self.increment else 0.0
        self.target_box.post(self.planner.plan(t_s, self.pose, speed))

    def _control(self, tick: int, t_s: float) -> None:
        target = self.target_box.latest
        if target is None or self.pose is None or self.increment is None:
            self.command = self.controller.stop(t_s)
            return
        self.command = self.controller.command(
            t_s, self.pose, target, self.increment.steering_rad, self.increment.speed_mps)
