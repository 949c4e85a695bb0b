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

With ``--radii``, one coupled run instead, whose reading radii take each value given in
turn, for ``--block`` steps at a time: each value is compared with the first, block by block
against the block just before it (the first step of a block, which changes the
subscriptions, left out), so that the machine's drift between runs does not enter.

    python benchmarks/coupling.py [--scenario scenarios/rush_hour.yaml] [--duration 600]
        [--repeats 3] [--out FILE.json]
    python benchmarks/coupling.py --radii 30,30 20.8,30 5,5 none [--block 10]
"""

from __future__ import annotations

import argparse
import bisect
import math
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


class Traffic:
    """The scenario's traffic in SUMO, with its cybercars moved along their paths at their
    cruise speed by the bridge (`SumoBridge.place`, `keep_route`) and nothing else of the
    co-simulation."""

    def __init__(self, scenario_file: str, overrides: dict[str, Any], work: Path) -> None:
        from cosim.prepare import prepare
        from cosim.scenario import load_scenario
        from cosim.world.central import PathFollower
        from cosim.world.demand import generate_demand
        from cosim.world.sumo_bridge import SumoBridge
        from cosim.world.vehicle import sensor_reach_m

        scenario = load_scenario(scenario_file, overrides)
        prepared = prepare(scenario)
        self.start_s = min(c.depart_s for c in scenario.cybercars)
        self.window_s = scenario.duration_s - self.start_s
        self.step_s = h = scenario.step_length_s
        self.steps = round(scenario.end_s / h)
        self.cars: list[dict[str, Any]] = []
        for spec, car in zip(scenario.cybercars, prepared.cybercars, strict=True):
            m = car.planned.message
            self.cars.append({
                "id": spec.id, "depart_s": spec.depart_s, "speed": spec.cruise_speed_mps,
                "params": car.body.vehicle, "follower": PathFollower(car.planned),
                "s": m.s_m.tolist(), "x": m.x_m.tolist(), "y": m.y_m.tolist(),
                "heading": m.heading_rad.tolist(), "travelled": 0.0, "state": "waiting",
                "reach": sensor_reach_m(car.body), "moved": car.body.vehicle.max_speed_mps * h})
        routes = generate_demand(scenario.demand, scenario.network, scenario.duration_s,
                                 scenario.seed, work / "demand")
        self.bridge = SumoBridge()
        self.bridge.start(scenario.network, routes, step_length_s=h, seed=scenario.seed,
                          log_file=work / "sumo.log",
                          extra_args=("--pedestrian.striping.jamtime",
                                      repr(scenario.demand.pedestrian_jam_time_s)))

    def depart(self, car: dict[str, Any]) -> None:
        """Insert a cybercar, read around it within the co-simulation's radii
        (`sensing_radii`)."""
        from cosim.simulation import sensing_radii

        bridge = self.bridge
        radii = sensing_radii(car["reach"], car["moved"], bridge.largest_person_m,
                              bridge.largest_vehicle_m)
        bridge.insert(car["id"], car["follower"].remaining_route(), car["x"][0], car["y"][0],
                      car["heading"][0], 0.0, car["params"], *radii)
        car["state"] = "driving"

    def drive(self, car: dict[str, Any]) -> None:
        """Move a driving cybercar one step along its path (out of SUMO at its end)."""
        x, y, heading, speed = _along(car, self.step_s)
        follower = car["follower"]
        follower.update(x, y)
        if speed == 0.0:
            self.bridge.remove(car["id"])
            car["state"] = "done"
        else:
            self.bridge.place(car["id"], x, y, heading, speed, follower.lane_id)
            self.bridge.keep_route(car["id"], follower.remaining_route())


def run_coupled(scenario_file: str, overrides: dict[str, Any], subscribe: bool
                ) -> dict[str, Any]:
    """The traffic with the cybercars moved along their paths by the bridge (in a child
    process), reading around them if `subscribe`: wall times per part of the step."""
    from libsumo import constants as tc

    parts = {"sumo_step": 0.0, "bridge_read": 0.0, "bridge_write": 0.0}
    ends: list[tuple[float, float]] = []
    near = samples = 0
    with tempfile.TemporaryDirectory(prefix="cosim-coupling-") as work:
        traffic = Traffic(scenario_file, overrides, Path(work))
        bridge, h, start_s = traffic.bridge, traffic.step_s, traffic.start_s
        try:
            t0 = time.perf_counter()
            for step in range(traffic.steps):
                t = step * h
                measured = t >= start_s - 1e-9
                for car in traffic.cars:
                    if car["state"] == "waiting" and car["depart_s"] <= t + 1e-9:
                        traffic.depart(car)
                        if not subscribe:
                            for domain in (tc.CMD_GET_PERSON_VARIABLE,
                                           tc.CMD_GET_VEHICLE_VARIABLE):
                                bridge.api.vehicle.unsubscribeContext(car["id"], domain, 0.0)
                    elif car["state"] == "driving":
                        if subscribe:
                            a = time.perf_counter()
                            users = bridge.neighbours(car["id"])
                            if measured:
                                parts["bridge_read"] += time.perf_counter() - a
                            near += len(users.vehicle_ids) + len(users.person_ids)
                            samples += 1
                        c = time.perf_counter()
                        traffic.drive(car)
                        if measured:
                            parts["bridge_write"] += time.perf_counter() - c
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
    return {"window_s": traffic.window_s, "window_wall_s": wall,
            "steps": window_steps,
            "ms_per_step": {k: 1e3 * v / window_steps for k, v in parts.items()}
            | {"rest": 1e3 * (wall - sum(parts.values())) / window_steps},
            "near_objects_mean": near / samples if samples else 0.0}


def run_radii(scenario_file: str, overrides: dict[str, Any],
              radii: list[tuple[float, float] | None], block: int) -> dict[str, Any]:
    """One coupled run whose reading radii (persons, vehicles) [m] take each value of
    `radii` in turn for `block` steps (None: no subscription): SUMO's step, the read and
    the objects read, per block."""
    from libsumo import constants as tc

    blocks: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory(prefix="cosim-coupling-") as work:
        traffic = Traffic(scenario_file, overrides, Path(work))
        bridge, h = traffic.bridge, traffic.step_s

        def read_within(car_id: str, which: int) -> None:
            if radii[which] is None:
                for domain in (tc.CMD_GET_PERSON_VARIABLE, tc.CMD_GET_VEHICLE_VARIABLE):
                    bridge.api.vehicle.unsubscribeContext(car_id, domain, 0.0)
            else:
                bridge.subscribe(car_id, *radii[which])

        try:
            which = 0
            current: dict[str, Any] = {}
            for step in range(traffic.steps):
                t = step * h
                if step % block == 0:  # the next radii; the first step of a block is not kept
                    if current.get("steps"):
                        blocks.append(current)
                    which = (step // block) % len(radii)
                    current = {"radii": which, "steps": 0, "sumo_s": 0.0, "read_s": 0.0,
                               "objects": 0}
                    for car in traffic.cars:
                        if car["state"] == "driving":
                            read_within(car["id"], which)
                kept = t >= traffic.start_s + 1.0 and step % block != 0
                for car in traffic.cars:
                    if car["state"] == "waiting" and car["depart_s"] <= t + 1e-9:
                        traffic.depart(car)
                        read_within(car["id"], which)
                    elif car["state"] == "driving":
                        if radii[which] is not None:
                            a = time.perf_counter()
                            users = bridge.neighbours(car["id"])
                            if kept:
                                current["read_s"] += time.perf_counter() - a
                                current["objects"] += (len(users.vehicle_ids)
                                                       + len(users.person_ids))
                        traffic.drive(car)
                a = time.perf_counter()
                bridge.step()
                if kept:
                    current["sumo_s"] += time.perf_counter() - a
                    current["steps"] += 1
        finally:
            bridge.close()
    return {"radii": radii, "block": block, "blocks": blocks}


def compare_radii(result: dict[str, Any]) -> list[dict[str, Any]]:
    """Each value of the radii against the first: the ratios of SUMO's step and of the
    read, block by block against the block of the first radii just before it (mean and
    standard error), and the objects read per step."""
    blocks, n = result["blocks"], len(result["radii"])
    out = []
    for k in range(1, n):
        step_ratio, read_ratio, objects, base_objects = [], [], [], []
        for i, b in enumerate(blocks):
            if b["radii"] != k or i < k or blocks[i - k]["radii"] != 0:
                continue
            base = blocks[i - k]
            step_ratio.append(b["sumo_s"] / b["steps"] / (base["sumo_s"] / base["steps"]))
            read_ratio.append((b["read_s"] / b["steps"]) / (base["read_s"] / base["steps"]))
            objects.append(b["objects"] / b["steps"])
            base_objects.append(base["objects"] / base["steps"])
        if len(step_ratio) < 2:
            continue
        out.append({"radii": result["radii"][k], "against": result["radii"][0],
                    "pairs": len(step_ratio),
                    "sumo_step_ratio": _mean_se(step_ratio),
                    "read_ratio": _mean_se(read_ratio),
                    "objects_per_step": statistics.mean(objects),
                    "objects_per_step_against": statistics.mean(base_objects)})
    return out


def _mean_se(values: list[float]) -> list[float]:
    return [statistics.mean(values), statistics.stdev(values) / math.sqrt(len(values))]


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
    parser.add_argument("--radii", nargs="+", type=_radii, metavar="PERSONS,VEHICLES",
                        help="instead: one coupled run, its reading radii [m] taking each "
                             "value in turn (none: no subscription), each compared with "
                             "the first")
    parser.add_argument("--block", type=int, default=10,
                        help="with --radii: steps per block of one value (default 10)")
    args = parser.parse_args(argv)
    if args.repeats < 1:
        parser.error("--repeats must be at least 1")
    if args.radii is not None and (len(args.radii) < 2 or args.radii[0] is None):
        parser.error("--radii needs at least two values, the first of them radii")
    if args.block < 2:
        parser.error("--block must be at least 2")
    overrides = variant(args.scenario, cybercars=None, pedestrians=1.0,
                        duration_s=args.duration, seed=args.seed)
    if not valid(args.scenario, overrides):
        return 2
    if args.radii is not None:
        print(f"{args.scenario.name}: one coupled run of {args.duration:g} s, the radii "
              f"changing every {args.block} steps", flush=True)
        result = _child(run_radii, str(args.scenario), overrides, args.radii, args.block)
        result["comparison"] = compare_radii(result)
        for c in result["comparison"]:
            (m, se), (rm, rse) = c["sumo_step_ratio"], c["read_ratio"]
            print(f"{_label(c['radii'])} against {_label(c['against'])}: SUMO's step "
                  f"x{m:.3f} ± {se:.3f}, reading x{rm:.3f} ± {rse:.3f} "
                  f"({c['objects_per_step']:.1f} objects per step against "
                  f"{c['objects_per_step_against']:.1f}; {c['pairs']} pairs of blocks)")
        if args.out is not None:
            write_json(args.out, result | {"machine": machine()})
        return 0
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


def _radii(text: str) -> tuple[float, float] | None:
    if text == "none":
        return None
    try:
        persons, vehicles = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{text!r}: expected PERSONS,VEHICLES in metres, or none") from None
    if not (persons > 0.0 and vehicles > 0.0):
        raise argparse.ArgumentTypeError(f"{text!r}: radii must be positive")
    return persons, vehicles


def _label(radii: tuple[float, float] | None) -> str:
    return "none" if radii is None else f"persons {radii[0]:g} m, vehicles {radii[1]:g} m"


if __name__ == "__main__":
    sys.exit(main())
