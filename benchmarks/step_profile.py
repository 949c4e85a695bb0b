"""Where a co-simulation step goes: wall time per component, in ms per SUMO step.

Runs one co-simulation of a scenario (rush_hour by default) in this process, with each
component's entry point wrapped in a timer, and reports the time spent in each over the
measured window (from the first cybercar's departure to the end, as `overhead.py`):

- ``sumo_step``: SUMO's own step (`SumoBridge.step`);
- ``bridge_neighbours``, ``bridge_place``: reading the road users around each cybercar,
  writing the cybercars back (place, route, insertion);
- ``contacts``: the true footprint contacts (`CybercarAgent.observe`, bridge read apart);
- ``sensors``: the world's sensor models, scene and scanner included (`CybercarBody.sense`);
- ``onboard.*``: the onboard computer's tasks: perception, localisation, target planning
  (corridor and law), control, and its message intake;
- ``physics``: `CybercarBody.actuate`; ``follower``: the path follower of the metrics;
- ``records``: trajectory and neighbour rows (`ColumnWriter.append`, the rows built);
- ``reaction``: the pedestrians' reaction to the cybercars;
- ``other``: the rest of the step loop (Python between the components).

Timers nest: a component's time excludes the components called inside it, so the rows add
up to the whole step. Each timer costs 0.66 us per call (about 460 calls per step on
rush_hour: 0.3 ms of 28 ms).

    python benchmarks/step_profile.py [--scenario scenarios/rush_hour.yaml] [--duration 600]
        [--set KEY=VALUE ...] [--out benchmarks/step_profile.json]
"""

from __future__ import annotations

import argparse
import functools
import json
import platform
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import yaml

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_SCENARIO = ROOT / "scenarios" / "rush_hour.yaml"


class Timers:
    """Exclusive wall time per component: the time of a call, less that of the timed calls
    inside it."""

    def __init__(self) -> None:
        self.total_s: dict[str, float] = {}
        self.calls: dict[str, int] = {}
        self._stack: list[list[float]] = []  # [start, time of timed children]
        self.on = False

    def wrap(self, owner: Any, name: str, component: str) -> None:
        """Time `owner.name` (a method or function) as `component`."""
        original = getattr(owner, name)

        @functools.wraps(original)
        def timed(*args: Any, **kwargs: Any) -> Any:
            if not self.on:
                return original(*args, **kwargs)
            frame = [time.perf_counter(), 0.0]
            self._stack.append(frame)
            try:
                return original(*args, **kwargs)
            finally:
                spent = time.perf_counter() - frame[0]
                self._stack.pop()
                if self._stack:
                    self._stack[-1][1] += spent
                self.total_s[component] = self.total_s.get(component, 0.0) + spent - frame[1]
                self.calls[component] = self.calls.get(component, 0) + 1

        setattr(owner, name, timed)


def instrument(timers: Timers) -> None:
    """Wrap every component's entry point (see the module's description)."""
    from cosim.agent import CybercarAgent, PathFollower
    from cosim.onboard.cybercar import OnboardComputer
    from cosim.results.writer import ColumnWriter, JsonlWriter
    from cosim.simulation import Simulation
    from cosim.world.sumo_bridge import SumoBridge
    from cosim.world.vehicle import CybercarBody

    timers.wrap(Simulation, "_step", "other")
    timers.wrap(SumoBridge, "step", "sumo_step")
    timers.wrap(SumoBridge, "neighbours", "bridge_neighbours")
    for name in ("place", "keep_route", "insert", "remove"):
        timers.wrap(SumoBridge, name, "bridge_place")
    timers.wrap(CybercarAgent, "observe", "contacts")
    timers.wrap(CybercarAgent, "neighbour_columns", "records")
    timers.wrap(CybercarBody, "sense", "sensors")
    timers.wrap(CybercarBody, "actuate", "physics")
    timers.wrap(OnboardComputer, "receive", "onboard.intake")
    for task in ("perception", "localisation", "target_planning", "control"):
        timers.wrap(OnboardComputer, f"_{task}", f"onboard.{task}")
    timers.wrap(ColumnWriter, "append", "records")
    timers.wrap(ColumnWriter, "extend_columns", "records")
    timers.wrap(JsonlWriter, "write", "records")
    timers.wrap(Simulation, "_react", "reaction")
    timers.wrap(PathFollower, "update", "follower")


