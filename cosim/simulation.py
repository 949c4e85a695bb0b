"""The lockstep loop: one clock, SUMO, the cybercars and the recorder.

Per SUMO step of length h (a whole number n of base ticks), at SUMO time t:

1. read SUMO at t: the road users around each cybercar (context subscriptions), from which
   true footprint contacts are computed; cybercars due to depart are inserted;
2. run the n base ticks of every cybercar from t to t + h: sensors measure the truth,
   the onboard computer runs its due tasks and answers with an actuator command, physics
   integrates the tick; each tick is recorded;
3. write every cybercar's pose and speed at t + h into SUMO and keep its SUMO route equal to
   its remaining path; remove the cybercars whose path is done;
4. SUMO steps to t + h.

SUMO's traffic therefore reacts to a cybercar with one step of delay, as it does to any of
its own vehicles, and at every step boundary SUMO and the co-simulation agree on where every
cybercar stands.
"""

from __future__ import annotations

import hashlib
import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from cosim import __version__
from cosim.clock import Clock
from cosim.errors import RunError
from cosim.metrics.tracking import cybercar_metrics
from cosim.onboard.cybercar import OnboardComputer, OnboardConfig
from cosim.onboard.guidance import PlannerConfig
from cosim.onboard.odometry import OdometryCalibration
from cosim.onboard.tracking import ControllerConfig
from cosim.results.writer import ColumnWriter, JsonlWriter, write_json
from cosim.scenario import CybercarSpec, Scenario, file_sha256, input_files
from cosim.world.central import PathFollower, PlannedPath, plan_path
from cosim.world.contacts import ContactMonitor
from cosim.world.demand import generate_demand
from cosim.world.network import RoadNetwork, load_network
from cosim.world.physics import VehicleState
from cosim.world.poles import load_layout
from cosim.world.sumo_bridge import SumoBridge, SumoError, sumo_version
from cosim.world.vehicle import CybercarBody

SENSING_RADIUS_M = 30.0
"""Radius of the context subscriptions around each cybercar [m]."""
ARRIVAL_TOLERANCE_M = 0.5
"""A cybercar at rest this close to the end of its path has completed it [m]."""

TRAJECTORY_SCHEMA = pa.schema([
    ("t", pa.float64()),
    ("cybercar", pa.dictionary(pa.int32(), pa.string())),
    ("x", pa.float64()),
    ("y", pa.float64()),
    ("heading", pa.float64()),
    ("speed", pa.float64()),
    ("steering", pa.float64()),
    ("odometer", pa.float64()),
    ("path_offset", pa.float64()),
    ("est_x", pa.float64()),
    ("est_y", pa.float64()),
    ("est_heading", pa.float64()),
    ("steering_cmd", pa.float64()),
    ("speed_cmd", pa.float64()),
])
"""Columns of trajectories.parquet, one row per cybercar per base tick while it drives.

SI units, net frame: x, y of M [m], heading [rad], speed [m/s], steering [rad], odometer
(true distance since departure) [m], path_offset (true signed distance from the path, left
positive) [m], est_* the onboard belief, *_cmd the tracking-law commands.
"""

WALL_CLOCK_FIELDS = ("wall_time_s", "real_time_factor")
"""Fields of summary.json that depend on the machine, not on the scenario and seed."""


class Status(Enum):
    """Life of a cybercar in a run."""

    WAITING = "waiting"
    DRIVING = "driving"
    DONE = "done"


@dataclass
class CybercarRun:
    """One cybercar in a run: world body, onboard computer and bookkeeping."""

    spec: CybercarSpec
    planned: PlannedPath
    onboard: OnboardComputer
    follower: PathFollower
    body: CybercarBody | None = None
    status: Status = Status.WAITING
    depart_time_s: float | None = None
    arrival_time_s: float | None = None
    contacts: ContactMonitor = field(default_factory=ContactMonitor)


def onboard_config(spec: CybercarSpec, clock: Clock) -> OnboardConfig:
    """What the onboard software of a cybercar is configured with (nominal values only)."""
    vehicle = spec.vehicle.to_params()
    g = spec.guidance
    return OnboardConfig(
        localisation_mode=spec.localisation.mode,
        odometry=OdometryCalibration(vehicle.wheelbase_m, spec.sensors.encoder.wheel_radius_m,
                                     spec.sensors.encoder.counts_per_rev),
        planner=PlannerConfig(g.lookahead_min_m, g.lookahead_time_s),
        controller=ControllerConfig(
            k_xy=g.k_xy, k_psi=g.k_psi, steer_kp_per_s=g.steer_kp_per_s,
            steer_ki_per_s2=g.steer_ki_per_s2, speed_kp_per_s=g.speed_kp_per_s,
            speed_ki_per_s2=g.speed_ki_per_s2, wheelbase_m=vehicle.wheelbase_m,
            max_steer_rad=vehicle.max_steer_rad,
            max_steer_rate_radps=vehicle.max_steer_rate_radps,
            max_accel_mps2=min(vehicle.max_accel_mps2, g.accel_comfort_mps2),
            max_brake_mps2=vehicle.max_brake_mps2),
        base_rate_hz=clock.base_rate_hz,
        planning_divider=clock.base_rate_hz // 10,
    )


