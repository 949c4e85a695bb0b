"""The lockstep loop: one clock, SUMO, the cybercars and the recorder.

Per SUMO step of length h (a whole number n of base ticks), at SUMO time t:

1. read SUMO at t: the road users around each cybercar (context subscriptions), from which
   true footprint contacts are computed; cybercars due to depart are inserted;
2. run the n base ticks of every cybercar from t to t + h: sensors measure the truth,
   the onboard computer runs its due tasks and answers with an actuator command, physics
   integrates the tick; each tick is recorded;
3. write every cybercar's pose and speed at t + h into SUMO and keep its SUMO route equal to
   its remaining path; remove the cybercars whose path is done; the pedestrians near them
   react to their true bodies at t + h (`cosim.world.pedestrian_reaction`); move the
   scripted actors;
4. SUMO steps to t + h.

SUMO's traffic therefore reacts to a cybercar with one step of delay, as it does to any of
its own vehicles, and at every step boundary SUMO and the co-simulation agree on where every
cybercar stands. What watches the run from outside (the degraded-mode events, the live view,
the progress bar) is a `StepObserver`. Once the records are written, the metrics are
derived from them alone (`cosim.analysis`).
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, Protocol

import pyarrow as pa

from cosim import __version__
from cosim.agent import CybercarAgent, Status
from cosim.analysis import RunFacts, analyse
from cosim.compile import reaction_params
from cosim.errors import InputError, RunError
from cosim.events import Actor
from cosim.events.arrival import speed_plan, time_to_reach
from cosim.fingerprint import input_files
from cosim.footprints import Footprints
from cosim.interrupts import Interrupted, Stops, handling_stops
from cosim.locks import DirectoryLock
from cosim.prepare import PreparedRun, prepare
from cosim.results.plots import plot_run
from cosim.results.records import (
    CONFLICTS_FILE,
    EVENTS_FILE,
    NEIGHBOUR_SCHEMA,
    TRAJECTORY_SCHEMA,
    ActorStart,
    Degraded,
    EventLog,
    Recovered,
    write_conflicts,
)
from cosim.results.summary import SumoCounts
from cosim.results.writer import ColumnWriter, close_all, finish, private_tmp, write_json
from cosim.scenario import Scenario, input_fingerprint
from cosim.world.actors import with_truth
from cosim.world.contact_sites import SumoSites
from cosim.world.demand import generate_demand
from cosim.world.live_view import CarBelief, GuiOptions, LiveView, stamp_legend
from cosim.world.pedestrian_reaction import PedestrianReaction
from cosim.world.road_users import RoadUsers
from cosim.world.scripted import ScriptedActors
from cosim.world.sumo_bridge import GuiLaunch, SumoBridge, sumo_version
from cosim.world.sumo_tools import CYBERCAR_TYPE, SumoError
from cosim.world.vehicle import sensor_reach_m

GENERATING_DEMAND, STARTING_SUMO, RUNNING = "generating demand", "starting SUMO", "running"
MEASURING, PLOTTING, WRITING = "measuring safety", "drawing the plots", "writing the summary"
"""The phases of a run, as summary.json's ``phase`` names the one a run stopped in."""

RUN_OUTPUTS = ("summary.json", "scenario.json", "trajectories.parquet", "neighbours.parquet",
               "paths.parquet", "poles.parquet", EVENTS_FILE, CONFLICTS_FILE,
               "sumo.log", "map.png", "localisation.png", "safety.png", "report.html")
"""What a run (and `cosim report`) writes in its directory, besides ``demand/*.rou.xml``."""


def check_inputs_outside(scenario: Scenario, source: Path | None, run_dir: Path) -> None:
    """No input of the run lies where the run writes: in its directory under an output's
    name, or in its ``demand/`` directory (a pole layout called scenario.json, a route file
    in demand/ would be overwritten, and the summary record the digest of the overwrite).

    Raises:
        InputError: naming the input and ``--out``.
    """
    directory = run_dir.resolve()
    written = {directory / name for name in RUN_OUTPUTS}
    inputs = [*input_files(scenario), *([source] if source is not None else [])]
    for path in inputs:
        resolved = path.resolve()
        if resolved in written or resolved.parent == directory / "demand":
            raise InputError(f"{path} is an input of the run and lies where the run writes "
                             f"its outputs ({run_dir}): choose another directory",
                             field="--out")