class Window:
    """The progress callback of the run: the timers start once the run passes `start_s`
    (the first departure), and the steps after it are counted."""

    def __init__(self, timers: Timers, start_s: float) -> None:
        self.timers = timers
        self.start_s = start_s
        self.steps = 0

    def __call__(self, t_s: float, _end_s: float) -> None:
        if self.timers.on:
            self.steps += 1
        elif t_s >= self.start_s - 1e-9:  # the next step is the first one measured
            self.timers.on = True


def profile(scenario_file: Path, duration_s: float | None,
            overrides: dict[str, Any] | None = None) -> dict[str, Any]:
    """Run the scenario once, timed (see the module's description), with `overrides` of
    its fields (dotted keys, as `cosim run --set`)."""
    from cosim.scenario import load_scenario
    from cosim.simulation import Simulation

    overrides = dict(overrides or {})
    if duration_s is not None:
        overrides["duration_s"] = duration_s
    scenario = load_scenario(scenario_file, overrides)
    start_s = min((c.depart_s for c in scenario.cybercars), default=0.0)
    timers = Timers()
    instrument(timers)
    window = Window(timers, start_s)
    with tempfile.TemporaryDirectory(prefix="cosim-profile-") as work:
        sim = Simulation(scenario, Path(work), source=scenario_file, progress=window)
        summary = sim.run()
    timers.on = False
    steps = max(window.steps, 1)
    per_step = {name: 1000.0 * seconds / steps
                for name, seconds in sorted(timers.total_s.items(), key=lambda kv: -kv[1])}
    return {
        "scenario": str(scenario_file.relative_to(ROOT)) if scenario_file.is_relative_to(ROOT)
        else str(scenario_file),
        "duration_s": scenario.duration_s,
        "overrides": {k: v for k, v in overrides.items() if k != "duration_s"},
        "window_start_s": start_s,
        "steps": steps,
        "cybercars": len(scenario.cybercars),
        "max_persons": summary["sumo"]["max_persons"],
        "max_vehicles": summary["sumo"]["max_vehicles"],
        "ms_per_step": {k: round(v, 3) for k, v in per_step.items()},
        "ms_per_step_total": round(sum(per_step.values()), 3),
        "calls_per_step": {k: round(timers.calls[k] / steps, 1) for k in per_step},
        "machine": {"python": sys.version.split()[0], "platform": platform.platform(),
                    "processor": platform.processor() or platform.machine()},
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", type=Path, default=DEFAULT_SCENARIO)
    parser.add_argument("--duration", type=float, default=600.0,
                        help="the scenario's duration_s [s] (default 600: rush_hour's "
                             "cybercars leave at 300 s)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="override a scenario field (dotted key, YAML value), e.g. "
                             "demand.pedestrian_reaction.enabled=false")
    parser.add_argument("--out", type=Path, help="write the result as JSON to this file")
    args = parser.parse_args(argv)
    overrides: dict[str, Any] = {}
    for item in args.set:
        key, sep, value = item.partition("=")
        if not sep or not key:
            parser.error(f"--set {item!r}: expected KEY=VALUE")
        overrides[key] = yaml.safe_load(value)
    from cosim.errors import InputError

    try:
        result = profile(args.scenario.resolve(), args.duration, overrides)
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    width = max(len(k) for k in result["ms_per_step"])
    print(f"{result['scenario']}: {result['steps']} steps measured, {result['cybercars']} "
          f"cybercars, up to {result['max_persons']} persons and {result['max_vehicles']} "
          "vehicles")
    for name, ms in result["ms_per_step"].items():
        share = 100.0 * ms / result["ms_per_step_total"]
        print(f"  {name:<{width}}  {ms:7.3f} ms/step  {share:5.1f} %  "
              f"({result['calls_per_step'][name]:g} calls/step)")
    print(f"  {'total':<{width}}  {result['ms_per_step_total']:7.3f} ms/step")
    if args.out is not None:
        args.out.write_text(json.dumps(result, indent=2) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
