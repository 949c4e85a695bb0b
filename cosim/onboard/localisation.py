"""Localisation modes: how the onboard software estimates its pose from its messages.

Every mode implements the `Localiser` protocol and is registered by name
(`register_mode`); `make_localiser` makes the one a configuration names, and an unknown
name is an error, never a fallback. A new mode is one class and one registration:

    @register_mode("my_mode")
    class MyLocaliser:  # (config, database, dt_s) -> a Localiser
        ...

The modes of cosim:

- `ekf`: the pose filter with everything: odometry, gyro, GPS position and course, poles;
- `gps_odometry`: the same filter without poles;
- `odometry`: dead reckoning: encoder, steering and gyro only;
- `ground_truth`: a perfect pose sensor (for ablation studies).

Integrity (the filter modes): the gyro is gated against the odometry, and the localiser
says how far its pose can be trusted (`Integrity`), from the verdicts of its gates and its
covariance, through an `IntegrityMonitor` (`cosim.onboard.integrity`): with an
`IntegrityConfig`, from the covariance (caution, stop), from the pole detections near their
database place that fall outside the gate (too many, over two poles, and the filter admits
it is lost), and, after a loss, from the poles that agree with the re-acquired pose. The
vehicle's watchdog turns that into slowing down or stopping on its path.
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from cosim.messages import FloatArray, GpsFix, GyroReading, PoseFix
from cosim.onboard.integrity import (
    TRUSTED,
    Integrity,
    IntegrityConfig,
    IntegrityMonitor,
    NearDetection,
)
from cosim.onboard.odometry import OdometryIncrement
from cosim.onboard.perception import PoleDetection
from cosim.onboard.pole_matching import (
    CandidateCache,
    Match,
    SensorGeometry,
    Verdict,
    match_poles,
)
from cosim.onboard.pose_filter import FilterModel, PoseFilter
from cosim.registry import LOCALISATION_MODES
from poles_gis.database import PoleDatabase

MIN_COURSE_SPEED_MPS = 2.0
"""Below this speed the GPS course is not used: the chord is too short."""
MAX_COURSE_YAW_RATE_RADPS = 0.05
"""In bends the chord's heading lags the vehicle's: only courses on straights are used."""
GYRO_GATE = 15.1
"""NIS above which a gyro reading disagrees with the odometry (chi-square, 1 degree of
freedom, 0.9999): a healthy gyro is refused about once in 10,000 readings."""
NEAR_POLE_M = 2.0
"""A detection this close to where a database pole should appear is evidence about the
pose, whether it passes the gate or not; one farther from every pole is something else
(a sign, a jacket, a pole missing from the map) and says nothing about the pose."""
LOST_POSITION_STD_M = 1.0
LOST_HEADING_STD_RAD = math.radians(2.0)
"""Uncertainty added when the filter admits it is lost, so that its gates open again."""


def chi2_gate(probability: float, dof: int) -> float:
    """Chi-square quantile for 1 or 2 degrees of freedom (closed forms)."""
    if dof == 2:
        return -2.0 * math.log(1.0 - probability)
    if dof == 1:
        return statistics.NormalDist().inv_cdf(0.5 + 0.5 * probability) ** 2
    raise ValueError(f"no closed-form gate for {dof} degrees of freedom")


@dataclass(frozen=True, slots=True)
class PoseEstimate:
    """The software's belief about its pose at M.

    Attributes:
        t_s: time of the estimate [s].
        x_m, y_m: position [m] (net frame).
        heading_rad: heading [rad].
        covariance: 3x3 covariance of (x, y, heading) [m^2, m^2, rad^2].
    """

    t_s: float
    x_m: float
    y_m: float
    heading_rad: float
    covariance: FloatArray = field(default_factory=lambda: np.zeros((3, 3)))


@dataclass(frozen=True, slots=True)
class PoleObservation:
    """A pole detection and what matching made of it, for the records."""

    t_s: float
    match: Match
    pole_id: str | None
    nis: float | None
    """NIS of the update it made (None when it was rejected)."""


@dataclass(frozen=True, slots=True)
class LocalisationConfig:
    """Everything a localiser is configured with."""

    mode: str
    model: FilterModel
    sensor: SensorGeometry
    pole_radius_m: float
    gate_probability: float
    relocalise_after_scans: int
    initial_position_std_m: float
    initial_heading_std_rad: float
    integrity: IntegrityConfig | None
    """Integrity monitoring (None: only an untrusted gyro stops the vehicle)."""


class Localiser(Protocol):
    """A localisation mode."""

    def start(self, t_s: float, x_m: float, y_m: float, heading_rad: float) -> None:
        """The pose the vehicle is told it starts from."""

    def on_odometry(self, t_s: float, increment: OdometryIncrement) -> None:
        """Odometry increment of one base tick."""

    def on_gyro(self, reading: GyroReading) -> None:
        """A gyro reading."""

    @property
    def integrity(self) -> Integrity:
        """How far the pose can be trusted now."""

    def on_gps(self, fix: GpsFix, speed_mps: float) -> None:
        """A GPS fix."""

    def on_poles(self, t_s: float, detections: list[PoleDetection]) -> None:
        """The pole detections of one scan."""

    def on_pose_fix(self, fix: PoseFix) -> None:
        """A perfect pose measurement."""

    def estimate(self) -> PoseEstimate | None:
        """Current belief, or None before the start."""

    def drain_observations(self) -> list[PoleObservation]:
        """Pole observations since the last call."""


class GroundTruthLocaliser:
    """Believes the perfect pose sensor: belief = last fix."""

    def __init__(self) -> None:
        self._estimate: PoseEstimate | None = None

    def start(self, t_s: float, x_m: float, y_m: float, heading_rad: float) -> None:
        """Unused: the next fix tells the truth."""

    def on_odometry(self, t_s: float, increment: OdometryIncrement) -> None:
        """Unused in this mode."""

    def on_gyro(self, reading: GyroReading) -> None:
        """Unused in this mode."""

    @property
    def integrity(self) -> Integrity:
        """A perfect sensor never fails."""
        return TRUSTED

    def on_gps(self, fix: GpsFix, speed_mps: float) -> None:
        """Unused in this mode."""

    def on_poles(self, t_s: float, detections: list[PoleDetection]) -> None:
        """Unused in this mode."""

    def on_pose_fix(self, fix: PoseFix) -> None:
        """Adopt the fix."""
        self._estimate = PoseEstimate(fix.t_s, fix.x_m, fix.y_m, fix.heading_rad)

    def estimate(self) -> PoseEstimate | None:
        """The last fix."""
        return self._estimate

    def drain_observations(self) -> list[PoleObservation]:
        """None in this mode."""
        return []


class FilterLocaliser:
    """The pose filter, fed with the measurements its mode allows; its integrity is that of
    an `IntegrityMonitor` fed with the verdicts of its gates and its covariance."""

    def __init__(self, config: LocalisationConfig, database: PoleDatabase | None,
                 dt_s: float, *, use_gps: bool, use_poles: bool) -> None:
        if use_poles and database is None:
            raise ValueError("pole matching needs a pole database")
        self.config = config
        self.database = database
        self.use_gps = use_gps
        self.use_poles = use_poles
        self.filter = PoseFilter(config.model, dt_s)
        self.monitor = IntegrityMonitor(config.integrity, config.relocalise_after_scans)
        self._gate2 = chi2_gate(config.gate_probability, 2)
        self._gate1 = chi2_gate(config.gate_probability, 1)
        self._t = 0.0
        self._started = False
        self._observations: list[PoleObservation] = []
        self._candidates = CandidateCache()

    def start(self, t_s: float, x_m: float, y_m: float, heading_rad: float) -> None:
        """Initial belief, with the configured uncertainty."""
        cfg = self.config
        self.filter.start(t_s, x_m, y_m, heading_rad, cfg.initial_position_std_m,
                          cfg.initial_heading_std_rad)
        self._t = t_s
        self._started = True

    def on_odometry(self, t_s: float, increment: OdometryIncrement) -> None:
        """Prediction (eq. 2-3, 7)."""
        if self._started:
            self.filter.predict(t_s, increment.dl_m, increment.dpsi_rad)
            self._t = t_s

    def on_gyro(self, reading: GyroReading) -> None:
        """Gyro update (eq. 5), gated: a gyro that keeps disagreeing with the odometry is
        declared faulty for good (the heading then rests on the odometry and the poles)."""
        if not self._started or not self.monitor.gyro_trusted:
            return
        self.monitor.gyro(self.filter.gyro(reading.rate_radps, GYRO_GATE))

    @property
    def integrity(self) -> Integrity:
        """How far the pose can be trusted (see `IntegrityMonitor.integrity`)."""
        return self.monitor.integrity

    def position_std_m(self) -> float:
        """Position uncertainty along the covariance's largest axis (1 sigma) [m]."""
        P = self.filter.P
        a, b, c = float(P[0, 0]), float(P[1, 1]), float(P[0, 1])
        return math.sqrt(0.5 * (a + b) + math.sqrt(0.25 * (a - b) ** 2 + c * c))

    def on_gps(self, fix: GpsFix, speed_mps: float) -> None:
        """GPS position (eq. 8) and, on straights at speed, course (eq. 5)."""
        if not (self._started and self.use_gps):
            return
        self.filter.gps_position(fix.t_s, fix.x_m, fix.y_m, self._gate2)
        if (fix.course_rad is not None and speed_mps >= MIN_COURSE_SPEED_MPS
                and abs(self.filter.nominal[3]) <= MAX_COURSE_YAW_RATE_RADPS):
            self.filter.gps_course(fix.course_rad, speed_mps, self._gate1)
        self.monitor.assess(self.position_std_m())

    def on_poles(self, t_s: float, detections: list[PoleDetection]) -> None:
        """Match the detections of one scan and update with each matched pole (eq. 9)."""
        if not (self._started and self.use_poles):
            return
        if not detections:
            self.monitor.assess(self.position_std_m())
            return
        assert self.database is not None
        matches = match_poles(detections, self.filter, self.database, self.config.sensor,
                              self._gate2, self._candidates)
        near = [NearDetection(m.pole, m.verdict) for m in matches
                if m.pole is not None and self._near_pole(m)]  # before the updates move it
        matched = False
        for m in matches:
            nis = None
            if m.verdict is Verdict.MATCHED and m.pole is not None:
                xy = self.database.xy[m.pole]
                x0, y0, _ = self.filter.pose
                nis = self.filter.pole(m.measured, float(xy[0]), float(xy[1]), m.R).nis
                matched = True
                if self.monitor.reacquiring:
                    x1, y1, _ = self.filter.pose
                    self.monitor.moved(x1 - x0, y1 - y0)
            pole_id = self.database.ids[m.pole] if m.pole is not None else None
            self._observations.append(PoleObservation(t_s, m, pole_id, nis))
        for _ in range(self.monitor.scan(near, matched)):
            self.filter.widen(LOST_POSITION_STD_M, LOST_HEADING_STD_RAD)
        self.monitor.assess(self.position_std_m())

    def _near_pole(self, m: Match) -> bool:
        """Whether the detection is within `NEAR_POLE_M` of where its best candidate
        should appear (so that it tells about the pose, matched or not)."""
        if m.pole is None:
            return False
        assert self.database is not None
        xy = self.database.xy[m.pole]
        h, _ = self.filter.pole_model(float(xy[0]), float(xy[1]))
        gap = math.hypot(float(m.measured[0] - h[0]), float(m.measured[1] - h[1]))
        return gap <= NEAR_POLE_M

    def on_pose_fix(self, fix: PoseFix) -> None:
        """No perfect sensor in this mode."""

    def estimate(self) -> PoseEstimate | None:
        """The filter's pose and its covariance."""
        if not self._started:
            return None
        x, y, heading = self.filter.pose
        return PoseEstimate(self._t, x, y, heading, self.filter.pose_covariance)

    def drain_observations(self) -> list[PoleObservation]:
        """Pole observations since the last call."""
        out, self._observations = self._observations, []
        return out


