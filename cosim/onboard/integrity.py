"""Integrity monitoring: how far the onboard software trusts its pose, and why.

A state machine that the localiser feeds with what it makes of its measurements, and that
knows nothing else (no filter, no map, no clock). Its inputs:

- the gyro's verdicts (`gyro`): each reading accepted by the filter's gate or refused;
  `GYRO_FAULT_READINGS` refused in a row make the gyro untrusted, for good;
- per scan, the pole detections that lie near where a database pole should appear, with
  their matching verdicts, and whether the scan matched any pole at all (`scan`). Two kinds
  of evidence make the monitor admit that the pose is lost (the localiser then widens its
  uncertainty so that its gates open again):
  - *consistency* (monitored localisers only): `max_outside_gate` of the latest `window`
    near detections outside the gate, over two poles or more;
  - *silence*: `relocalise_after_scans` scans in a row that saw poles near their place but
    matched none, the misses concerning two poles or more.
  One pole that keeps disagreeing while others do not is taken for a pole misplaced in the
  map, not for a wrong pose;
- how far the pole updates move the estimate while it re-acquires (`moved`);
- the position uncertainty, 1 sigma along the covariance's largest axis (`assess`).

Its output is `integrity`: full trust, caution (drive slowly) or none (stop), with the
reason. From the uncertainty: caution above `caution_position_std_m`, none above
`stop_position_std_m`, each level left only once the uncertainty is back below
`HYSTERESIS` of its threshold. After a loss: none until a pole agrees with the re-acquired
pose; caution once one has, if re-acquiring moved the estimate by `REACQUIRE_JUMP_M` or
less (a larger jump may come from a pole misplaced in the map: it waits for a second);
full trust once `REACQUIRE_POLES` poles have agreed with none disagreeing meanwhile (one
that disagrees starts the count again). An untrusted gyro means no trust, whatever else.
Without an `IntegrityConfig` only the silence test and the gyro are watched, and only the
gyro withdraws trust.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterable
from dataclasses import dataclass
from enum import Enum

from cosim.onboard.pole_matching import Verdict

GYRO_FAULT_READINGS = 15
"""Consecutive refused gyro readings (0.5 s at 30 Hz) that make the gyro untrusted."""
REACQUIRE_JUMP_M = 0.5
"""After a loss, the vehicle may creep on towards the next pole once one pole agrees, if
re-acquiring has moved the estimate by no more than this [m]; a larger jump may come from
a pole misplaced in the map, and the vehicle waits for a second one."""
REACQUIRE_POLES = 2
"""After a loss, the pose is trusted again once this many poles have been matched in a
row with none disagreeing (one pole could be one misplaced in the map)."""
HYSTERESIS = 0.8
"""A trust level set by the uncertainty is left once it is back below this fraction of
the level's threshold."""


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
class NearDetection:
    """A pole detection near where a database pole should appear, and what matching made
    of it."""

    pole: int
    """Index of that pole in the database."""
    verdict: Verdict


