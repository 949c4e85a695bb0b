"""Localisation modes: how the onboard software estimates its pose from its messages.

Every mode implements the `Localiser` protocol and is made by `make_localiser` from its
name; an unknown name is an error, never a fallback.

- `ekf`: the pose filter with everything: odometry, gyro, GPS position and course, poles;
- `gps_odometry`: the same filter without poles;
- `odometry`: dead reckoning: encoder, steering and gyro only;
- `ground_truth`: a perfect pose sensor (for ablation studies).

Integrity (the filter modes): the gyro is gated against the odometry, and with
`IntegrityConfig` the localiser also says how far its pose can be trusted (`Integrity`):
from the covariance (caution, stop), from the pole detections near their database place
that fall outside the gate (too many, over two poles, and the filter admits it is lost),
and, after a loss, from the poles that agree with the re-acquired pose. The vehicle's
watchdog turns that into slowing down or stopping on its path.
"""

from __future__ import annotations

import math
import statistics
from collections import deque
from dataclasses import dataclass, field
from enum import Enum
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
NEAR_POLE_M = 2.0
"""A detection this close to where a database pole should appear is evidence about the
pose, whether it passes the gate or not; one farther from every pole is something else
(a sign, a jacket, a pole missing from the map) and says nothing about the pose."""
REACQUIRE_JUMP_M = 0.5
"""After a loss, the vehicle may creep on towards the next pole once one pole agrees, if
re-acquiring has moved the estimate by no more than this [m]; a larger jump may come from
a pole misplaced in the map, and the vehicle waits for a second one."""
REACQUIRE_POLES = 2
"""After a loss, the pose is trusted again once this many poles have been matched in a
row with none disagreeing (one pole could be one misplaced in the map)."""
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


class Trust(Enum):
    """How far the onboard software trusts its pose."""

    FULL = "full"
    CAUTION = "caution"
    """Uncertain: drive slowly."""
    NONE = "none"
    """Not to be driven on: stop."""


@dataclass(frozen=True, slots=True)
class Integrity:
    """The trust in the pose, and why it is not full."""

    trust: Trust
    reason: str | None = None


TRUSTED = Integrity(Trust.FULL)


