"""What the coupling to SUMO costs by itself, part by part, against SUMO alone.

Runs the scenario's traffic in a plain loop, each mode in a fresh process, the modes in
alternation (as `overhead.py`), with the project's demand, SUMO options, cybercar vType
and planned paths, and nothing of the co-simulation but the bridge:

- ``alone``: SUMO alone, the cybercars replaced by SUMO's own stand-ins
  (`cosim.baseline`), the yardstick of `overhead.py`;
- ``placed``: the cybercars inserted at their departures and moved along their paths at
  their cruise speed by the bridge (`SumoBridge.place`, `keep_route`: moveToXY), without
  subscriptions;
- ``coupled``: the same, with the context subscriptions of the sensing radius, read every
  step (`SumoBridge.neighbours`): the coupling of a co-simulation with cybercars that cost
  nothing onboard and record nothing.

For each mode, over the measured window (first departure to the end): the wall time,
SUMO's step alone, the bridge's reads and writes, and the rest of the loop, in ms per step,
and the ratio to ``alone``. `overhead.py --floor` runs the full co-simulation with the same
moving cybercars (contacts, records and the step loop included): the difference between
its floor and ``coupled`` is the co-simulation's own Python between the steps.

    python benchmarks/coupling.py [--scenario scenarios/rush_hour.yaml] [--duration 600]
        [--repeats 3] [--out FILE.json]
"""

from __future__ import annotations

import argparse
import bisect
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from overhead import (
    DEFAULT_SCENARIO,
    _child,
    _in_window,
    machine,
    run_alone,
    valid,
    variant,
    write_json,
)

MODES = ("placed", "coupled")


def run_coupled(scenario_file: str, overrides: dict[str, Any], subscribe: bool
                ) -> dict[str, Any]:
    """The traffic with the cybercars moved along their paths by the bridge (in a child
    process): wall times per part of the step."""
    from libsumo import constants as tc

    from cosim.prepare import prepare
    from cosim.scenario import load_scenario
    from cosim.simulation import SENSING_RADIUS_M
    from cosim.world.central import PathFollower
    from cosim.world.demand import generate_demand
    from cosim.world.sumo_bridge import SumoBridge

    scenario = load_scenario(scenario_file, overrides)
    prepared = prepare(scenario)
    start_s = min(c.depart_s for c in scenario.cybercars)
    h = scenario.step_length_s
    steps = round(scenario.end_s / h)
    cars = []
    for spec, car in zip(scenario.cybercars, prepared.cybercars, strict=True):
        m = car.planned.message
        cars.append({"id": spec.id, "depart_s": spec.depart_s, "speed": spec.cruise_speed_mps,
                     "params": car.body.vehicle, "follower": PathFollower(car.planned),
                     "s": m.s_m.tolist(), "x": m.x_m.tolist(), "y": m.y_m.tolist(),
                     "heading": m.heading_rad.tolist(), "travelled": 0.0, "state": "waiting"})
    parts = {"sumo_step": 0.0, "bridge_read": 0.0, "bridge_write": 0.0}
    ends: list[tuple[float, float]] = []
    near = samples = 0
    with tempfile.TemporaryDirectory(prefix="cosim-coupling-") as work:
        routes = generate_demand(scenario.demand, scenario.network, scenario.duration_s,
                                 scenario.seed, Path(work) / "demand")
        bridge = SumoBridge()
        bridge.start(scenario.network, routes, step_length_s=h, seed=scenario.seed,
                     log_file=Path(work) / "sumo.log",
                     extra_args=("--pedestrian.striping.jamtime",
                                 repr(scenario.demand.pedestrian_jam_time_s)))
        try:
            t0 = time.perf_counter()
            for step in range(steps):
                t = step * h
                measured = t >= start_s - 1e-9
                for car in cars:
                    if car["state"] == "waiting" and car["depart_s"] <= t + 1e-9:
                        bridge.insert(car["id"], car["follower"].remaining_route(), car["x"][0],
                                      car["y"][0], car["heading"][0], 0.0, car["params"],
                                      SENSING_RADIUS_M)
                        if not subscribe:
                            for domain in (tc.CMD_GET_PERSON_VARIABLE,
                                           tc.CMD_GET_VEHICLE_VARIABLE):
                                bridge.api.vehicle.unsubscribeContext(car["id"], domain, 0.0)
                        car["state"] = "driving"
                    elif car["state"] == "driving":
                        if subscribe:
                            a = time.perf_counter()
                            users = bridge.neighbours(car["id"])
                            if measured:
                                parts["bridge_read"] += time.perf_counter() - a
                            near += len(users.vehicle_ids) + len(users.person_ids)
                            samples += 1
                        x, y, heading, speed = _along(car, h)
                        follower = car["follower"]
                        follower.update(x, y)
                        c = time.perf_counter()
                        if speed == 0.0:
                            bridge.remove(car["id"])
                            car["state"] = "done"
                        else:
                            bridge.place(car["id"], x, y, heading, speed, follower.lane_id)
                            bridge.keep_route(car["id"], follower.remaining_route())
                        d = time.perf_counter()
                        if measured:
                            parts["bridge_write"] += d - c
                a = time.perf_counter()
                bridge.step()
                b = time.perf_counter()
                if measured:
                    parts["sumo_step"] += b - a
                ends.append(((step + 1) * h, b - t0))
        finally:
            bridge.close()
    window_steps = sum(1 for t, _ in ends if t > start_s + 1e-9)
    wall = _in_window(ends, start_s)
    return {"window_s": scenario.duration_s - start_s, "window_wall_s": wall,
            "steps": window_steps,
            "ms_per_step": {k: 1e3 * v / window_steps for k, v in parts.items()}
            | {"rest": 1e3 * (wall - sum(parts.values())) / window_steps},
            "near_objects_mean": near / samples if samples else 0.0}


