"""The one clock of a run: a base rate and integer rate dividers.

Every time in the co-simulation is an integer number of base ticks; seconds are derived
from ticks, never accumulated, so that no rounding drift can creep in over long runs.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

BASE_RATE_HZ = 30
"""Base rate of the onboard computer [Hz]: odometry, gyro, heading filter, tracking, PI."""

RATES_HZ: Mapping[str, int] = MappingProxyType({
    "encoder": 30, "steering": 30, "gyro": 30, "localisation": 30, "control": 30,
    "ladar": 10, "proximity": 10, "perception": 10, "planning": 10,
    "gps": 1,
})
"""The rate of every sensor and onboard task [Hz], the paper's: odometry, gyro, tracking
law and PI at 30 Hz, the laser scanner (and the proximity ring), perception and target
planning at 10 Hz, GPS at 1 Hz. Each must divide the base rate (`Clock.divider`)."""

_TOLERANCE = 1e-9


def ticks_per_step(step_length_s: float, base_rate_hz: int = BASE_RATE_HZ) -> int:
    """Number of base ticks in one SUMO step.

    Raises:
        ValueError: if the step is not a positive whole number of base ticks.
    """
    ticks = step_length_s * base_rate_hz
    whole = round(ticks)
    if whole < 1 or abs(ticks - whole) > _TOLERANCE * max(1.0, ticks):
        raise ValueError(
            f"step length {step_length_s} s is not a whole number of base ticks "
            f"(1/{base_rate_hz} s); use a multiple such as {1 / base_rate_hz:.4f} or "
            f"{3 / base_rate_hz:.1f} s"
        )
    return int(whole)


@dataclass(frozen=True, slots=True)
class Clock:
    """Base-rate clock of one run.

    Attributes:
        base_rate_hz: base tick rate [Hz].
        ticks_per_step: base ticks per SUMO step.
    """

    base_rate_hz: int
    ticks_per_step: int

    @classmethod
    def for_step(cls, step_length_s: float, base_rate_hz: int = BASE_RATE_HZ) -> Clock:
        """Clock whose SUMO step is `step_length_s` [s]."""
        return cls(base_rate_hz, ticks_per_step(step_length_s, base_rate_hz))

    @property
    def dt_s(self) -> float:
        """Base tick period [s]."""
        return 1.0 / self.base_rate_hz

    @property
    def step_length_s(self) -> float:
        """SUMO step length [s]."""
        return self.ticks_per_step / self.base_rate_hz

    def time_s(self, tick: int) -> float:
        """Time of base tick `tick` [s]."""
        return tick / self.base_rate_hz

    def divider(self, what: str) -> int:
        """Every how many base ticks `what` (a key of `RATES_HZ`) runs.

        Raises:
            ValueError: its rate does not divide the base rate.
        """
        rate = RATES_HZ[what]
        if self.base_rate_hz % rate:
            raise ValueError(f"{what} at {rate} Hz does not divide the base rate "
                             f"{self.base_rate_hz} Hz")
        return self.base_rate_hz // rate

    def step_time_s(self, step: int) -> float:
        """Time at which SUMO step `step` begins (the time of its first base tick) [s]."""
        return self.time_s(step * self.ticks_per_step)



@dataclass(frozen=True, slots=True)
class Rate:
    """A task rate as an integer divider of the base rate.

    Attributes:
        divider: the task runs every `divider` base ticks.
        phase: base tick offset of the first run, in [0, divider).
    """

    divider: int
    phase: int = 0

    def __post_init__(self) -> None:
        if self.divider < 1:
            raise ValueError(f"rate divider must be >= 1, got {self.divider}")
        if not 0 <= self.phase < self.divider:
            raise ValueError(f"rate phase must be in [0, {self.divider}), got {self.phase}")

    def due(self, tick: int) -> bool:
        """True when the task runs at base tick `tick`."""
        return tick % self.divider == self.phase
