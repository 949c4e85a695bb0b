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

import contextlib
import hashlib
import json
import math
import signal
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from cosim import __version__
from cosim.agent import NEIGHBOUR_SCHEMA, TRAJECTORY_SCHEMA, CybercarAgent, Status
from cosim.compile import vehicle_params
from cosim.errors import RunError
from cosim.metrics.localisation import localisation_metrics
from cosim.metrics.safety import (
    SAFETY_KEYS,
    EgoTrack,
    as_neighbour_arrays,
    conflicts,
    safety_metrics,
)
from cosim.metrics.tracking import cybercar_metrics, cybercar_rows
from cosim.onboard.cybercar import STALLED
from cosim.prepare import PreparedRun, prepare
from cosim.results.plots import plot_localisation, plot_safety
from cosim.results.writer import ColumnWriter, JsonlWriter, read_jsonl, write_json
from cosim.scenario import Scenario, file_sha256, input_files
from cosim.world.actors import Actor, ActorState, speed_plan, time_to_reach, with_truth
from cosim.world.demand import generate_demand
from cosim.world.live_view import CarBelief, GuiOptions, LiveView
from cosim.world.sensors.ladar import TruePoles
from cosim.world.sumo_bridge import GuiLaunch, SumoBridge, sumo_version
from cosim.world.sumo_tools import SumoError

SENSING_RADIUS_M = 30.0
"""Radius of the context subscriptions around each cybercar [m]."""
ARRIVAL_TOLERANCE_M = 0.5
"""A cybercar at rest this close to the end of its path has completed it [m]."""

WALL_CLOCK_FIELDS = ("wall_time_s", "real_time_factor")
"""Fields of summary.json that depend on the machine, not on the scenario and seed."""

__all__ = ["TRAJECTORY_SCHEMA", "WALL_CLOCK_FIELDS", "Simulation", "run_scenario"]


ProgressCallback = Callable[[float, float], None]
"""Called with (simulated time, time the run stops at) [s] as the run advances."""
PhaseCallback = Callable[[str], None]
"""Called with a short description of what the run is doing, when that changes."""