class IntegrityMonitor:
    """The trust in a localiser's pose, from the verdicts on its measurements.

    Args:
        config: the thresholds of integrity monitoring; None watches only the gyro and
            the silence test (see the module's docstring).
        relocalise_after_scans: scans in a row that saw poles near their place but matched
            none, before the pose is admitted lost.

    Attributes:
        relocalisations: how many times the pose was admitted lost.
    """

    def __init__(self, config: IntegrityConfig | None, relocalise_after_scans: int) -> None:
        self.config = config
        self.relocalise_after_scans = relocalise_after_scans
        self.relocalisations = 0
        self._refused_gyro = 0
        self._gyro_fault: str | None = None
        self._level = TRUSTED
        """The trust the poles and the covariance leave (the gyro apart)."""
        self._near: deque[tuple[int, bool]] = deque(maxlen=config.window if config else 1)
        """The latest detections near a database pole: (pole, inside the gate)."""
        self._unmatched_scans = 0
        self._missed_poles: set[int] = set()
        self._lost_because: str | None = None
        """Why the pose was last admitted lost (until it is trusted again)."""
        self._agreeing: set[int] | None = None
        """After a loss, the poles matched since, while none disagreed (None: not lost)."""
        self._kind = ""
        """What the current distrust is about ("uncertain", "re-acquiring"; "" if none)."""
        self._correction = [0.0, 0.0]
        """How far the pole updates have moved the estimate since the loss [m]."""

    @property
    def integrity(self) -> Integrity:
        """How far the pose can be trusted: an untrusted gyro stops the vehicle for good;
        otherwise the covariance decides (with the consistency of the pole matches)."""
        if self._gyro_fault is not None:
            return Integrity(Trust.NONE, self._gyro_fault)
        return self._level

    @property
    def gyro_trusted(self) -> bool:
        """Whether the gyro is still believed (once untrusted, it never is again)."""
        return self._gyro_fault is None

    @property
    def reacquiring(self) -> bool:
        """Whether the pose was admitted lost and has not earned trust back."""
        return self._agreeing is not None

    def gyro(self, accepted: bool) -> None:
        """A gyro reading, accepted by the filter's gate or refused."""
        if self._gyro_fault is not None:
            return
        if accepted:
            self._refused_gyro = 0
            return
        self._refused_gyro += 1
        if self._refused_gyro >= GYRO_FAULT_READINGS:
            self._gyro_fault = (f"gyro disagrees with the odometry ({self._refused_gyro} "
                                "readings refused)")

    def moved(self, dx_m: float, dy_m: float) -> None:
        """A pole update moved the estimate by (dx, dy) [m] (counted while re-acquiring)."""
        if self._agreeing is not None:
            self._correction[0] += dx_m
            self._correction[1] += dy_m

    def scan(self, near: Iterable[NearDetection], matched: bool) -> int:
        """The verdicts of one scan that saw poles: its detections near a database pole,
        and whether it matched any pole (near or not).

        Returns:
            How many times the scan made the monitor admit the pose lost (0, 1, or 2 when
            the silence test fires right after the consistency test): the localiser widens
            its uncertainty as many times.
        """
        near = list(near)
        before = self.relocalisations
        self._check_consistency(near)
        self._watch_for_loss(matched, {d.pole for d in near if d.verdict is not Verdict.MATCHED})
        return self.relocalisations - before

    def assess(self, position_std_m: float) -> None:
        """Trust from the position uncertainty [m], after the latest measurements."""
        cfg = self.config
        if cfg is None:
            return
        std = position_std_m
        trust = self._level.trust
        held = self._kind == "uncertain"  # the hysteresis holds levels the uncertainty set
        stop = cfg.stop_position_std_m * (HYSTERESIS if held and trust is Trust.NONE else 1.0)
        caution = cfg.caution_position_std_m * (
            HYSTERESIS if held and trust is not Trust.FULL else 1.0)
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
            self._level = TRUSTED
            self._lost_because = None
            self._kind = ""
            return
        # a new state, or a new count of agreeing poles: a new reason (an uncertainty
        # keeps the reason it was first given, not one per value)
        if (level is not trust or kind != self._kind
                or (kind == "re-acquiring" and self._level.reason != why + because)):
            self._level = Integrity(level, why + because)
            self._kind = kind

    def _check_consistency(self, near: list[NearDetection]) -> None:
        """Count the near detections outside the gate among the latest: when too many
        disagree with the pose, over two poles or more, the pose is wrong, not the map."""
        cfg = self.config
        if cfg is None:
            return
        for d in near:
            if d.verdict in (Verdict.MATCHED, Verdict.OUTSIDE_GATE):
                self._near.append((d.pole, d.verdict is Verdict.MATCHED))
                if self._agreeing is not None:
                    if d.verdict is Verdict.MATCHED:
                        self._agreeing.add(d.pole)
                    else:
                        self._agreeing.clear()
        refused = [pole for pole, inside in self._near if not inside]
        if len(refused) >= cfg.max_outside_gate and len(set(refused)) >= 2:
            self._lost(f"{len(refused)} of the last {len(self._near)} pole detections "
                       "disagreed with the pose")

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
        if (self._unmatched_scans >= self.relocalise_after_scans
                and len(self._missed_poles) >= 2):
            self._lost(f"{self._unmatched_scans} scans saw {len(self._missed_poles)} poles "
                       "but matched none")

    def _lost(self, why: str) -> None:
        """Admit the pose lost: start over, waiting for poles to agree with it again."""
        self.relocalisations += 1
        self._unmatched_scans = 0
        self._missed_poles.clear()
        self._near.clear()
        self._lost_because = why
        self._agreeing = set()
        self._correction = [0.0, 0.0]
