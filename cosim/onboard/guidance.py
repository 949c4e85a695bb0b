"""Target planning (10 Hz): where on the path the vehicle should aim, and how fast, given the
path and the nearest obstacle (the paper's "target position ... depending on the path and
the nearest obstacle").

The planner projects the estimated pose on the path (a local search around the last foot
point), then picks the target pose one lookahead distance further along the path:
lookahead = max(lookahead_min, lookahead_time * v), plus `lead_time * v`. The lead is half
the steering response time: the tracking law looks at the target from the pose predicted
one response time ahead (`tracking`), so without a lead the lookahead it sees would shrink
by v times that time (under-damping slow-steering vehicles), and with all of it the target
would lie far enough ahead to cut the entries of bends (a 5 m corner entered from a
straight: 0.10 m off with all of it, 0.07 m with half).

The target carries the speed allowed there (`v_max` of eq. 11), taken from the path's speed
profile a little ahead of the vehicle so that the speed loop's lag does not carry it into a
bend too fast. Past the end of an open path the target slides along the tangent of the last
pose, and the allowed speed falls to zero exactly at the end. The obstacles on the path
lower it further (`anticollision.py`).
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

import numpy as np

from cosim.geometry import PolylineCursor
from cosim.messages import PathMessage, ProximityReading
from cosim.onboard.anticollision import AnticollisionConfig, proximity_guard
from cosim.onboard.law import (
    FREE,
    AnticollisionLaw,
    Decision,
    LawError,
    Situation,
    VehicleLimits,
)
from cosim.onboard.localisation import PoseEstimate
from cosim.onboard.obstacles import Obstacle, ScanPoints


@dataclass(frozen=True, slots=True)
class PlannerConfig:
    """Target-planning parameters."""

    lookahead_min_m: float
    """Shortest lookahead [m]."""
    lookahead_time_s: float
    """Lookahead per unit of speed [s]."""
    lead_time_s: float
    """Extra lookahead per unit of speed for the steering's response [s]."""
    anticollision: AnticollisionConfig | None
    """The obstacle law; None: obstacles are ignored."""
    speed_preview_s: float = 0.5
    """How far ahead (in time at the current speed) the allowed speed is read [s] (not a
    scenario field)."""
    arrival_tolerance_m: float = 0.05
    """Distance to the end of an open path under which the path counts as done [m] (not a
    scenario field)."""


@dataclass(frozen=True, slots=True)
class Target:
    """The target pose of eq. 10 and the speed allowed there.

    Attributes:
        t_s: planning time [s].
        x_m, y_m, heading_rad: target pose on the path (net frame).
        speed_mps: allowed speed v_max [m/s].
        lookahead_m: distance along the path from the vehicle's foot point [m].
        progress_m: arc length of the vehicle's foot point [m].
        finished: True once the end of an open path is reached.
        clearance: what the anticollision law allows (its speed is already in
            `speed_mps`).
        remaining_m: distance left to the end of an open path [m] (inf on a loop).
    """

    t_s: float
    x_m: float
    y_m: float
    heading_rad: float
    speed_mps: float
    lookahead_m: float
    progress_m: float
    finished: bool
    clearance: Decision = FREE
    remaining_m: float = math.inf
    """Distance left to the end of an open path [m] (inf on a loop)."""


