"""The progress watchdog: a cybercar that makes no headway along its path while nothing
holds it back has stalled, and must say so rather than stand there for ever.

The watchdog sees only what the onboard software knows: where its estimated pose projects
on the path (the foot point's arc length) and the speed its own target planning allows.
While the planning allows at least `moving_mps` (no obstacle in the corridor, no degraded
mode, not at the end of the path, not in the calibration standstill), the foot point must
advance `progress_m` within every `timeout_s`; if it does not, the vehicle has stalled (a
corner it cannot turn, a law that cannot bring it back to its path, a brake that holds).
A stall is final: the vehicle stops and waits for an operator.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class ProgressConfig:
    """When the lack of progress counts as a stall."""

    timeout_s: float
    """Time without progress, while free to move, after which the vehicle has stalled [s]."""
    progress_m: float = 0.5
    """Headway along the path that counts as progress [m]."""
    moving_mps: float = 0.2
    """Allowed speed at and above which the vehicle is free to move [m/s]."""


class ProgressWatch:
    """Watches one vehicle's headway along its path."""

    def __init__(self, config: ProgressConfig) -> None:
        self.config = config
        self.stalled_at_s: float | None = None
        """When the vehicle stalled (None: it has not)."""
        self._from_m = 0.0
        """Where the current wait for progress began (arc length) [m]."""
        self._since_s: float | None = None
        """When it began (None: held back, not waiting)."""

    def update(self, t_s: float, progress_m: float, allowed_mps: float) -> bool:
        """Account for the foot point at `progress_m` (arc length, counting laps) and the
        speed the planning allows at `t_s`; True once the vehicle has stalled."""
        if self.stalled_at_s is not None:
            return True
        cfg = self.config
        if allowed_mps < cfg.moving_mps:
            self._since_s = None  # held back: waiting is not stalling
            return False
        if self._since_s is None or progress_m >= self._from_m + cfg.progress_m:
            self._from_m, self._since_s = progress_m, t_s
            return False
        if t_s - self._since_s >= cfg.timeout_s:
            self.stalled_at_s = t_s
            return True
        return False