def clear_outputs(run_dir: Path) -> None:
    """Remove what an earlier run left in `run_dir` (its outputs, the temporary files of
    one that was killed, and anything planted at their names, symlinks included, which
    are removed and never followed), so that no stale file sits beside the new run's.
    Files of other names are left alone."""
    for name in RUN_OUTPUTS:
        path = run_dir / name
        if path.is_symlink() or path.is_file():
            path.unlink()
        for tmp in run_dir.glob(f".{name}.*.tmp"):
            tmp.unlink()
    demand = run_dir / "demand"
    if demand.is_symlink():
        demand.unlink()
    elif demand.is_dir():
        for path in [*demand.glob("*.rou.xml"), *demand.glob(".*.tmp")]:
            path.unlink()


TTC_RADIUS_M = 30.0
"""The vehicles within this distance of a cybercar are always read and recorded, whatever
its sensors' reach [m]: the safety metrics need them. On rush_hour (10 cybercars, 1,200 s)
every TTC below 1.5 s with a vehicle starts within 19 m, and a car closing at 50 km/h
against a cybercar at 5 m/s covers 28 m in those 1.5 s."""


def sensing_radii(reach_m: float, moved_m: float, largest_person_m: float,
                  largest_vehicle_m: float) -> tuple[float, float]:
    """How far around a cybercar SUMO's persons and vehicles are read at each step [m].

    What the sensors can see decides: a road user is read if any part of it can come
    within `reach_m` of the cybercar's SUMO position before the next read, the cybercar
    having moved up to `moved_m` by then (the road users stand where they were read until
    the next read). A person's SUMO position is its centre, `largest_person_m` its largest
    radius; a vehicle's position is its front bumper, and its body reaches up to
    `largest_vehicle_m` from there. Vehicles are read within `TTC_RADIUS_M` at least.

    Returns:
        (persons' radius, vehicles' radius) [m].
    """
    sensed = reach_m + moved_m
    return sensed + largest_person_m, max(TTC_RADIUS_M, sensed + largest_vehicle_m)

WALL_CLOCK_FIELDS = ("wall_time_s", "real_time_factor")
"""Fields of summary.json that depend on the machine, not on the scenario and seed."""

__all__ = ["TRAJECTORY_SCHEMA", "TTC_RADIUS_M", "WALL_CLOCK_FIELDS", "Simulation",
           "StepObserver", "run_scenario", "sensing_radii"]


ProgressCallback = Callable[[float, float], None]
"""Called with (simulated time, time the run stops at) [s] as the run advances."""
PhaseCallback = Callable[[str], None]
"""Called with a short description of what the run is doing, when that changes."""


class StepObserver(Protocol):
    """Watches the run from outside, step by step (it changes nothing in it)."""

    def after_ticks(self, t_s: float, cars: Sequence[CybercarAgent]) -> None:
        """The cybercars that drive this step have run its ticks, up to `t_s` [s]."""

    def after_sumo_step(self, t_s: float, cars: Sequence[CybercarAgent]) -> None:
        """SUMO has stepped to `t_s` [s]."""


class DegradedWatch:
    """An event when a cybercar enters degraded mode (with why and where), and when it
    leaves it."""

    def __init__(self, log: EventLog) -> None:
        self.log = log
        self._mode: dict[str, str | None] = {}

    def after_ticks(self, t_s: float, cars: Sequence[CybercarAgent]) -> None:
        for car in cars:
            now, before = car.onboard.degraded, self._mode.get(car.id)
            if now is not None and now != before:
                assert car.body is not None
                state = car.body.state
                self.log.write(Degraded(t_s, car.id, now, car.onboard.degraded_limit_mps,
                                        state.x_m, state.y_m, car.follower.s_m))
            elif now is None and before is not None:
                self.log.write(Recovered(t_s, car.id, before))
            self._mode[car.id] = now

    def after_sumo_step(self, t_s: float, cars: Sequence[CybercarAgent]) -> None:
        return None


