"""A cybercar alone on a test track: no SUMO, no traffic, only its poles.

The same agent as in the co-simulation (sensors, onboard software, physics) drives a planned
path among the poles of a layout. Without SUMO a run costs a fraction of a second per
simulated minute, which is what Monte Carlo consistency tests and localisation benchmarks
over many seeds need.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import pyarrow as pa

from cosim.agent import EMPTY_ROAD, TRAJECTORY_SCHEMA, CybercarAgent, Status
from cosim.clock import Clock
from cosim.onboard.localisation import PoleObservation
from cosim.scenario import CybercarSpec, Fault
from cosim.simulation import true_poles
from cosim.world.central import plan_path
from cosim.world.faults import NO_FAULTS, SensorFaults, poles_in_the_world
from cosim.world.network import load_network
from cosim.world.poles import load_layout
from cosim.world.sumo_bridge import RoadUsers
from poles_gis.database import PoleDatabase


@dataclass(frozen=True)
class TrackRun:
    """The records of one run on a track."""

    trajectory: pa.Table
    """Rows as in trajectories.parquet."""
    observations: list[PoleObservation]
    """Every pole observation of the onboard software."""
    completed: bool
    """The cybercar reached the end of its path."""


def drive(spec: CybercarSpec, net_file: Path, poles_file: Path, duration_s: float,
          seed: int, step_length_s: float = 0.1, road_users: RoadUsers = EMPTY_ROAD,
          faults: SensorFaults = NO_FAULTS, map_faults: Sequence[Fault] = ()) -> TrackRun:
    """Drive one cybercar along its route for `duration_s` (or to the end of its path),
    among `road_users` that stand still where they are, with `faults` in its sensors and
    `map_faults` (missing, moved, spurious poles) in the world."""
    clock = Clock.for_step(step_length_s)
    network = load_network(net_file)
    layout = load_layout(poles_file, network)
    planned = plan_path(spec, network)
    world = poles_in_the_world(true_poles(layout), list(map_faults), seed, (planned.message,))
    agent = CybercarAgent(spec, planned, clock, seed, world, PoleDatabase.from_poles(layout),
                          faults=faults)
    agent.depart(0.0)
    agent.users = road_users
    columns: list[list[object]] = [[] for _ in TRAJECTORY_SCHEMA.names]
    observations: list[PoleObservation] = []
    body = agent.body
    assert body is not None
    for tick in range(round(duration_s * clock.base_rate_hz)):
        row = agent.tick(tick, clock.time_s(tick))
        for column, value in zip(columns, row, strict=True):
            column.append(value)
        observations += agent.observations()
        if tick % clock.ticks_per_step == clock.ticks_per_step - 1:
            state = body.state
            if agent.follower.at_end(state.x_m, state.y_m, 0.5) and state.speed_mps < 0.05:
                agent.status = Status.DONE
                break
    table = pa.Table.from_arrays(
        [pa.array(col, type=f.type) for col, f in zip(columns, TRAJECTORY_SCHEMA, strict=True)],
        schema=TRAJECTORY_SCHEMA)
    return TrackRun(table, observations, agent.status is Status.DONE)
