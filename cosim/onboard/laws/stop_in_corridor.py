"""`stop_in_corridor`: the seed's law. Slow down for what is, or will be, in the corridor
ahead, by the stopping-distance law, stop short of it, and move off only once the corridor
has stayed clear for `restart_delay_s` (`cosim.onboard.anticollision`)."""

from __future__ import annotations

import math

from cosim.onboard.anticollision import AnticollisionConfig, clearance, proximity_guard
from cosim.onboard.law import FREE, Decision, Situation


class StopInCorridor:
    """The stopping-distance law on the corridor ahead, with a restart delay."""

    def __init__(self, config: AnticollisionConfig) -> None:
        self.config = config
        self._blocked_s = -math.inf
        """When the vehicle last stood with the corridor blocked [s]."""

    def plan(self, situation: Situation) -> Decision:
        """The speed the corridor allows (see `cosim.onboard.anticollision`)."""
        cfg, now = self.config, situation
        decision = FREE
        if now.obstacles or now.points is not None:
            decision = clearance(now.path, now.progress_m, list(now.obstacles), now.points,
                                 cfg, standing=now.standing)
        decision = proximity_guard(decision, now.echoes, now.speed_mps, cfg)
        if now.standing and decision.speed_mps < 0.05:
            self._blocked_s = now.t_s
        if now.t_s - self._blocked_s < cfg.restart_delay_s and now.standing:
            decision = Decision(0.0, min(decision.gap_m, cfg.min_distance_m),
                                decision.obstacle_id)
        return decision
