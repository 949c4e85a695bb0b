"""A cybercar alone on a test track: no SUMO, no traffic, only its poles.

The same agent as in the co-simulation (sensors, onboard software, physics) drives a planned
path among the poles of a layout. Without SUMO a run costs a fraction of a second per
simulated minute, which is what Monte Carlo consistency tests and localisation benchmarks
over many seeds need.

`step_response` puts the tracking law to the test on a straight path: the cybercar is
pushed off its path by a lateral offset and a heading error (while cruising, or before it
moves off), and its return is recorded.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pyarrow as pa

from cosim.agent import EMPTY_ROAD, CybercarAgent, Status
from cosim.clock import Clock
from cosim.compile import body_config, onboard_config
from cosim.geometry import FloatArray, PolylineCursor, polyline_lengths
from cosim.messages import PathMessage
from cosim.onboard.cybercar import OnboardComputer
from cosim.onboard.localisation import PoleObservation
from cosim.prepare import prepare
from cosim.results.records import TRAJECTORY_SCHEMA
from cosim.scenario import CybercarSpec, Fault, Scenario
from cosim.world.physics import VehicleState
from cosim.world.road_users import RoadUsers
from cosim.world.sensors.ladar import TruePoles, build_scene
from cosim.world.vehicle import CybercarBody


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
          faults: Sequence[Fault] = ()) -> TrackRun:
    """Drive one cybercar along its route for `duration_s` (or to the end of its path),
    among `road_users` that stand still where they are, with `faults` (a scenario's: in its
    sensors, or missing, moved and spurious poles in the world).

    Raises:
        InputError: what `cosim.prepare` finds wrong with the route, poles or faults.
    """
    scenario = Scenario.model_validate({
        "name": "track", "network": net_file, "poles": poles_file, "duration_s": duration_s,
        "seed": seed, "step_length_s": step_length_s, "cybercars": [spec],
        "faults": list(faults)})
    run = prepare(scenario)
    clock = run.clock
    agent = CybercarAgent(spec, run.cybercars[0], clock, seed, run.world_poles, run.database)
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
        if (tick % clock.ticks_per_step == clock.ticks_per_step - 1
                and agent.end_of_step(clock.time_s(tick + 1)) is not None):
            break
    table = pa.Table.from_arrays(
        [pa.array(col, type=f.type) for col, f in zip(columns, TRAJECTORY_SCHEMA, strict=True)],
        schema=TRAJECTORY_SCHEMA)
    return TrackRun(table, observations, agent.status is Status.DONE)


@dataclass(frozen=True)
class StepResponse:
    """A cybercar's return to a straight path after being pushed off it.

    Attributes:
        t_s: time since the push [s].
        offset_m: lateral offset of M from the path, left > 0 [m].
        steering_rad: true steering angle [rad].
        speed_mps: true speed [m/s].
    """

    t_s: FloatArray
    offset_m: FloatArray
    steering_rad: FloatArray
    speed_mps: FloatArray

    def overshoot_m(self, offset_m: float, heading_rad: float) -> float:
        """Largest excursion beyond the path, on the side opposite to where the error
        started (the side of the offset; of the heading error for a pure heading error)
        [m]."""
        side = math.copysign(1.0, offset_m if offset_m != 0.0 else heading_rad)
        return max(float(-(side * self.offset_m).min()), 0.0)

    def swing_m(self, after_s: float) -> float:
        """Largest |offset| from `after_s` on [m]: what is left of the error (a limit
        cycle keeps it large)."""
        return float(np.abs(self.offset_m[self.t_s >= after_s]).max())


def straight_path(length_m: float, cruise_mps: float, decel_mps2: float = 1.0) -> PathMessage:
    """A straight path east from the origin, poses 0.5 m apart, at `cruise_mps` with a stop
    at the end."""
    x = np.arange(0.0, length_m + 0.25, 0.5)
    y = np.zeros_like(x)
    s = polyline_lengths(x, y)
    speed = np.minimum(cruise_mps, np.sqrt(2.0 * decel_mps2 * (s[-1] - s)))
    return PathMessage(0.0, s, x, y, np.zeros_like(x), np.zeros_like(x), speed, False)


def step_response(spec: CybercarSpec, offset_m: float, heading_rad: float, *,
                  moving: bool, duration_s: float = 25.0, seed: int = 1) -> StepResponse:
    """Push the cybercar `offset_m` to the left of a straight path (negative: right) and
    turn it by `heading_rad` (counter-clockwise), and record its return for `duration_s`.

    With `moving`, the push comes after 12 s of driving, at the cruise speed (the onboard
    software knows nothing of it but what its sensors tell); otherwise the cybercar starts
    there at rest. Its localisation should be `ground_truth` to test the control alone.
    """
    settle_s = 12.0 if moving else 0.0
    path = straight_path(spec.cruise_speed_mps * (settle_s + duration_s) + 100.0,
                         spec.cruise_speed_mps)
    if moving:
        run = follow(spec, path, settle_s + duration_s, push_at_s=settle_s,
                     push=(offset_m, heading_rad), seed=seed)
    else:
        run = follow(spec, path, duration_s, start=VehicleState(0.0, offset_m, heading_rad),
                     seed=seed)
    after = run.t_s >= settle_s - 1e-9
    return StepResponse(run.t_s[after] - settle_s, run.offset_m[after],
                        run.steering_rad[after], run.speed_mps[after])


@dataclass(frozen=True)
class PathRun:
    """A cybercar driving a path it was sent directly (no network).

    Attributes:
        t_s, offset_m, steering_rad, speed_mps: as in `StepResponse`, from the start.
        progress_m: arc length of the true position along the path [m].
        degraded: the onboard degraded-mode reason at each tick ("" when none).
    """

    t_s: FloatArray
    offset_m: FloatArray
    steering_rad: FloatArray
    speed_mps: FloatArray
    progress_m: FloatArray
    degraded: list[str]


def follow(spec: CybercarSpec, path: PathMessage, duration_s: float, *,
           start: VehicleState | None = None, push_at_s: float | None = None,
           push: tuple[float, float] = (0.0, 0.0), seed: int = 1) -> PathRun:
    """Send `path` to the cybercar standing at `start` (default: the path's first pose) and
    let it drive for `duration_s`, with no poles and nobody around. At `push_at_s` its
    true pose is moved `push[0]` to the left and turned `push[1]` [m, rad]."""
    clock = Clock.for_step(0.1)
    first = VehicleState(float(path.x_m[0]), float(path.y_m[0]), float(path.heading_rad[0]))
    body = CybercarBody(body_config(spec), start or first, seed, clock)
    onboard = OnboardComputer(onboard_config(spec, clock))
    onboard.receive(path)
    no_poles = TruePoles(np.zeros(0), np.zeros(0), np.zeros(0))
    cursor = PolylineCursor(path.x_m, path.y_m, path.s_m, path.loop)
    push_tick = -1 if push_at_s is None else round(push_at_s * clock.base_rate_hz)
    rows: list[tuple[float, float, float, float, float]] = []
    degraded: list[str] = []
    for tick in range(round(duration_s * clock.base_rate_hz)):
        if tick == push_tick:
            state = body.state
            left = state.heading_rad + 0.5 * math.pi
            body.state = replace(state, x_m=state.x_m + push[0] * math.cos(left),
                                 y_m=state.y_m + push[0] * math.sin(left),
                                 heading_rad=state.heading_rad + push[1])
        for message in body.sense(tick, clock.time_s(tick), lambda: build_scene(
                body.state.x_m, body.state.y_m, 25.0, no_poles, EMPTY_ROAD)):
            onboard.receive(message)
        command = onboard.tick(tick)
        state = body.state
        s, offset = cursor.locate(state.x_m, state.y_m)
        rows.append((clock.time_s(tick), offset, state.steering_rad, state.speed_mps, s))
        degraded.append(onboard.degraded or "")
        body.actuate(command)
    t, offsets, steering, speed, progress = (np.array(c, dtype=np.float64)
                                             for c in zip(*rows, strict=True))
    return PathRun(t, offsets, steering, speed, progress, degraded)