def _along(car: dict[str, Any], step_s: float) -> tuple[float, float, float, float]:
    """The next pose along the car's path at its cruise speed: (x, y, heading, speed);
    speed 0 at the end of the path."""
    s_list = car["s"]
    car["travelled"] = min(car["travelled"] + car["speed"] * step_s, s_list[-1])
    i = max(min(bisect.bisect_right(s_list, car["travelled"]) - 1, len(s_list) - 2), 0)
    span = s_list[i + 1] - s_list[i]
    f = (car["travelled"] - s_list[i]) / span if span > 0 else 0.0
    x = car["x"][i] + f * (car["x"][i + 1] - car["x"][i])
    y = car["y"][i] + f * (car["y"][i + 1] - car["y"][i])
    speed = 0.0 if car["travelled"] >= s_list[-1] else car["speed"]
    return x, y, car["heading"][i], speed


def measure(scenario_file: Path, overrides: dict[str, Any], repeats: int) -> dict[str, Any]:
    """Alternate the modes `repeats` times; medians and ratios to SUMO alone."""
    runs: dict[str, list[dict[str, Any]]] = {"alone": [], "placed": [], "coupled": []}
    for k in range(repeats):
        runs["alone"].append(_child(run_alone, str(scenario_file), overrides))
        for mode in MODES:
            runs[mode].append(_child(run_coupled, str(scenario_file), overrides,
                                     mode == "coupled"))
        print(f"  [{k + 1}/{repeats}] " + "  ".join(
            f"{mode} {runs[mode][-1]['window_wall_s']:.2f} s" for mode in runs), flush=True)
    alone = statistics.median(r["window_wall_s"] for r in runs["alone"])
    steps = runs["alone"][0]["window_s"] / runs["alone"][0]["step_s"]
    out: dict[str, Any] = {"window_s": runs["alone"][0]["window_s"],
                           "alone_ms_per_step": 1e3 * alone / steps, "modes": {}}
    for mode in MODES:
        wall = statistics.median(r["window_wall_s"] for r in runs[mode])
        parts = runs[mode][0]["ms_per_step"]
        out["modes"][mode] = {
            "ratio": wall / alone,
            "ms_per_step": {k: statistics.median(r["ms_per_step"][k] for r in runs[mode])
                            for k in parts},
            "near_objects_mean": statistics.median(r["near_objects_mean"]
                                                   for r in runs[mode]),
        }
    out["runs"] = runs
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", type=Path, default=DEFAULT_SCENARIO)
    parser.add_argument("--duration", type=float, default=600.0)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--out", type=Path, help="write the result as JSON to this file")
    args = parser.parse_args(argv)
    if args.repeats < 1:
        parser.error("--repeats must be at least 1")
    overrides = variant(args.scenario, cybercars=None, pedestrians=1.0,
                        duration_s=args.duration, seed=args.seed)
    if not valid(args.scenario, overrides):
        return 2
    print(f"{args.scenario.name}: {args.repeats} x (alone, placed, coupled), "
          f"{args.duration:g} s each", flush=True)
    result = measure(args.scenario, overrides, args.repeats)
    print(f"SUMO alone   {result['alone_ms_per_step']:.2f} ms per step")
    for mode, r in result["modes"].items():
        parts = ", ".join(f"{k} {v:.2f}" for k, v in r["ms_per_step"].items())
        print(f"{mode:<12} ratio {r['ratio']:.2f}  ({parts} ms per step)")
    if args.out is not None:
        write_json(args.out, result | {"machine": machine()})
    return 0


if __name__ == "__main__":
    sys.exit(main())
