"""An anticollision law in a package of its own: brake when the time to collision falls
below a threshold.

The nearest obstacle in the corridor ahead comes from cosim's own corridor geometry
(`cosim.onboard.anticollision.clearance`); the law then ignores it while the time to reach
it at the present speed is above `brake_below_s`, and below that asks for the constant
deceleration that stops `min_distance_m` short of it. Standing, it moves off once the gap
is more than `restart_gap_m`. Installed (see pyproject.toml), a scenario selects it with

    anticollision: {law: ttc, params: {brake_below_s: 3.0}}
"""

from __future__ import annotations

import math

from cosim.onboard.anticollision import AnticollisionConfig, clearance
from cosim.onboard.law import Decision, Situation


class TtcLaw:
    """Time-to-collision threshold braking."""

    def __init__(self, config: AnticollisionConfig, *, brake_below_s: float = 3.0,
                 restart_gap_m: float = 3.0) -> None:
        if brake_below_s <= 0.0 or restart_gap_m <= config.min_distance_m:
            raise ValueError("brake_below_s must be > 0 and restart_gap_m > min_distance_m")
        self.config = config
        self.brake_below_s = brake_below_s
        self.restart_gap_m = restart_gap_m

    def plan(self, situation: Situation) -> Decision:
        nearest = clearance(situation.path, situation.progress_m, list(situation.obstacles),
                            situation.points, self.config, standing=situation.standing)
        gap, v = nearest.gap_m, situation.speed_mps
        if not math.isfinite(gap):
            return Decision()
        if situation.standing:
            moving_off = gap > self.restart_gap_m
            return Decision(math.inf if moving_off else 0.0, gap, nearest.obstacle_id)
        room = gap - self.config.min_distance_m
        if room <= 0.0:
            return Decision(0.0, gap, nearest.obstacle_id, self.config.max_braking_mps2)
        if gap / v > self.brake_below_s:
            return Decision(math.inf, math.inf, nearest.obstacle_id)
        return Decision(math.inf, math.inf, nearest.obstacle_id,
                        min(v * v / (2.0 * room), self.config.max_braking_mps2))