# ---------------------------------------------------------------------- the modes


LocaliserFactory = Callable[[LocalisationConfig, "PoleDatabase | None", float], Localiser]
"""What makes a mode's localiser: (configuration, pole database or None, base tick [s])."""


@dataclass(frozen=True, slots=True)
class LocalisationMode:
    """A localisation mode: its name, what makes its localiser, and what it asks of the
    vehicle and of its configuration."""

    name: str
    make: LocaliserFactory
    pose_sensor: bool
    """It reads the perfect pose sensor: the body carries one, the vehicle does not stand
    to calibrate its gyro, and its pose is never monitored."""
    monitored: bool
    """Integrity monitoring is on unless the scenario turns it off."""


MODES: dict[str, LocalisationMode] = {}
"""The registered modes, by name, in the order of registration."""


def register_mode(name: str, *, pose_sensor: bool = False, monitored: bool = False
                  ) -> Callable[[LocaliserFactory], LocaliserFactory]:
    """Decorator registering a localiser class (or any factory taking
    ``(config, database, dt_s)``) as the mode `name`.

    Raises:
        ValueError: a name registered already.
    """

    def add(make: LocaliserFactory) -> LocaliserFactory:
        if name in MODES:
            raise ValueError(f"localisation mode {name!r} is registered already")
        MODES[name] = LocalisationMode(name, make, pose_sensor, monitored)
        if name not in LOCALISATION_MODES:  # cosim's own modes the schema knows already
            LOCALISATION_MODES.add(name)
        return make

    return add