class LiveViewWatch:
    """The live view in sumo-gui: what each cybercar believes, drawn before SUMO steps; the
    view follows a cybercar once SUMO has it; a screenshot before the last step."""

    def __init__(self, view: LiveView, gui: GuiOptions, last_step_s: float,
                 order: Sequence[str]) -> None:
        self.view = view
        self.gui = gui
        self.last_step_s = last_step_s
        self.order = {car: k for k, car in enumerate(order)}
        """Each cybercar's place in the scenario, which gives it its colour."""
        self.shot_taken = False
        """Whether the screenshot was asked of sumo-gui in this run."""
        self._known: set[str] = set()

    def after_ticks(self, t_s: float, cars: Sequence[CybercarAgent]) -> None:
        self.view.update([CarBelief.of(c.id, c.onboard.telemetry(), c.body.params)
                          for c in cars if c.status is Status.DRIVING and c.body is not None])

    def after_sumo_step(self, t_s: float, cars: Sequence[CybercarAgent]) -> None:
        self.view.paint_road_users()
        for car in cars:
            if car.id not in self._known:
                self._known.add(car.id)
                path = car.planned.message
                self.view.departed(car.id, self.order[car.id], (path.x_m, path.y_m))
        if self.gui.screenshot is not None and abs(t_s - self.last_step_s) < 1e-9:
            self.view.screenshot(self.gui.screenshot, self.gui.window)
            self.shot_taken = True


class ProgressWatch:
    """Tells `progress` how far the run has come, after every step."""

    def __init__(self, progress: ProgressCallback, end_s: float) -> None:
        self.progress = progress
        self.end_s = end_s

    def after_ticks(self, t_s: float, cars: Sequence[CybercarAgent]) -> None:
        return None

    def after_sumo_step(self, t_s: float, cars: Sequence[CybercarAgent]) -> None:
        self.progress(t_s, self.end_s)


