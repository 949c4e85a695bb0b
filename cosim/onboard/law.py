"""What an anticollision law is: the speed-planning part of target planning that the
obstacles decide, as a plug-in.

Ten times a second the target planner hands the law a `Situation`, everything the onboard
software knows that bears on the obstacles (its pose belief with covariance, its measured
speed, where it is on its path, the tracked obstacles, the scanner's latest obstacle points,
the proximity ring's latest echoes, the vehicle's limits), and the law answers with a
`Decision`: the highest speed it allows, and optionally the gap to the obstacle that decides
(the 30 Hz controller then brakes to stop `min_distance_m` short of it) or a deceleration it
asks for. A law never sees the world: only what the onboard software measured and
believes.

Around every law the vehicle keeps its own safety layer: the proximity ring's guard (a
standing vehicle does not move off with an echo beside it, a moving one stops for an echo
ahead), the scan watchdog (blind ahead: stop), and the controller's emergency brake when a
gap cannot be kept with the planned braking.

A law is a class (or any callable) taking `(config, **params)`, the scenario's
`anticollision` section compiled (`AnticollisionConfig`) and its `params`, and returning an
object with a `plan(situation) -> Decision` method. It is registered by name
(`cosim.onboard.laws.register_law`), declared as a Python entry point in the group
`cosim.anticollision_laws`, or named in a scenario as `package.module:Class`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

from cosim.errors import RunError
from cosim.footprints import Outline
from cosim.messages import PathMessage, ProximityReading
from cosim.onboard.localisation import PoseEstimate
from cosim.onboard.obstacles import Obstacle, ScanPoints


@dataclass(frozen=True, slots=True)
class VehicleLimits:
    """What the vehicle can do, as its software knows it."""

    outline: Outline
    """Its footprint about M, the middle of the rear axle (front, rear, half width) [m]."""
    max_speed_mps: float
    """Its cruise speed: the most the path allows anywhere [m/s]."""
    max_braking_mps2: float
    """Its full braking, the emergency brake [m/s^2]."""


@dataclass(frozen=True, slots=True)
class Situation:
    """What the onboard software knows at a planning instant (net frame, SI units).

    Attributes:
        t_s: planning time [s].
        pose: the pose belief at M, with its covariance.
        speed_mps: speed measured by the odometry [m/s].
        path: the path the vehicle follows (poses, arc length, allowed speed).
        progress_m: arc length of the vehicle's foot point on the path [m].
        path_speed_mps: the speed the path allows here, before the obstacles [m/s].
        obstacles: the tracked obstacles (position, velocity, radius, scans seen).
        points: the scanner's latest non-reflective returns (None before the first scan).
        echoes: the proximity ring's latest reading (None without a ring).
        limits: the vehicle's geometry and limits.
    """

    t_s: float
    pose: PoseEstimate
    speed_mps: float
    path: PathMessage
    progress_m: float
    path_speed_mps: float
    obstacles: Sequence[Obstacle]
    points: ScanPoints | None
    echoes: ProximityReading | None
    limits: VehicleLimits

    @property
    def standing(self) -> bool:
        """The vehicle stands (below 5 cm/s)."""
        return self.speed_mps < STANDING_MPS


STANDING_MPS = 0.05
"""Below this speed the vehicle counts as standing [m/s]."""


@dataclass(frozen=True, slots=True)
class Decision:
    """What a law allows.

    Attributes:
        speed_mps: the highest speed allowed now [m/s] (inf: the obstacles allow any).
        gap_m: distance from the front bumper to the obstacle that decides [m] (inf: none);
            the controller brakes at 30 Hz so as to stop `min_distance_m` short of it, and
            applies the emergency brake when the planned braking cannot.
        obstacle_id: the track that decides (None: none, or scan points).
        deceleration_mps2: a deceleration the law asks for now [m/s^2] (0: none), applied
            by the controller until the next decision.
    """

    speed_mps: float = math.inf
    gap_m: float = math.inf
    obstacle_id: int | None = None
    deceleration_mps2: float = 0.0

    def problem(self) -> str | None:
        """Why the decision is nonsense (None if it is not): a speed or gap that is NaN
        or negative, a deceleration that is NaN, negative or infinite."""
        for name in ("speed_mps", "gap_m"):
            value = getattr(self, name)
            if not isinstance(value, int | float) or math.isnan(value) or value < 0.0:
                return f"{name} = {value!r} (a number >= 0, inf for none)"
        d = self.deceleration_mps2
        if not isinstance(d, int | float) or not math.isfinite(d) or d < 0.0:
            return f"deceleration_mps2 = {d!r} (a finite number >= 0)"
        return None


FREE = Decision()
"""Nothing in the way."""


class AnticollisionLaw(Protocol):
    """An anticollision law: the speed the obstacles allow, from what the vehicle knows."""

    def plan(self, situation: Situation) -> Decision:
        """The decision at this planning instant (called at 10 Hz, in time order)."""


LawFactory = Callable[..., AnticollisionLaw]
"""What is registered: called once per cybercar with the compiled `anticollision` section
(`AnticollisionConfig`) and, by name, the scenario's `params`."""


@dataclass(frozen=True, slots=True)
class LawChoice:
    """The law a cybercar drives with: its name, what makes it, and the scenario's params."""

    name: str
    make: LawFactory
    params: tuple[tuple[str, Any], ...]
    """The scenario's `params`, as sorted (name, value) pairs."""

    def build(self, config: Any) -> AnticollisionLaw:
        """A new law for one cybercar (`config`: its `AnticollisionConfig`)."""
        return self.make(config, **dict(self.params))


class LawError(RunError):
    """An anticollision law raised, or returned nonsense: the run stops, naming it."""