def plan_cybercars(scenario: Scenario, network: RoadNetwork, source: Path | None
                   ) -> list[PlannedPath]:
    """Plan every cybercar's path (this is also the semantic check of the routes).

    Raises:
        InputError: a route that does not fit the network.
    """
    return [plan_path(car, network, source=source, field=f"cybercars[{i}]")
            for i, car in enumerate(scenario.cybercars)]


ProgressCallback = Callable[[float, float], None]
"""Called with (simulated time, duration) [s] as the run advances."""
PhaseCallback = Callable[[str], None]
"""Called with a short description of what the run is doing, when that changes."""


class Simulation:
    """A run of one scenario into one run directory."""

    def __init__(self, scenario: Scenario, run_dir: Path, *, source: Path | None = None,
                 progress: ProgressCallback | None = None,
                 phase: PhaseCallback | None = None) -> None:
        self.scenario = scenario
        self.run_dir = run_dir
        self.source = source
        self.progress = progress
        self.phase = phase
        self.clock = Clock.for_step(scenario.step_length_s)
        self.network = load_network(scenario.network)
        self.poles = (load_layout(scenario.poles, self.network, source=source)
                      if scenario.poles is not None else [])
        planned = plan_cybercars(scenario, self.network, source)
        self.cars = [
            CybercarRun(spec, plan, OnboardComputer(onboard_config(spec, self.clock)),
                        PathFollower(plan))
            for spec, plan in zip(scenario.cybercars, planned, strict=True)
        ]
        self.bridge = SumoBridge()
        self.max_persons = 0
        self.max_vehicles = 0

    # ------------------------------------------------------------------ run

    def run(self) -> dict[str, Any]:
        """Run to the end; returns the summary (also written to summary.json).

        Raises:
            InputError: the demand cannot be generated on this network.
            RunError: SUMO failed during the run.
        """
        self.run_dir.mkdir(parents=True, exist_ok=True)
        stale = self.run_dir / "summary.json"
        if stale.exists():
            stale.unlink()
        scenario = self.scenario
        wall_start = time.perf_counter()
        self._announce("generating demand")
        routes = generate_demand(scenario.demand, scenario.network, scenario.duration_s,
                                 scenario.seed, self.run_dir / "demand", self.source)
        self._write_paths()
        trajectories = ColumnWriter(self.run_dir / "trajectories.parquet", TRAJECTORY_SCHEMA)
        events = JsonlWriter(self.run_dir / "events.jsonl")
        steps = round(scenario.duration_s / scenario.step_length_s)
        try:
            self._announce("starting SUMO")
            self.bridge.start(scenario.network, routes, step_length_s=scenario.step_length_s,
                              seed=scenario.seed, log_file=self.run_dir / "sumo.log")
            self._announce("running")
            for step in range(steps):
                self._step(step, trajectories, events)
                if self.progress is not None:
                    self.progress((step + 1) * scenario.step_length_s, scenario.duration_s)
        except SumoError as exc:
            raise RunError(f"SUMO failed: {exc}") from None
        finally:
            self.bridge.close()
            trajectories.close()
            events.close()
        wall = time.perf_counter() - wall_start
        self._announce("writing the summary")
        summary = self._summary(steps * scenario.step_length_s, wall)
        write_json(self.run_dir / "summary.json", summary)
        return summary

    def _announce(self, what: str) -> None:
        if self.phase is not None:
            self.phase(what)

    def _step(self, step: int, trajectories: ColumnWriter, events: JsonlWriter) -> None:
        clock = self.clock
        first_tick = step * clock.ticks_per_step
        t = clock.time_s(first_tick)
        for car in self.cars:
            if car.status is Status.WAITING and car.spec.depart_s <= t + 1e-9:
                self._depart(car, t, events)
            elif car.status is Status.DRIVING:
                self._check_contacts(car, t, events)
        for k in range(clock.ticks_per_step):
            tick = first_tick + k
            t_k = clock.time_s(tick)
            for car in self.cars:
                if car.status is Status.DRIVING:
                    self._tick(car, tick, t_k, trajectories)
        t_next = clock.time_s(first_tick + clock.ticks_per_step)
        for car in self.cars:
            if car.status is Status.DRIVING:
                self._sync(car, t_next, events)
        self.bridge.step()
        persons, vehicles = self.bridge.counts()
        self.max_persons = max(self.max_persons, persons)
        self.max_vehicles = max(self.max_vehicles, vehicles)

    def _depart(self, car: CybercarRun, t: float, events: JsonlWriter) -> None:
        path = car.planned.message
        start = VehicleState(float(path.x_m[0]), float(path.y_m[0]),
                             float(path.heading_rad[0]))
        car.body = CybercarBody(car.spec, start, self.scenario.seed)
        car.status = Status.DRIVING
        car.depart_time_s = t
        car.onboard.receive(path)
        self.bridge.insert(car.spec.id, car.follower.remaining_route(), start.x_m, start.y_m,
                           start.heading_rad, 0.0, car.body.params, SENSING_RADIUS_M)
        events.write({"t": t, "type": "departure", "cybercar": car.spec.id,
                      "x": start.x_m, "y": start.y_m,
                      "route": list(car.planned.route_edges)})

    def _tick(self, car: CybercarRun, tick: int, t_k: float, out: ColumnWriter) -> None:
        body = car.body
        assert body is not None
        for message in body.sense(t_k):
            car.onboard.receive(message)
        command = car.onboard.tick(tick)
        state = body.state
        offset = car.follower.update(state.x_m, state.y_m)
        tel = car.onboard.telemetry()
        pose = tel.pose
        nan = math.nan
        out.append((t_k, car.spec.id, state.x_m, state.y_m, state.heading_rad,
                    state.speed_mps, state.steering_rad, body.odometer_m, offset,
                    pose.x_m if pose else nan, pose.y_m if pose else nan,
                    pose.heading_rad if pose else nan, tel.steering_cmd_rad,
                    tel.speed_cmd_mps))
        body.actuate(command, self.clock.dt_s)

    def _sync(self, car: CybercarRun, t_next: float, events: JsonlWriter) -> None:
        body = car.body
        assert body is not None
        state = body.state
        car.follower.update(state.x_m, state.y_m)
        if (car.follower.at_end(state.x_m, state.y_m, ARRIVAL_TOLERANCE_M)
                and state.speed_mps < 0.05):
            car.status = Status.DONE
            car.arrival_time_s = t_next
            self.bridge.remove(car.spec.id)
            events.write({"t": t_next, "type": "arrival", "cybercar": car.spec.id,
                          "x": state.x_m, "y": state.y_m, "distance_m": body.odometer_m})
            return
        self.bridge.place(car.spec.id, state.x_m, state.y_m, state.heading_rad,
                          state.speed_mps, car.follower.lane_id)
        self.bridge.keep_route(car.spec.id, car.follower.remaining_route())

    def _check_contacts(self, car: CybercarRun, t: float, events: JsonlWriter) -> None:
        body = car.body
        assert body is not None
        users = self.bridge.neighbours(car.spec.id)
        for contact in car.contacts.update(body.state, body.params, users):
            events.write({"t": t, "type": "collision", "cybercar": car.spec.id,
                          "other": contact.other_id, "kind": contact.kind,
                          "cybercar_speed_mps": contact.cybercar_speed_mps,
                          "other_speed_mps": contact.other_speed_mps,
                          "x": body.state.x_m, "y": body.state.y_m})

    # ------------------------------------------------------------------ outputs

    def _write_paths(self) -> None:
        writer = ColumnWriter(self.run_dir / "paths.parquet", pa.schema([
            ("cybercar", pa.dictionary(pa.int32(), pa.string())), ("s", pa.float64()),
            ("x", pa.float64()), ("y", pa.float64()), ("heading", pa.float64()),
            ("curvature", pa.float64()), ("speed", pa.float64())]))
        try:
            for car in self.cars:
                m = car.planned.message
                for row in zip(m.s_m, m.x_m, m.y_m, m.heading_rad, m.curvature_1pm,
                               m.speed_mps, strict=True):
                    writer.append((car.spec.id, *map(float, row)))
        finally:
            writer.close()

    def _summary(self, sim_time_s: float, wall_s: float) -> dict[str, Any]:
        scenario = self.scenario
        table = pq.read_table(self.run_dir / "trajectories.parquet")
        cars: dict[str, Any] = {}
        for car in self.cars:
            metrics = cybercar_metrics(table, car.spec.id)
            metrics["completed"] = car.status is Status.DONE
            metrics["depart_time_s"] = car.depart_time_s
            metrics["arrival_time_s"] = car.arrival_time_s
            metrics["path_length_m"] = car.planned.message.length_m
            metrics["collisions"] = car.contacts.total
            cars[car.spec.id] = metrics
        scenario_json = json.dumps(scenario.model_dump(mode="json"), sort_keys=True)
        return {
            "complete": True,
            "scenario": scenario.name,
            "seed": scenario.seed,
            "sim_time_s": sim_time_s,
            "wall_time_s": wall_s,
            "real_time_factor": sim_time_s / wall_s if wall_s > 0 else None,
            "cosim_version": __version__,
            "sumo_version": sumo_version(),
            "inputs": {
                "scenario_sha256": _sha256_text(scenario_json),
                "files": {p.name: file_sha256(p) for p in input_files(scenario)},
            },
            "sumo": {"max_persons": self.max_persons, "max_vehicles": self.max_vehicles},
            "cybercars": cars,
        }


def _sha256_text(text: str) -> str:
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def run_scenario(scenario: Scenario, run_dir: Path, *, source: Path | None = None,
                 progress: ProgressCallback | None = None) -> dict[str, Any]:
    """Run a scenario into `run_dir` and return its summary.

    Raises:
        InputError: bad input found while preparing the run (routes, demand).
        RunError: the run failed.
    """
    return Simulation(scenario, run_dir, source=source, progress=progress).run()
