"""Localisation modes: how the onboard software estimates its pose from its messages.

Every mode implements the `Localiser` protocol and is registered by name in `LOCALISERS`;
the scenario's `localisation.mode` picks one. An unknown name is an error, never a fallback.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from cosim.messages import FloatArray, PoseFix
from cosim.onboard.odometry import OdometryIncrement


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


class Localiser(Protocol):
    """A localisation mode."""

    def on_pose_fix(self, fix: PoseFix) -> None:
        """A perfect pose measurement (`ground_truth` sensor)."""

    def on_odometry(self, t_s: float, increment: OdometryIncrement) -> None:
        """Odometry increment of one base tick."""

    def estimate(self) -> PoseEstimate | None:
        """Current belief, or None before the first usable measurement."""


class GroundTruthLocaliser:
    """Believes the perfect pose sensor (for ablation studies): belief = last fix."""

    def __init__(self) -> None:
        self._estimate: PoseEstimate | None = None

    def on_pose_fix(self, fix: PoseFix) -> None:
        """Adopt the fix."""
        self._estimate = PoseEstimate(fix.t_s, fix.x_m, fix.y_m, fix.heading_rad)

    def on_odometry(self, t_s: float, increment: OdometryIncrement) -> None:
        """Odometry is not used in this mode."""

    def estimate(self) -> PoseEstimate | None:
        """The last fix."""
        return self._estimate


LOCALISERS: dict[str, Callable[[], Localiser]] = {
    "ground_truth": GroundTruthLocaliser,
}
"""Localisation modes by scenario name."""


def make_localiser(mode: str) -> Localiser:
    """The localiser registered under `mode`.

    Raises:
        KeyError: for an unknown mode, listing the known ones.
    """
    try:
        return LOCALISERS[mode]()
    except KeyError:
        raise KeyError(f"unknown localisation mode {mode!r}; known: {sorted(LOCALISERS)}") from None