class TargetPlanner:
    """Plans targets along one path."""

    def __init__(self, path: PathMessage, config: PlannerConfig) -> None:
        self.path = path
        self.config = config
        self._cursor = PolylineCursor(path.x_m, path.y_m, path.s_m, path.loop)
        self._heading = np.unwrap(path.heading_rad)
        ac = config.anticollision
        self.law: AnticollisionLaw | None = ac.law.build(ac) if ac is not None else None
        self.limits = VehicleLimits(ac.outline, ac.cruise_speed_mps, ac.max_braking_mps2
                                    ) if ac is not None else None
        self.distance_m = 0.0
        """Distance along the path of the last foot point, counting laps [m]."""
        # plain floats: one interpolation per planning cycle does not pay numpy's overhead
        self._s: list[float] = path.s_m.tolist()
        self._x: list[float] = path.x_m.tolist()
        self._y: list[float] = path.y_m.tolist()
        self._h: list[float] = self._heading.tolist()
        self._v: list[float] = path.speed_mps.tolist()

    def _interp(self, s_m: float, values: list[float]) -> float:
        """np.interp(s_m, path.s_m, values) (clamped at both ends)."""
        s = self._s
        if s_m <= s[0]:
            return values[0]
        if s_m >= s[-1]:
            return values[-1]
        i = bisect.bisect_right(s, s_m) - 1
        span = s[i + 1] - s[i]
        f = (s_m - s[i]) / span if span > 0.0 else 0.0
        return values[i] + f * (values[i + 1] - values[i])

    def plan(self, t_s: float, pose: PoseEstimate, speed_mps: float,
             obstacles: list[Obstacle] | None = None, points: ScanPoints | None = None,
             echoes: ProximityReading | None = None) -> Target:
        """Target for the vehicle at `pose` moving at `speed_mps`, among the tracked
        `obstacles`, the scanner's latest obstacle `points` and the proximity ring's latest
        `echoes`."""
        cfg = self.config
        path = self.path
        s, _ = self._cursor.locate(pose.x_m, pose.y_m)
        self.distance_m = s + self._cursor.laps * path.length_m if path.loop else s
        lookahead = max(cfg.lookahead_min_m, cfg.lookahead_time_s * speed_mps)
        x, y, heading = self._pose_at(s + lookahead + cfg.lead_time_s * speed_mps)
        finished = False
        remaining = math.inf
        if path.loop:
            speed = self._speed_ahead(s, cfg.speed_preview_s * speed_mps)
        else:
            remaining = path.length_m - s
            finished = remaining <= cfg.arrival_tolerance_m
            # Reading the profile half-way to the end makes the speed vanish exactly there.
            preview = min(cfg.speed_preview_s * speed_mps, 0.5 * max(remaining, 0.0))
            speed = 0.0 if finished else self._speed_ahead(s, preview)
        clear = FREE
        ac = cfg.anticollision
        if ac is not None and self.law is not None and self.limits is not None:
            clear = self._decide(Situation(t_s, pose, speed_mps, path, s, speed,
                                           obstacles or [], points, echoes, self.limits))
            clear = proximity_guard(clear, echoes, speed_mps, ac)
        return Target(t_s, x, y, heading, min(speed, clear.speed_mps), lookahead, s, finished,
                      clear, max(remaining, 0.0))

    def _decide(self, situation: Situation) -> Decision:
        """The law's decision, checked: a law that raises or answers nonsense stops the
        run, naming it."""
        assert self.law is not None and self.config.anticollision is not None
        name = self.config.anticollision.law.name
        try:
            decision = self.law.plan(situation)
        except Exception as exc:
            raise LawError(f"anticollision law {name!r} raised {type(exc).__name__} at "
                           f"t = {situation.t_s:.2f} s: {exc}") from exc
        problem = (decision.problem() if isinstance(decision, Decision)
                   else f"returned a {type(decision).__name__}, not a Decision")
        if problem is not None:
            raise LawError(f"anticollision law {name!r} at t = {situation.t_s:.2f} s: "
                           f"{problem}")
        return decision

    def _pose_at(self, s_m: float) -> tuple[float, float, float]:
        path = self.path
        if path.loop:
            s_m %= path.length_m
        elif s_m > path.length_m:
            extra = s_m - path.length_m
            h = float(path.heading_rad[-1])
            return (float(path.x_m[-1]) + extra * math.cos(h),
                    float(path.y_m[-1]) + extra * math.sin(h), h)
        return (self._interp(s_m, self._x), self._interp(s_m, self._y),
                self._interp(s_m, self._h))

    def _speed_ahead(self, s_m: float, preview_m: float) -> float:
        """The lower of the allowed speeds here and `preview_m` further on [m/s]."""
        path = self.path
        here, ahead = s_m, s_m + preview_m
        if path.loop:
            here, ahead = here % path.length_m, ahead % path.length_m
        return min(self._interp(here, self._v), self._interp(ahead, self._v))
