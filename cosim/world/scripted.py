"""The scripted actors of a run in SUMO: the pedestrians and vehicles of the scenario's
events, put into SUMO before the first step and moved by us every step once their trigger
fires.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import replace
from typing import TYPE_CHECKING

from cosim.events import Actor, ActorState
from cosim.world.network import RoadNetwork

if TYPE_CHECKING:  # the run hands the bridge in; this module runs without SUMO
    from cosim.world.sumo_bridge import SumoBridge


class ScriptedActors:
    """The scripted actors of one run, and what SUMO knows of them."""

    def __init__(self, actors: Sequence[Actor]) -> None:
        self.actors = [replace(actor) for actor in actors]
        """Copies: a run fires their triggers, the prepared ones stay at rest."""
        self.states: dict[str, ActorState] = {}
        """Where each stands now (its true state, for the cybercars' sensors)."""
        self._held: set[str] = set()
        """Scripted vehicles that stand at a SUMO stop (no longer moved every step)."""

    def insert(self, bridge: SumoBridge, network: RoadNetwork) -> None:
        """Put every actor into SUMO where it waits for its trigger."""
        for actor in self.actors:
            state = actor.state(0.0)
            if actor.kind == "person":
                edge = network.nearest_edge(state.x_m, state.y_m, "pedestrian")
                bridge.add_person(actor.id, edge, state.x_m, state.y_m, state.heading_rad,
                                  actor.width_m)
            else:
                edge = network.nearest_edge(state.x_m, state.y_m, "passenger")
                bridge.add_scripted_vehicle(actor.id, edge, state.x_m, state.y_m,
                                            state.heading_rad, actor.length_m, actor.width_m)
            self.states[actor.id] = state

    def move(self, t_next: float, bridge: SumoBridge,
             time_to_arrival: Callable[[Actor], float]) -> list[Actor]:
        """Fire the triggers due at `t_next` and move every actor to where it is then;
        returns the actors whose trigger fired now."""
        started = []
        for actor in self.actors:
            was_waiting = actor.started_s is None
            tta = (time_to_arrival(actor) if was_waiting and actor.trigger_tta_s is not None
                   else math.inf)
            actor.update(t_next, tta)
            if was_waiting and actor.started_s is not None:
                started.append(actor)
            state = actor.state(t_next)
            if actor.kind == "person":
                bridge.move_person(actor.id, state.x_m, state.y_m, state.heading_rad)
            elif actor.id not in self._held:
                bridge.move_vehicle(actor.id, state.x_m, state.y_m, state.heading_rad,
                                    state.speed_mps, actor.length_m)
                # scripted vehicles stand still: once SUMO has them on a lane, a stop keeps
                # them there for good (a waiting vehicle is teleported away after 300 s)
                if t_next > 0.0 and state.speed_mps == 0.0 and bridge.hold_vehicle(actor.id):
                    self._held.add(actor.id)
            self.states[actor.id] = state
        return started