@dataclass(frozen=True, slots=True)
class IntegrityConfig:
    """Integrity monitoring of a filter localiser (see `scenario.IntegritySpec`)."""

    caution_position_std_m: float
    stop_position_std_m: float
    caution_speed_mps: float
    window: int
    max_outside_gate: int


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
        self._missed_poles: set[int] = set()
        self._observations: list[PoleObservation] = []
        self._candidates = CandidateCache()
        self._refused_gyro = 0
        self._gyro_fault: str | None = None
        self.relocalisations = 0
        self._integrity = TRUSTED
        window = config.integrity.window if config.integrity else 1
        self._near: deque[tuple[int, bool]] = deque(maxlen=window)
        """The latest detections near a database pole: (pole, inside the gate)."""
        self._lost_because: str | None = None
        """Why the filter last admitted it was lost (until it is trusted again)."""
        self._agreeing: set[int] | None = None
        """After a loss, the poles matched since, while none disagreed (None: not lost)."""
        self._kind = ""
        """What the current distrust is about ("uncertain", "re-acquiring"; "" if none)."""
        self._correction = [0.0, 0.0]
        """How far the pole updates have moved the estimate since the loss [m]."""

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
        if not self._started or self._gyro_fault is not None:
            return
        if self.filter.gyro(reading.rate_radps, GYRO_GATE):
            self._refused_gyro = 0
            return
        self._refused_gyro += 1
        if self._refused_gyro >= GYRO_FAULT_READINGS:
            self._gyro_fault = (f"gyro disagrees with the odometry ({self._refused_gyro} "
                                "readings refused)")

    @property
    def integrity(self) -> Integrity:
        """How far the pose can be trusted: an untrusted gyro stops the vehicle for good;
        otherwise the covariance decides (with the consistency of the pole matches)."""
        if self._gyro_fault is not None:
            return Integrity(Trust.NONE, self._gyro_fault)
        return self._integrity

    def position_std_m(self) -> float:
        """Position uncertainty along the covariance's largest axis (1 sigma) [m]."""
        P = self.filter.P
        a, b, c = float(P[0, 0]), float(P[1, 1]), float(P[0, 1])
        return math.sqrt(0.5 * (a + b) + math.sqrt(0.25 * (a - b) ** 2 + c * c))

    def _assess(self) -> None:
        """Trust from the covariance, with hysteresis (a level is left only once the
        uncertainty is back below 80 % of its threshold); after a loss, none until a pole
        agrees with the pose, and caution until `REACQUIRE_POLES` poles in a row have (one
        could be a pole misplaced in the map)."""
        cfg = self.config.integrity
        if cfg is None:
            return
        std = self.position_std_m()
        trust = self._integrity.trust
        stop = cfg.stop_position_std_m * (0.8 if trust is Trust.NONE else 1.0)
        caution = cfg.caution_position_std_m * (0.8 if trust is not Trust.FULL else 1.0)
        because = f" ({self._lost_because})" if self._lost_because else ""
        if self._agreeing is not None and len(self._agreeing) >= REACQUIRE_POLES:
            self._agreeing = None
        if std > stop:
            kind, level = "uncertain", Trust.NONE
            why = f"position uncertainty {std:.3f} m > {cfg.stop_position_std_m:g} m"
        elif self._agreeing is not None:
            kind = "re-acquiring"
            jump = math.hypot(*self._correction)
            level = (Trust.CAUTION if self._agreeing and jump <= REACQUIRE_JUMP_M
                     else Trust.NONE)
            why = (f"re-acquiring: {len(self._agreeing)} of {REACQUIRE_POLES} poles agree "
                   "with the pose")
        elif std > caution:
            kind, level = "uncertain", Trust.CAUTION
            why = f"position uncertainty {std:.3f} m > {cfg.caution_position_std_m:g} m"
        else:
            self._integrity = TRUSTED
            self._lost_because = None
            self._kind = ""
            return
        if level is not trust or kind != self._kind:  # a new state: a new reason
            self._integrity = Integrity(level, why + because)
            self._kind = kind

    def on_gps(self, fix: GpsFix, speed_mps: float) -> None:
        """GPS position (eq. 8) and, on straights at speed, course (eq. 5)."""
        if not (self._started and self.use_gps):
            return
        self.filter.gps_position(fix.t_s, fix.x_m, fix.y_m, self._gate2)
        if (fix.course_rad is not None and speed_mps >= MIN_COURSE_SPEED_MPS
                and abs(self.filter.nominal[3]) <= MAX_COURSE_YAW_RATE_RADPS):
            self.filter.gps_course(fix.course_rad, speed_mps, self._gate1)
        self._assess()

    def on_poles(self, t_s: float, detections: list[PoleDetection]) -> None:
        """Match the detections of one scan and update with each matched pole (eq. 9)."""
        if not (self._started and self.use_poles):
            return
        if not detections:
            self._assess()
            return
        assert self.database is not None
        matches = match_poles(detections, self.filter, self.database, self.config.sensor,
                              self._gate2, self._candidates)
        near = [self._near_pole(m) for m in matches]  # judged before the updates move it
        matched = False
        for m in matches:
            nis = None
            if m.verdict is Verdict.MATCHED and m.pole is not None:
                xy = self.database.xy[m.pole]
                x0, y0, _ = self.filter.pose
                nis = self.filter.pole(m.measured, float(xy[0]), float(xy[1]), m.R).nis
                matched = True
                if self._agreeing is not None:
                    x1, y1, _ = self.filter.pose
                    self._correction[0] += x1 - x0
                    self._correction[1] += y1 - y0
            pole_id = self.database.ids[m.pole] if m.pole is not None else None
            self._observations.append(PoleObservation(t_s, m, pole_id, nis))
        self._check_consistency(matches, near)
        self._watch_for_loss(matched, {m.pole for m, n in zip(matches, near, strict=True)
                                       if n and m.pole is not None
                                       and m.verdict is not Verdict.MATCHED})
        self._assess()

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

    def _check_consistency(self, matches: list[Match], near: list[bool]) -> None:
        """Count the near detections outside the gate among the latest: when too many
        disagree with the pose, over two poles or more, the pose is wrong, not the map."""
        cfg = self.config.integrity
        if cfg is None:
            return
        for m, n in zip(matches, near, strict=True):
            if n and m.pole is not None and m.verdict in (Verdict.MATCHED,
                                                          Verdict.OUTSIDE_GATE):
                self._near.append((m.pole, m.verdict is Verdict.MATCHED))
                if self._agreeing is not None:
                    if m.verdict is Verdict.MATCHED:
                        self._agreeing.add(m.pole)
                    else:
                        self._agreeing.clear()
        refused = [pole for pole, inside in self._near if not inside]
        if len(refused) >= cfg.max_outside_gate and len(set(refused)) >= 2:
            self._lost(f"{len(refused)} of the last {len(self._near)} pole detections "
                       "disagreed with the pose")

    def _lost(self, why: str) -> None:
        """Admit being lost: widen the uncertainty so that the gates open again."""
        self.filter.widen(LOST_POSITION_STD_M, LOST_HEADING_STD_RAD)
        self.relocalisations += 1
        self._unmatched_scans = 0
        self._missed_poles.clear()
        self._near.clear()
        self._lost_because = why
        self._agreeing = set()
        self._correction = [0.0, 0.0]

    def _watch_for_loss(self, matched: bool, missed: set[int]) -> None:
        """Re-acquire after many scans that saw poles near where the map puts them but
        matched none. Detections far from every pole do not count, and one pole missed
        again and again is more likely misplaced in the map than the pose wrong: the
        misses must concern two poles or more."""
        if matched or not missed:
            self._unmatched_scans = 0
            self._missed_poles.clear()
            return
        self._unmatched_scans += 1
        self._missed_poles |= missed
        if (self._unmatched_scans >= self.config.relocalise_after_scans
                and len(self._missed_poles) >= 2):
            self._lost(f"{self._unmatched_scans} scans saw {len(self._missed_poles)} poles "
                       "but matched none")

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
