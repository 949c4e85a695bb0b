"""Localisation modes: how the onboard software estimates its pose from its messages.

Every mode implements the `Localiser` protocol and is made by `make_localiser` from its
name; an unknown name is an error, never a fallback.

- `ekf`: the pose filter with everything: odometry, gyro, GPS position and course, poles;
- `gps_odometry`: the same filter without poles;
- `odometry`: dead reckoning: encoder, steering and gyro only;
- `ground_truth`: a perfect pose sensor (for ablation studies).
"""

from __future__ import annotations

import math
import statistics
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from cosim.messages import FloatArray, GpsFix, GyroReading, PoseFix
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
from poles_gis.database import PoleDatabase

MIN_COURSE_SPEED_MPS = 2.0
"""Below this speed the GPS course is not used: the chord is too short."""
MAX_COURSE_YAW_RATE_RADPS = 0.05
"""In bends the chord's heading lags the vehicle's: only courses on straights are used."""
GYRO_GATE = 15.1
"""NIS above which a gyro reading disagrees with the odometry (chi-square, 1 degree of
freedom, 0.9999): a healthy gyro is refused about once in 10,000 readings."""
GYRO_FAULT_READINGS = 15
"""Consecutive refused gyro readings (0.5 s at 30 Hz) that make the gyro untrusted."""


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


class Localiser(Protocol):
    """A localisation mode."""

    def start(self, t_s: float, x_m: float, y_m: float, heading_rad: float) -> None:
        """The pose the vehicle is told it starts from."""

    def on_odometry(self, t_s: float, increment: OdometryIncrement) -> None:
        """Odometry increment of one base tick."""

    def on_gyro(self, reading: GyroReading) -> None:
        """A gyro reading."""

    @property
    def fault(self) -> str | None:
        """Why the pose can no longer be trusted (None while it can)."""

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
    def fault(self) -> str | None:
        """A perfect sensor never fails."""
        return None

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
    """The pose filter, fed with the measurements its mode allows."""

    def __init__(self, config: LocalisationConfig, database: PoleDatabase | None,
                 dt_s: float, *, use_gps: bool, use_poles: bool) -> None:
        if use_poles and database is None:
            raise ValueError("pole matching needs a pole database")
        self.config = config
        self.database = database
        self.use_gps = use_gps
        self.use_poles = use_poles
        self.filter = PoseFilter(config.model, dt_s)
        self._gate2 = chi2_gate(config.gate_probability, 2)
        self._gate1 = chi2_gate(config.gate_probability, 1)
        self._t = 0.0
        self._started = False
        self._unmatched_scans = 0
        self._observations: list[PoleObservation] = []
        self._candidates = CandidateCache()
        self._refused_gyro = 0
        self._fault: str | None = None
        self.relocalisations = 0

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
        if not self._started or self._fault is not None:
            return
        if self.filter.gyro(reading.rate_radps, GYRO_GATE):
            self._refused_gyro = 0
            return
        self._refused_gyro += 1
        if self._refused_gyro >= GYRO_FAULT_READINGS:
            self._fault = (f"gyro disagrees with the odometry ({self._refused_gyro} readings "
                           "refused)")

    @property
    def fault(self) -> str | None:
        """Why the pose can no longer be trusted (None while it can)."""
        return self._fault

    def on_gps(self, fix: GpsFix, speed_mps: float) -> None:
        """GPS position (eq. 8) and, on straights at speed, course (eq. 5)."""
        if not (self._started and self.use_gps):
            return
        self.filter.gps_position(fix.t_s, fix.x_m, fix.y_m, self._gate2)
        if (fix.course_rad is not None and speed_mps >= MIN_COURSE_SPEED_MPS
                and abs(self.filter.nominal[3]) <= MAX_COURSE_YAW_RATE_RADPS):
            self.filter.gps_course(fix.course_rad, speed_mps, self._gate1)

    def on_poles(self, t_s: float, detections: list[PoleDetection]) -> None:
        """Match the detections of one scan and update with each matched pole (eq. 9)."""
        if not (self._started and self.use_poles and detections):
            return
        assert self.database is not None
        matches = match_poles(detections, self.filter, self.database, self.config.sensor,
                              self._gate2, self._candidates)
        matched = False
        for m in matches:
            nis = None
            if m.verdict is Verdict.MATCHED and m.pole is not None:
                xy = self.database.xy[m.pole]
                nis = self.filter.pole(m.measured, float(xy[0]), float(xy[1]), m.R).nis
                matched = True
            pole_id = self.database.ids[m.pole] if m.pole is not None else None
            self._observations.append(PoleObservation(t_s, m, pole_id, nis))
        self._watch_for_loss(matched, matches)

    def _watch_for_loss(self, matched: bool, matches: list[Match]) -> None:
        """Re-acquire after many scans that saw poles near the belief but matched none."""
        expected = any(m.verdict in (Verdict.OUTSIDE_GATE, Verdict.AMBIGUOUS) for m in matches)
        if matched or not expected:
            self._unmatched_scans = 0
            return
        self._unmatched_scans += 1
        if self._unmatched_scans >= self.config.relocalise_after_scans:
            self.filter.widen(1.0, math.radians(2.0))
            self.relocalisations += 1
            self._unmatched_scans = 0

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


def make_localiser(config: LocalisationConfig, database: PoleDatabase | None,
                   dt_s: float) -> Localiser:
    """The localiser of `config.mode`.

    Raises:
        KeyError: for an unknown mode, listing the known ones.
    """
    flags = {"ekf": (True, True), "gps_odometry": (True, False), "odometry": (False, False)}
    if config.mode == "ground_truth":
        return GroundTruthLocaliser()
    if config.mode not in flags:
        known = sorted([*flags, "ground_truth"])
        raise KeyError(f"unknown localisation mode {config.mode!r}; known: {known}")
    use_gps, use_poles = flags[config.mode]
    return FilterLocaliser(config, database, dt_s, use_gps=use_gps, use_poles=use_poles)