@contextmanager
def mode_scope() -> Iterator[None]:
    """A block whose registered modes are forgotten at its end (for tests and notebooks
    that add a mode without leaving it to the rest of the process)."""
    with LOCALISATION_MODES.scope_with(MODES):
        yield


def localisation_mode(name: str) -> LocalisationMode:
    """The registered mode `name`.

    Raises:
        KeyError: for an unknown mode, listing the known ones.
    """
    mode = MODES.get(name)
    if mode is None:
        raise KeyError(f"unknown localisation mode {name!r}; known: {sorted(MODES)}")
    return mode


def make_localiser(config: LocalisationConfig, database: PoleDatabase | None,
                   dt_s: float) -> Localiser:
    """The localiser of `config.mode`.

    Raises:
        KeyError: for an unknown mode, listing the known ones.
    """
    return localisation_mode(config.mode).make(config, database, dt_s)


def _filter_mode(name: str, *, use_gps: bool, use_poles: bool, monitored: bool = False
                 ) -> None:
    def make(config: LocalisationConfig, database: PoleDatabase | None, dt_s: float
             ) -> Localiser:
        return FilterLocaliser(config, database, dt_s, use_gps=use_gps, use_poles=use_poles)

    register_mode(name, monitored=monitored)(make)


_filter_mode("ekf", use_gps=True, use_poles=True, monitored=True)
_filter_mode("gps_odometry", use_gps=True, use_poles=False)
_filter_mode("odometry", use_gps=False, use_poles=False)
register_mode("ground_truth", pose_sensor=True)(
    lambda config, database, dt_s: GroundTruthLocaliser())