class Simulation:
    """A run of one scenario into one run directory."""

    def __init__(self, scenario: Scenario, run_dir: Path, *, source: Path | None = None,
                 progress: ProgressCallback | None = None,
                 phase: PhaseCallback | None = None, gui: GuiOptions | None = None,
                 prepared: PreparedRun | None = None) -> None:
        """Prepare the run (`cosim.prepare`, unless `prepared` is given for `scenario`).

        Raises:
            InputError: what `prepare` finds wrong with the scenario.
        """
        run = prepared if prepared is not None else prepare(scenario, source)
        self.scenario = scenario
        self.run_dir = run_dir
        self.source = source
        self.progress = progress
        self.phase = phase
        self.clock = run.clock
        self.network = run.network
        self.cars = [CybercarAgent(spec, car, self.clock, scenario.seed, run.world_poles,
                                   run.database)
                     for spec, car in zip(scenario.cybercars, run.cybercars, strict=True)]
        self.actors = [replace(actor) for actor in run.actors]
        layout = list(run.layout)
        world_poles = run.world_poles
        self._actor_states: dict[str, ActorState] = {}
        self._held: set[str] = set()
        """Scripted vehicles that stand at a SUMO stop (no longer moved every step)."""
        self._degraded: dict[str, str | None] = {}
        self._stalls: dict[str, dict[str, float]] = {}
        """Where and when each stalled cybercar stalled."""
        self.layout = layout
        self.world_poles = world_poles
        self.gui = gui
        self.bridge = SumoBridge(GuiLaunch(gui.delay_ms) if gui is not None else None)
        self.view: LiveView | None = None
        self._to_follow: list[str] = []
        """Cybercars added to SUMO this step, for the live view to follow after it."""
        self.max_persons = 0
        self.max_vehicles = 0

    # ------------------------------------------------------------------ run

    def run(self) -> dict[str, Any]:
        """Run to the end (`Scenario.end_s`: `stop_at_s`, else `duration_s`); returns the
        summary (also written to summary.json).

        Ctrl-C (SIGINT) or SIGTERM stops the run at the end of the current step: what was
        recorded is written out and measured, and summary.json says `"complete": false`
        with the reason. A second signal stops at once, without a summary.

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
        self._write_poles()
        write_json(self.run_dir / "scenario.json", self.scenario.model_dump(mode="json"))
        trajectories = ColumnWriter(self.run_dir / "trajectories.parquet", TRAJECTORY_SCHEMA)
        neighbours = ColumnWriter(self.run_dir / "neighbours.parquet", NEIGHBOUR_SCHEMA)
        events = JsonlWriter(self.run_dir / "events.jsonl")
        steps = round(scenario.end_s / scenario.step_length_s)
        done = 0
        stop: list[str] = []
        try:
            try:
                self._announce("starting SUMO")
                self.bridge.start(scenario.network, routes,
                                  step_length_s=scenario.step_length_s, seed=scenario.seed,
                                  log_file=self.run_dir / "sumo.log",
                                  extra_args=("--pedestrian.striping.jamtime",
                                              repr(scenario.demand.pedestrian_jam_time_s)))
                self._insert_actors()
                if self.gui is not None:
                    self.view = LiveView(self.bridge.api, self.gui.follow)
                    self.view.draw_poles(self.layout, self.world_poles)
                self._announce("running")
                with _stop_requests() as stop:
                    for step in range(steps):
                        if stop:
                            break
                        if (self.view is not None and self.gui is not None
                                and self.gui.screenshot is not None and step == steps - 1):
                            self.view.screenshot(self.gui.screenshot)
                        try:
                            self._step(step, trajectories, neighbours, events)
                        except Exception as exc:
                            if not self.bridge.connection_lost(exc):
                                raise
                            stop.append("closing the sumo-gui window")
                            break
                        done = step + 1
                        if self.progress is not None:
                            self.progress(done * scenario.step_length_s, scenario.end_s)
            except SumoError as exc:
                raise RunError(f"SUMO failed: {exc}") from None
            finally:
                self.bridge.close()
                trajectories.close()
                neighbours.close()
            self._announce("measuring safety")
            safety = self._safety(events)
        finally:
            events.close()
        wall = time.perf_counter() - wall_start
        self._announce("writing the summary")
        reason = (f"interrupted by {stop[0]} at t = {done * scenario.step_length_s:g} s"
                  if stop else None)
        summary = self._summary(done * scenario.step_length_s, wall, safety, reason)
        write_json(self.run_dir / "summary.json", summary)
        return summary

    def _safety(self, events: JsonlWriter) -> dict[str, dict[str, Any]]:
        """Safety metrics of every cybercar from the records; conflicts become events."""
        table = pq.read_table(self.run_dir / "trajectories.parquet")
        around = pq.read_table(self.run_dir / "neighbours.parquet")
        out = {}
        for car in self.cars:
            rows = cybercar_rows(table, car.id)
            if rows.num_rows < 2:  # never drove
                out[car.id] = dict.fromkeys(SAFETY_KEYS)
                continue
            params = vehicle_params(car.spec.vehicle)
            ego = EgoTrack(rows["t"].to_numpy(), rows["x"].to_numpy(), rows["y"].to_numpy(),
                           rows["heading"].to_numpy(), rows["speed"].to_numpy(),
                           params.length_m, params.width_m, params.rear_axle_to_centre_m)
            users = as_neighbour_arrays(around, car.id)
            for c in conflicts(ego, users):
                events.write({"t": c.start_s, "type": "conflict", "cybercar": car.id,
                              "other": c.other, "kind": c.kind, "end_s": c.end_s,
                              "min_ttc_s": c.min_ttc_s, "t_min_ttc_s": c.t_min_ttc_s,
                              "cybercar_speed_mps": c.cybercar_speed_mps,
                              "other_speed_mps": c.other_speed_mps})
            out[car.id] = safety_metrics(ego, users, car.contact_log, car.depart_time_s,
                                         car.arrival_time_s)
        plot_safety(table, around, self.run_dir, [c.id for c in self.cars])
        return out

    def _announce(self, what: str) -> None:
        if self.phase is not None:
            self.phase(what)

    def _step(self, step: int, trajectories: ColumnWriter, neighbours: ColumnWriter,
              events: JsonlWriter) -> None:
        clock = self.clock
        first_tick = step * clock.ticks_per_step
        t = clock.time_s(first_tick)
        for car in self.cars:
            if car.status is Status.WAITING and car.spec.depart_s <= t + 1e-9:
                self._depart(car, t, events)
            elif car.status is Status.DRIVING:
                car.users = with_truth(self.bridge.neighbours(car.id), self._actor_states)
                self._check_contacts(car, t, events)
                for row in car.neighbour_rows(t):
                    neighbours.append(row)
        for k in range(clock.ticks_per_step):
            tick = first_tick + k
            t_k = clock.time_s(tick)
            for car in self.cars:
                if car.status is Status.DRIVING:
                    trajectories.append(car.tick(tick, t_k))
        t_next = clock.time_s(first_tick + clock.ticks_per_step)
        for car in self.cars:
            if car.status is Status.DRIVING:
                _write_observations(car, events)
                self._watch_degraded(car, t_next, events)
                self._sync(car, t_next, events)
        self._move_actors(t_next, events)
        if self.view is not None:
            self.view.update([CarBelief.of(c.id, c.onboard.telemetry(), c.body.params)
                              for c in self.cars
                              if c.status is Status.DRIVING and c.body is not None])
        self.bridge.step()
        if self.view is not None:
            for car_id in self._to_follow:
                self.view.departed(car_id)
        self._to_follow.clear()
        persons, vehicles = self.bridge.counts()
        self.max_persons = max(self.max_persons, persons)
        self.max_vehicles = max(self.max_vehicles, vehicles)

    def _watch_degraded(self, car: CybercarAgent, t: float, events: JsonlWriter) -> None:
        """An event when a cybercar enters degraded mode (with why) and when it leaves it."""
        now = car.onboard.degraded
        before = self._degraded.get(car.id)
        if now is not None and now != before:
            assert car.body is not None
            state = car.body.state
            where = {"x": state.x_m, "y": state.y_m, "path_m": car.follower.s_m}
            events.write({"t": t, "type": "degraded", "cybercar": car.id, "reason": now,
                          "speed_limit_mps": car.onboard.degraded_limit_mps, **where})
            if now == STALLED:
                self._stalls[car.id] = {"t": t, **where}
        elif now is None and before is not None:
            events.write({"t": t, "type": "recovered", "cybercar": car.id, "reason": before})
        self._degraded[car.id] = now

    def _insert_actors(self) -> None:
        for actor in self.actors:
            state = actor.state(0.0)
            if actor.kind == "person":
                edge = self.network.nearest_edge(state.x_m, state.y_m, "pedestrian")
                self.bridge.add_person(actor.id, edge, state.x_m, state.y_m,
                                       state.heading_rad, actor.width_m)
            else:
                edge = self.network.nearest_edge(state.x_m, state.y_m, "passenger")
                self.bridge.add_scripted_vehicle(actor.id, edge, state.x_m, state.y_m,
                                                 state.heading_rad, actor.length_m,
                                                 actor.width_m)
            self._actor_states[actor.id] = state

    def _time_to_arrival(self, actor: Actor) -> float:
        """Time for the actor's cybercar's front to reach the actor's trigger point [s],
        driving its planned speed profile from its true speed (`time_to_reach`); inf for an
        actor without a time-to-arrival trigger or already started, and while its cybercar
        is not driving or is standing."""
        if actor.trigger_tta_s is None or actor.started_s is not None:
            return math.inf
        car = next(c for c in self.cars if c.id == actor.cybercar)
        body = car.body
        if car.status is not Status.DRIVING or body is None:
            return math.inf
        if actor.arrival_plan is None:
            encoder = car.spec.sensors.encoder
            actor.arrival_plan = speed_plan(
                car.planned.message,
                min(car.spec.guidance.accel_comfort_mps2, body.params.max_accel_mps2),
                encoder.wheel_radius_true_m / encoder.wheel_radius_m)
        return time_to_reach(actor.arrival_plan, car.follower.s_m, body.state.speed_mps,
                             actor.trigger_path_m - body.params.rear_axle_to_front_m)

    def _move_actors(self, t_next: float, events: JsonlWriter) -> None:
        for actor in self.actors:
            was_waiting = actor.started_s is None
            actor.update(t_next, self._time_to_arrival(actor))
            if was_waiting and actor.started_s is not None:
                events.write({"t": t_next, "type": "actor_start", "actor": actor.id,
                              "cybercar": actor.cybercar})
            state = actor.state(t_next)
            if actor.kind == "person":
                self.bridge.move_person(actor.id, state.x_m, state.y_m, state.heading_rad)
            elif actor.id not in self._held:
                self.bridge.move_vehicle(actor.id, state.x_m, state.y_m, state.heading_rad,
                                         state.speed_mps, actor.length_m)
                # scripted vehicles stand still: once SUMO has them on a lane, a stop keeps
                # them there for good (a waiting vehicle is teleported away after 300 s)
                if t_next > 0.0 and state.speed_mps == 0.0 and self.bridge.hold_vehicle(
                        actor.id):
                    self._held.add(actor.id)
            self._actor_states[actor.id] = state

    def _depart(self, car: CybercarAgent, t: float, events: JsonlWriter) -> None:
        car.depart(t)
        body = car.body
        assert body is not None
        start = body.state
        self.bridge.insert(car.id, car.follower.remaining_route(), start.x_m, start.y_m,
                           start.heading_rad, 0.0, body.params, SENSING_RADIUS_M)
        self._to_follow.append(car.id)
        events.write({"t": t, "type": "departure", "cybercar": car.id,
                      "x": start.x_m, "y": start.y_m,
                      "route": list(car.planned.route_edges)})

    def _sync(self, car: CybercarAgent, t_next: float, events: JsonlWriter) -> None:
        body = car.body
        assert body is not None
        state = body.state
        car.follower.update(state.x_m, state.y_m)
        if (car.follower.at_end(state.x_m, state.y_m, ARRIVAL_TOLERANCE_M)
                and state.speed_mps < 0.05):
            car.status = Status.DONE
            car.arrival_time_s = t_next
            self.bridge.remove(car.id)
            events.write({"t": t_next, "type": "arrival", "cybercar": car.id,
                          "x": state.x_m, "y": state.y_m, "distance_m": body.odometer_m})
            return
        self.bridge.place(car.id, state.x_m, state.y_m, state.heading_rad,
                          state.speed_mps, car.follower.lane_id)
        self.bridge.keep_route(car.id, car.follower.remaining_route())

    def _check_contacts(self, car: CybercarAgent, t: float, events: JsonlWriter) -> None:
        body = car.body
        assert body is not None
        for contact in car.contacts.update(body.state, body.params, car.users):
            record = {"t": t, "type": "collision", "cybercar": car.id,
                      "other": contact.other_id, "kind": contact.kind,
                      "cybercar_speed_mps": contact.cybercar_speed_mps,
                      "other_speed_mps": contact.other_speed_mps,
                      "cybercar_closing_mps": contact.cybercar_closing_mps,
                      "x": body.state.x_m, "y": body.state.y_m}
            car.contact_log.append(record)
            events.write(record)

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
                    writer.append((car.id, *map(float, row)))
        finally:
            writer.close()

    def _write_poles(self) -> None:
        """poles.parquet: the layout as the database has it, and the reflectors as they
        stand in the world (after the map faults)."""
        writer = ColumnWriter(self.run_dir / "poles.parquet", pa.schema([
            ("source", pa.dictionary(pa.int32(), pa.string())), ("id", pa.string()),
            ("x", pa.float64()), ("y", pa.float64()), ("diameter", pa.float64())]))
        try:
            for pole in self.layout:
                writer.append(("database", pole.id, pole.x, pole.y, pole.diameter_m))
            world = self.world_poles
            for x, y, r in zip(world.x_m, world.y_m, world.radius_m, strict=True):
                writer.append(("world", None, float(x), float(y), 2.0 * float(r)))
        finally:
            writer.close()

    def _summary(self, sim_time_s: float, wall_s: float, safety: dict[str, dict[str, Any]],
                 reason: str | None = None) -> dict[str, Any]:
        scenario = self.scenario
        table = pq.read_table(self.run_dir / "trajectories.parquet")
        events = read_jsonl(self.run_dir / "events.jsonl")
        cars: dict[str, Any] = {}
        for car in self.cars:
            metrics = cybercar_metrics(table, car.id)
            metrics["completed"] = car.status is Status.DONE
            metrics["depart_time_s"] = car.depart_time_s
            metrics["arrival_time_s"] = car.arrival_time_s
            metrics["path_length_m"] = car.planned.message.length_m
            metrics["collisions"] = car.contacts.total
            metrics["stop_reason"] = stop_reason(car)
            metrics["stall"] = self._stalls.get(car.id)
            metrics["localisation"] = localisation_metrics(
                table, events, car.id, car.spec.localisation.mode)
            metrics["safety"] = safety[car.id]
            cars[car.id] = metrics
        if self.cars:
            plot_localisation(table, self.run_dir, [c.planned for c in self.cars],
                              [c.id for c in self.cars], true_poles_xy(self.cars[0].poles))
        scenario_json = json.dumps(scenario.model_dump(mode="json"), sort_keys=True)
        return {
            "complete": reason is None,
            "reason": reason,
            "scenario": scenario.name,
            "seed": scenario.seed,
            "sim_time_s": sim_time_s,
            "duration_s": scenario.duration_s,
            "wall_time_s": wall_s,
            "real_time_factor": sim_time_s / wall_s if wall_s > 0 else None,
            "cosim_version": __version__,
            "sumo_version": sumo_version(),
            "inputs": {
                "scenario_sha256": _sha256_text(scenario_json),
                "files": {p.name: file_sha256(p) for p in input_files(scenario)},
            },
            "sumo": {"max_persons": self.max_persons, "max_vehicles": self.max_vehicles,
                     "collisions": self.bridge.sumo_collisions},
            "cybercars": cars,
        }


@contextlib.contextmanager
def _stop_requests() -> Iterator[list[str]]:
    """While inside, SIGINT and SIGTERM ask for a stop instead of killing the process.

    The name of the first signal is put in the yielded list, which the loop checks between
    steps; a second signal raises KeyboardInterrupt at once. Outside the main thread
    (where Python cannot handle signals) nothing is installed.
    """
    requested: list[str] = []
    if threading.current_thread() is not threading.main_thread():
        yield requested
        return

    def ask(signum: int, _frame: Any) -> None:
        if requested:
            raise KeyboardInterrupt
        requested.append(signal.Signals(signum).name)

    previous = {s: signal.signal(s, ask) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield requested
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def stop_reason(car: CybercarAgent) -> str | None:
    """Why a cybercar had not completed its path when the run ended (None: it had)."""
    if car.status is Status.DONE:
        return None
    if car.status is Status.WAITING or car.body is None:
        return "not departed"
    if car.onboard.degraded is not None:
        return car.onboard.degraded
    target = car.onboard.telemetry().target
    if (car.body.state.speed_mps < 0.05 and target is not None
            and target.clearance.speed_mps < 0.05):
        return "stopped for an obstacle"
    return "driving"


def true_poles_xy(poles: TruePoles) -> np.ndarray:
    """N x 2 positions of the poles standing in the world."""
    return np.column_stack([poles.x_m, poles.y_m])


def _write_observations(car: CybercarAgent, events: JsonlWriter) -> None:
    for obs in car.observations():
        m = obs.match
        events.write({"t": obs.t_s, "type": "pole", "cybercar": car.id,
                      "verdict": m.verdict.value, "pole": obs.pole_id,
                      "range_m": m.detection.range_m,
                      "bearing_deg": float(np.degrees(m.detection.bearing_rad)),
                      "beams": m.detection.beams,
                      "mahalanobis2": m.mahalanobis2 if np.isfinite(m.mahalanobis2) else None,
                      "nis": obs.nis})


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