class Simulation:
    """A run of one scenario into one run directory."""

    def __init__(self, scenario: Scenario, run_dir: Path, *, source: Path | None = None,
                 progress: ProgressCallback | None = None,
                 phase: PhaseCallback | None = None, gui: GuiOptions | None = None,
                 prepared: PreparedRun | None = None, sumo_args: Sequence[str] = ()
                 ) -> None:
        """Prepare the run (`cosim.prepare`, unless `prepared` is given for `scenario`).

        `sumo_args` are more options for SUMO, for what observes the traffic without
        changing it: an output device such as SUMO's surrogate safety measures
        (``--device.ssm.explicit cc0,cc1 --device.ssm.file ssm.xml``,
        `benchmarks/ssm_comparison.py`). An option that changes the traffic changes the
        run without the summary saying so.

        Raises:
            InputError: what `prepare` finds wrong with the scenario.
        """
        self.prepared = prepared if prepared is not None else prepare(scenario, source)
        run = self.prepared
        self.scenario = scenario
        self.run_dir = run_dir
        self.source = source
        self.progress = progress
        self.phase = phase
        self.clock = run.clock
        self.cars = [CybercarAgent(spec, car, self.clock, scenario.seed, run.world_poles,
                                   run.database)
                     for spec, car in zip(scenario.cybercars, run.cybercars, strict=True)]
        self.actors = ScriptedActors(run.actors)
        self.gui = gui
        self.sumo_args = tuple(sumo_args)
        self.bridge = SumoBridge(GuiLaunch(gui.delay_ms, gui.window) if gui is not None
                                 else None)
        self.sites = SumoSites(self.bridge, run.network)
        self.observers: list[StepObserver] = []
        self.max_persons = 0
        self.max_vehicles = 0
        reaction = reaction_params(scenario.demand.pedestrian_reaction)
        self.reaction = (PedestrianReaction(reaction, scenario.step_length_s)
                         if reaction is not None else None)
        self._around: dict[str, RoadUsers] = {}
        self._radii: dict[str, tuple[float, float]] = {}
        """The radii each driving cybercar's surroundings are read within (persons,
        vehicles) [m]."""
        self._sizes = (0.0, 0.0)
        """The bridge's largest person and vehicle when the radii were last set."""
        self._stops = Stops()
        self._closed: str | None = None  # what ended a live view's run early

    # ------------------------------------------------------------------ run

    def run(self) -> dict[str, Any]:
        """Run to the end (`Scenario.end_s`: `stop_at_s`, else `duration_s`); returns the
        summary (also written to summary.json).

        Ctrl-C (SIGINT) or SIGTERM stops the run whatever it is doing (`cosim.interrupts`):
        while it steps, at the end of the step; while it generates the demand or starts
        SUMO, there and then (randomTrips ended, scratch directories removed); while it
        draws the plots, there and then. What was recorded is written out and measured,
        and summary.json says ``"complete": false`` with the `phase` and the reason. A
        second signal stops at once, without a summary.

        Raises:
            InputError: the demand cannot be generated on this network, or another
                process is writing the run directory (`cosim.locks.DirectoryLock`).
            RunError: SUMO failed during the run.
            Interrupted: a signal came before the run directory was taken (nothing was
                written).
        """
        check_inputs_outside(self.scenario, self.source, self.run_dir)
        with handling_stops() as stops:
            self._stops = stops
            with stops.deferred(), DirectoryLock(self.run_dir):
                return self._run()

    def _run(self) -> dict[str, Any]:
        clear_outputs(self.run_dir)
        scenario = self.scenario
        stops = self._stops
        wall_start = time.perf_counter()
        self._write_paths()
        self._write_poles()
        write_json(self.run_dir / "scenario.json", self.scenario.model_dump(mode="json"))
        self.trajectories = ColumnWriter(self.run_dir / "trajectories.parquet",
                                         TRAJECTORY_SCHEMA)
        self.neighbours = ColumnWriter(self.run_dir / "neighbours.parquet", NEIGHBOUR_SCHEMA)
        self.log = EventLog(self.run_dir / "events.jsonl")
        steps = round(scenario.end_s / scenario.step_length_s)
        fd, sumo_log = private_tmp(self.run_dir / "sumo.log")  # SUMO writes it there
        os.close(fd)
        done = 0
        try:
            self._announce(GENERATING_DEMAND)
            with stops.interruptible():
                routes = generate_demand(scenario.demand, scenario.network,
                                         scenario.duration_s, scenario.seed,
                                         self.run_dir / "demand", self.source)
            self._announce(STARTING_SUMO)
            with stops.interruptible():
                self._start(routes, steps, sumo_log)
            self._announce(RUNNING)
            for step in range(steps):
                if stops.signal is not None:
                    break
                try:
                    self._step(step)
                except Exception as exc:
                    if not self.bridge.connection_lost(exc):
                        raise
                    self._closed = "closing the sumo-gui window"
                    break
                done = step + 1
        except SumoError as exc:
            when = f" at t = {done * scenario.step_length_s:g} s" if done else ""
            raise RunError(f"SUMO failed{when}: {exc}") from None
        except Interrupted:
            pass  # recorded in stops: what was done is measured below
        finally:
            self.bridge.close()
            if sumo_log.exists() and sumo_log.stat().st_size:
                finish(sumo_log, self.run_dir / "sumo.log")
            else:
                sumo_log.unlink(missing_ok=True)
            close_all(self.trajectories, self.neighbours, self.log)
            self._stamp_screenshot()
        sim_time = done * scenario.step_length_s
        wall = time.perf_counter() - wall_start
        self._announce(MEASURING)
        analysis = analyse(self.run_dir, self._facts(sim_time, wall))
        write_conflicts(self.run_dir, analysis.conflicts)
        if self._stop_reason(sim_time) is None:
            self._announce(PLOTTING)
            with contextlib.suppress(Interrupted), stops.interruptible():
                plot_run(self.run_dir)
        self._announce(WRITING)
        stop = self._stop_reason(sim_time)  # a signal may have come while measuring
        summary = dataclasses.replace(
            analysis.summary, complete=stop is None, reason=None if stop is None else stop[0],
            phase=None if stop is None else stop[1]).to_json()
        write_json(self.run_dir / "summary.json", summary)
        return summary

    def _stop_reason(self, sim_time_s: float) -> tuple[str, str | None] | None:
        """Why the run stops short of its end, and in which phase: None if it does not."""
        if self._closed is not None:
            return f"interrupted by {self._closed} at t = {sim_time_s:g} s", RUNNING
        stops = self._stops
        if stops.signal is None:
            return None
        phase = stops.signal_phase or stops.phase or "preparing the run"
        if phase == RUNNING:
            where = f"at t = {sim_time_s:g} s"
        elif phase in (MEASURING, PLOTTING, WRITING):
            where = f"while {phase}, after the last step (t = {sim_time_s:g} s)"
        else:
            where = f"while {phase}, before the first step"
        return f"interrupted by {stops.signal} {where}", phase

    def _stamp_screenshot(self) -> None:
        """The live view's legend on the screenshot this run took (a PNG: sumo-gui writes
        other formats too, which are left as they are)."""
        shot = self.gui.screenshot if self.gui is not None else None
        taken = any(isinstance(o, LiveViewWatch) and o.shot_taken for o in self.observers)
        if shot is None or not taken or shot.suffix.lower() != ".png":
            return
        with contextlib.suppress(OSError):  # not there (sumo-gui gone), or not a picture
            stamp_legend(shot, [c.id for c in self.scenario.cybercars])

    def _start(self, routes: list[Path], steps: int, sumo_log: Path) -> None:
        """SUMO started with the demand, the scripted actors in it, the observers on."""
        scenario = self.scenario
        self.bridge.start(scenario.network, routes, step_length_s=scenario.step_length_s,
                          seed=scenario.seed, log_file=sumo_log,
                          extra_args=("--pedestrian.striping.jamtime",
                                      repr(scenario.demand.pedestrian_jam_time_s),
                                      *self.sumo_args))
        self.actors.insert(self.bridge, self.prepared.network)
        self.observers = [DegradedWatch(self.log)]
        if self.gui is not None:
            view = LiveView(self.bridge.api, self.gui.follow, skip_type=CYBERCAR_TYPE)
            view.draw_poles(list(self.prepared.layout), self.prepared.world_poles)
            self.observers.append(LiveViewWatch(view, self.gui,
                                                self.clock.step_time_s(steps - 1),
                                                [c.id for c in scenario.cybercars]))
        if self.progress is not None:
            self.observers.append(ProgressWatch(self.progress, scenario.end_s))

    def _announce(self, what: str) -> None:
        self._stops.phase = what
        if self.phase is not None:
            self.phase(what)

    def _step(self, step: int) -> None:
        """One SUMO step: read SUMO, tick the cybercars, write them back, step SUMO."""
        t, t_next = self.clock.step_time_s(step), self.clock.step_time_s(step + 1)
        driving = [car for car in self.cars if self._observe(car, t)]
        self._tick(step, driving)
        for car in driving:  # the events of the step's ticks before those at its end
            for event in car.pole_events():
                self.log.write(event)
        for observer in self.observers:
            observer.after_ticks(t_next, driving)
        for car in driving:
            self._end_of_step(car, t_next)
        self._react(driving)
        for actor in self.actors.move(t_next, self.bridge, self._time_to_arrival):
            self.log.write(ActorStart(t_next, actor.id, actor.cybercar))
        self.bridge.step()
        self._widen_radii()
        self._count()
        for observer in self.observers:
            observer.after_sumo_step(t_next, [c for c in self.cars if c.body is not None])

    def _observe(self, car: CybercarAgent, t: float) -> bool:
        """Depart the cybercar if it is due, or give it what is around it in SUMO now;
        whether it drives this step."""
        if car.status is Status.WAITING and car.spec.depart_s <= t + 1e-9:
            departure = car.depart(t)
            body = car.body
            assert body is not None
            start = body.state
            radii = self._radii[car.id] = self._sensing_radii(car)
            self.bridge.insert(car.id, car.follower.remaining_route(), start.x_m, start.y_m,
                               start.heading_rad, 0.0, body.params, *radii)
            self.log.write(departure)
            return True
        if car.status is not Status.DRIVING:
            return False
        users = with_truth(self.bridge.neighbours(car.id), self.actors.states)
        self._around[car.id] = users
        for contact in car.observe(t, users, self.sites):
            self.log.write(contact)
        self.neighbours.extend_columns(car.neighbour_columns(t))
        return True

    def _sensing_radii(self, car: CybercarAgent) -> tuple[float, float]:
        bridge = self.bridge
        moved = car.prepared.body.vehicle.max_speed_mps * self.scenario.step_length_s
        return sensing_radii(sensor_reach_m(car.prepared.body), moved, bridge.largest_person_m,
                             bridge.largest_vehicle_m)

    def _widen_radii(self) -> None:
        """Read farther around the cybercars when SUMO has inserted a road user larger than
        any before it (a bus, a tram)."""
        sizes = (self.bridge.largest_person_m, self.bridge.largest_vehicle_m)
        if sizes == self._sizes:
            return
        self._sizes = sizes
        for car in self.cars:
            old = self._radii.get(car.id)
            if old is None or car.status is not Status.DRIVING:
                continue
            new = self._sensing_radii(car)
            if new != old:
                self._radii[car.id] = new
                self.bridge.subscribe(car.id, *new)

    def _tick(self, step: int, cars: Sequence[CybercarAgent]) -> None:
        """The base ticks of one step, every cybercar in turn within each tick."""
        clock = self.clock
        first = step * clock.ticks_per_step
        for tick in range(first, first + clock.ticks_per_step):
            t_k = clock.time_s(tick)
            for car in cars:
                self.trajectories.append(car.tick(tick, t_k))

    def _end_of_step(self, car: CybercarAgent, t_next: float) -> None:
        """Its arrival (it leaves SUMO) or its place in SUMO."""
        arrival = car.end_of_step(t_next)
        if arrival is not None:
            self.bridge.remove(car.id)
            self.log.write(arrival)
            return
        body = car.body
        assert body is not None
        state = body.state
        self.bridge.place(car.id, state.x_m, state.y_m, state.heading_rad,
                          state.speed_mps, car.follower.lane_id)
        self.bridge.keep_route(car.id, car.follower.remaining_route())

    def _react(self, cars: Sequence[CybercarAgent]) -> None:
        """The pedestrians around the cybercars still driving react to where their true
        bodies stand for the coming step (`cosim.world.pedestrian_reaction`)."""
        if self.reaction is None:
            return
        bodies = [car.body for car in cars
                  if car.status is Status.DRIVING and car.body is not None]
        footprints = Footprints.concatenate([
            b.params.outline.footprints(b.state.x_m, b.state.y_m, b.state.heading_rad,
                                        b.state.speed_mps) for b in bodies])
        self.reaction.apply(self.bridge, footprints,
                            [self._around[car.id] for car in cars if car.id in self._around])
        self._around.clear()

    def _reaction_counts(self) -> tuple[int, int, int]:
        """(persons that reacted to a cybercar, steps in which one was moved aside, persons
        that went another way)."""
        if self.reaction is None:
            return 0, 0, 0
        r = self.reaction
        return len(r.reacted), r.steps_aside, len(r.gave_up)

    def _time_to_arrival(self, actor: Actor) -> float:
        """Time for the actor's cybercar's front to reach the actor's trigger point [s],
        driving its planned speed profile from its true speed (`time_to_reach`); inf while
        its cybercar is not driving."""
        car = next(c for c in self.cars if c.id == actor.cybercar)
        body = car.body
        if car.status is not Status.DRIVING or body is None:
            return float("inf")
        if actor.arrival_plan is None:
            encoder = car.spec.sensors.encoder
            actor.arrival_plan = speed_plan(
                car.planned.message,
                min(car.spec.guidance.accel_comfort_mps2, body.params.max_accel_mps2),
                encoder.wheel_radius_true_m / encoder.wheel_radius_m)
        return time_to_reach(actor.arrival_plan, car.follower.s_m, body.state.speed_mps,
                             actor.trigger_path_m - body.params.rear_axle_to_front_m)

    def _count(self) -> None:
        persons, vehicles = self.bridge.counts()
        self.max_persons = max(self.max_persons, persons)
        self.max_vehicles = max(self.max_vehicles, vehicles)

    # ------------------------------------------------------------------ outputs

    def _facts(self, sim_time_s: float, wall_s: float) -> RunFacts:
        """What the run knows that its records do not hold."""
        scenario = self.scenario
        stop = self._stop_reason(sim_time_s)
        return RunFacts(
            complete=stop is None, reason=None if stop is None else stop[0],
            phase=None if stop is None else stop[1], scenario=scenario.name,
            seed=scenario.seed, sim_time_s=sim_time_s, duration_s=scenario.duration_s,
            wall_time_s=wall_s, real_time_factor=sim_time_s / wall_s if wall_s > 0 else None,
            cosim_version=__version__, sumo_version=sumo_version(),
            inputs=input_fingerprint(scenario),
            sumo=SumoCounts(self.max_persons, self.max_vehicles, self.bridge.sumo_collisions,
                            *self._reaction_counts()))

    def _write_paths(self) -> None:
        writer = ColumnWriter(self.run_dir / "paths.parquet", pa.schema([
            ("cybercar", pa.dictionary(pa.int32(), pa.string())), ("s", pa.float64()),
            ("x", pa.float64()), ("y", pa.float64()), ("heading", pa.float64()),
            ("curvature", pa.float64()), ("speed", pa.float64()),
            ("speed_limit", pa.float64())]))
        net = self.prepared.network.net
        try:
            for car in self.cars:
                planned = car.planned
                m = planned.message
                limits = [float(net.getLane(lane).getSpeed()) for lane in planned.lane_ids]
                for row, lane in zip(zip(m.s_m, m.x_m, m.y_m, m.heading_rad, m.curvature_1pm,
                                         m.speed_mps, strict=True),
                                     planned.lane_index.tolist(), strict=True):
                    writer.append((car.id, *map(float, row), limits[lane]))
        finally:
            writer.close()

    def _write_poles(self) -> None:
        """poles.parquet: the layout as the database has it, and the reflectors as they
        stand in the world (after the map faults)."""
        writer = ColumnWriter(self.run_dir / "poles.parquet", pa.schema([
            ("source", pa.dictionary(pa.int32(), pa.string())), ("id", pa.string()),
            ("x", pa.float64()), ("y", pa.float64()), ("diameter", pa.float64())]))
        try:
            for pole in self.prepared.layout:
                writer.append(("database", pole.id, pole.x, pole.y, pole.diameter_m))
            world = self.prepared.world_poles
            for x, y, r in zip(world.x_m, world.y_m, world.radius_m, strict=True):
                writer.append(("world", None, float(x), float(y), 2.0 * float(r)))
        finally:
            writer.close()


def run_scenario(scenario: Scenario, run_dir: Path, *, source: Path | None = None,
                 progress: ProgressCallback | None = None) -> dict[str, Any]:
    """Run a scenario into `run_dir` and return its summary.

    Raises:
        InputError: bad input found while preparing the run (routes, demand).
        RunError: the run failed.
    """
    return Simulation(scenario, run_dir, source=source, progress=progress).run()
