"""SUMO alone: the yardstick of the co-simulation's cost.

The same scenario, with the same background demand (same seed, same trips), but each
cybercar replaced by one of SUMO's own vehicles of the cybercar's class and size, on the
cybercar's route, departing when the cybercar would; SUMO is started with the same options
and stepped by libsumo with nothing else to do. What the co-simulation costs beyond this is
the price of the cybercars: their sensors, their onboard software, their physics and the
exchange with SUMO.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import quoteattr

from cosim.prepare import prepare
from cosim.scenario import Scenario
from cosim.world.demand import generate_demand
from cosim.world.network import CYBERCAR_VCLASS
from cosim.world.sumo_bridge import SumoBridge
from cosim.world.sumo_tools import SumoError

STAND_IN_TYPE = "cybercar_stand_in"
"""SUMO vType of the vehicles standing in for the cybercars."""


@dataclass(frozen=True, slots=True)
class BaselineRun:
    """Counts and wall-clock times of one SUMO-alone run."""

    steps: int
    wall_s: float
    """Wall time of the stepping loop [s]."""
    step_end_wall_s: list[float]
    """Wall time since the loop started at the end of each step [s]."""
    max_persons: int
    max_vehicles: int
    stand_ins_departed: tuple[str, ...]
    """The stand-ins SUMO inserted, in order of departure."""


def write_stand_ins(scenario: Scenario, out: Path) -> Path:
    """A SUMO route file with one vehicle per cybercar: its route, size, speed, departure.

    A looping cybercar's route is repeated enough times to last the run.
    """
    planned = [car.planned for car in prepare(scenario).cybercars]
    lines = ['<routes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" '
             'xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/routes_file.xsd">']
    types: dict[tuple[float, float, float, float, float], str] = {}
    for spec in scenario.cybercars:
        v = spec.vehicle
        key = (v.length_m, v.width_m, min(spec.cruise_speed_mps, v.max_speed_mps),
               spec.guidance.accel_comfort_mps2, spec.guidance.decel_comfort_mps2)
        types.setdefault(key, f"{STAND_IN_TYPE}_{len(types)}")
    for (length, width, speed, accel, decel), type_id in types.items():
        lines.append(f'  <vType id="{type_id}" vClass="{CYBERCAR_VCLASS}" length="{length!r}" '
                     f'width="{width!r}" maxSpeed="{speed!r}" accel="{accel!r}" '
                     f'decel="{decel!r}" minGap="1.0"/>')
    order = sorted(range(len(scenario.cybercars)),
                   key=lambda i: (scenario.cybercars[i].depart_s, i))
    for i in order:
        spec, plan = scenario.cybercars[i], planned[i]
        v = spec.vehicle
        key = (v.length_m, v.width_m, min(spec.cruise_speed_mps, v.max_speed_mps),
               spec.guidance.accel_comfort_mps2, spec.guidance.decel_comfort_mps2)
        repeat = ""
        if plan.loop:
            laps = int(scenario.duration_s * spec.cruise_speed_mps / plan.message.length_m) + 1
            repeat = f' repeat="{laps}"'
        lines.append(f'  <vehicle id={quoteattr(spec.id)} type="{types[key]}" '
                     f'depart="{spec.depart_s!r}" departSpeed="0">')
        lines.append(f'    <route edges="{" ".join(plan.route_edges)}"{repeat}/>')
        lines.append("  </vehicle>")
    lines.append("</routes>")
    out.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return out


def run_sumo_alone(scenario: Scenario, work_dir: Path,
                   progress: Callable[[float, float], None] | None = None) -> BaselineRun:
    """Run the scenario's traffic with SUMO alone, the cybercars replaced by stand-ins.

    Raises:
        InputError: the demand cannot be generated.
        SumoError: SUMO failed.
    """
    work_dir.mkdir(parents=True, exist_ok=True)
    routes = generate_demand(scenario.demand, scenario.network, scenario.duration_s,
                             scenario.seed, work_dir / "demand")
    stand_in_file = write_stand_ins(scenario, work_dir / "stand_ins.rou.xml")
    steps = round(scenario.end_s / scenario.step_length_s)
    bridge = SumoBridge()
    ends: list[float] = []
    max_persons = max_vehicles = 0
    stand_ins = {c.id for c in scenario.cybercars}
    departed: list[str] = []
    bridge.start(scenario.network, [*routes, stand_in_file], step_length_s=scenario.step_length_s,
                 seed=scenario.seed, log_file=work_dir / "sumo.log",
                 extra_args=("--pedestrian.striping.jamtime",
                             repr(scenario.demand.pedestrian_jam_time_s)))
    try:
        start = time.perf_counter()
        for step in range(steps):
            bridge.step()
            departed += [v for v in bridge.departed_ids() if v in stand_ins]
            persons, vehicles = bridge.counts()
            max_persons = max(max_persons, persons)
            max_vehicles = max(max_vehicles, vehicles)
            ends.append(time.perf_counter() - start)
            if progress is not None:
                progress((step + 1) * scenario.step_length_s, scenario.end_s)
    finally:
        bridge.close()
    return BaselineRun(steps, ends[-1] if ends else 0.0, ends, max_persons, max_vehicles,
                       tuple(departed))


__all__ = ["STAND_IN_TYPE", "BaselineRun", "SumoError", "run_sumo_alone", "write_stand_ins"]
