"""What the co-simulation costs beyond SUMO alone, measured side by side in one run.

Runs a scenario several times in alternation, each run in a fresh process (libsumo allows
one SUMO per process): SUMO alone, the cybercars replaced by SUMO's own vehicles on the
same routes with the same demand (`cosim.baseline`), then the full co-simulation. The
clock runs over the *measured window*: from the first cybercar's departure (the traffic has
built up by then) to the end; demand generation, SUMO's start-up and the writing of the
results are outside it (and reported apart). Prints the median wall times of the window,
their ratio, the real-time factors, and the cost of one cybercar: simulated cybercar-seconds
per wall-second of co-simulation beyond SUMO alone.

    python benchmarks/overhead.py [--scenario scenarios/rush_hour.yaml] [--duration 600]
        [--cybercars 10] [--pedestrians 1.0] [--repeats 3] [--floor] [--out FILE.json]

With --floor, a third run per repeat moves the cybercars along their paths with nothing
onboard (no sensors, software or physics), to measure the price of the coupling alone.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import platform
import statistics
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import yaml

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_SCENARIO = ROOT / "scenarios" / "rush_hour.yaml"


def variant(scenario_file: Path, *, cybercars: int | None, pedestrians: float,
            duration_s: float | None, seed: int) -> dict[str, Any]:
    """Overrides for `load_scenario` that make a variant of the scenario.

    More cybercars than the file has: the file's cybercars again, under new ids, 20 s
    later per round.
    """
    data = yaml.safe_load(scenario_file.read_text(encoding="utf-8"))
    cars = list(data.get("cybercars", []))
    overrides: dict[str, Any] = {"seed": seed}
    if cybercars is not None and cars:
        made = []
        for k in range(cybercars):
            car = dict(cars[k % len(cars)])
            rounds = k // len(cars)
            if rounds:
                car["id"] = f"{car['id']}_{rounds}"
                car["depart_s"] = float(car.get("depart_s", 0.0)) + 20.0 * rounds
            made.append(car)
        overrides["cybercars"] = made
    demand = data.get("demand", {})
    overrides["demand.pedestrians_per_hour"] = (float(demand.get("pedestrians_per_hour", 0.0))
                                                * pedestrians)
    if duration_s is not None:
        overrides["duration_s"] = duration_s
    return overrides


def window_start(scenario: Any) -> float:
    """Start of the measured window: the first departure of a cybercar [s]."""
    return min((c.depart_s for c in scenario.cybercars), default=0.0)


def _in_window(ends: list[tuple[float, float]], start_s: float) -> float:
    """Wall time between the end of the step at start_s and the end of the last one."""
    before = [w for t, w in ends if t <= start_s + 1e-9]
    return ends[-1][1] - (before[-1] if before else 0.0)


def run_cosim(scenario_file: str, overrides: dict[str, Any]) -> dict[str, Any]:
    """One full co-simulation (in a child process): wall times, loads, cybercar-seconds."""
    import pyarrow.compute as pc
    import pyarrow.parquet as pq

    from cosim.scenario import load_scenario
    from cosim.simulation import Simulation

    scenario = load_scenario(scenario_file, overrides)
    start_s = window_start(scenario)
    ends: list[tuple[float, float]] = []
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="cosim-overhead-") as work:
        sim = Simulation(scenario, Path(work), source=Path(scenario_file),
                         progress=lambda t, _d: ends.append((t, time.perf_counter())))
        summary = sim.run()
        total = time.perf_counter() - t0
        trajectories = pq.read_table(Path(work) / "trajectories.parquet", columns=["t"])
        rows = int(pc.sum(pc.greater(trajectories["t"], start_s)).as_py() or 0)
        around = pq.read_table(Path(work) / "neighbours.parquet", columns=["t"])
    samples = trajectories.num_rows / 3  # road users are recorded at 10 Hz, poses at 30 Hz
    stepping = [(t, w - t0) for t, w in ends]
    return {
        "window_s": scenario.duration_s - start_s,
        "window_wall_s": _in_window(stepping, start_s),
        "stepping_wall_s": stepping[-1][1] - stepping[0][1] if stepping else 0.0,
        "total_wall_s": total,
        "cybercar_seconds": rows / 30.0,
        "near_objects_mean": (around.num_rows / samples) if samples else 0.0,
        "max_persons": summary["sumo"]["max_persons"],
        "max_vehicles": summary["sumo"]["max_vehicles"],
        "completed": sum(bool(c["completed"]) for c in summary["cybercars"].values()),
    }


def run_floor(scenario_file: str, overrides: dict[str, Any]) -> dict[str, Any]:
    """The co-simulation with cybercars that cost nothing onboard (in a child process).

    Each cybercar is moved along its planned path at its cruise speed, with no sensor,
    no onboard software and no physics; SUMO, the bridge, the contact checks and the
    records run as usual. What this costs beyond SUMO alone is the price of the coupling
    itself: the floor under any onboard software.
    """
    import bisect

    from cosim.agent import CybercarAgent
    from cosim.world.physics import VehicleState

    def along_path(self: Any, tick: int, t_s: float) -> tuple[Any, ...]:
        m = self.planned.message
        if not hasattr(self, "_floor"):
            self._floor = (m.s_m.tolist(), m.x_m.tolist(), m.y_m.tolist(),
                           m.heading_rad.tolist(), [0.0])
        s_list, xs, ys, hs, travelled = self._floor
        travelled[0] = min(travelled[0] + self.spec.cruise_speed_mps / 30.0, s_list[-1])
        i = max(min(bisect.bisect_right(s_list, travelled[0]) - 1, len(s_list) - 2), 0)
        span = s_list[i + 1] - s_list[i]
        f = (travelled[0] - s_list[i]) / span if span > 0 else 0.0
        x, y = xs[i] + f * (xs[i + 1] - xs[i]), ys[i] + f * (ys[i + 1] - ys[i])
        speed = 0.0 if travelled[0] >= s_list[-1] else self.spec.cruise_speed_mps
        self.body.state = VehicleState(x, y, hs[i], speed)
        nan = float("nan")
        return (t_s, self.spec.id, x, y, hs[i], speed, 0.0, travelled[0], 0.0,
                *(nan,) * 7, 0.0, speed, nan, False)

    CybercarAgent.tick = along_path  # type: ignore[method-assign]
    return run_cosim(scenario_file, overrides)


def run_alone(scenario_file: str, overrides: dict[str, Any]) -> dict[str, Any]:
    """SUMO alone on the same demand (in a child process)."""
    from cosim.baseline import run_sumo_alone
    from cosim.scenario import load_scenario

    scenario = load_scenario(scenario_file, overrides)
    start_s = window_start(scenario)
    with tempfile.TemporaryDirectory(prefix="cosim-alone-") as work:
        run = run_sumo_alone(scenario, Path(work))
    h = scenario.step_length_s
    ends = [((k + 1) * h, w) for k, w in enumerate(run.step_end_wall_s)]
    return {"window_s": scenario.duration_s - start_s,
            "window_wall_s": _in_window(ends, start_s), "stepping_wall_s": run.wall_s,
            "step_s": h, "max_persons": run.max_persons, "max_vehicles": run.max_vehicles}


def _child(fn: Any, *args: Any) -> Any:
    """Run fn(*args) in a fresh process, one at a time."""
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=1, mp_context=context) as pool:
        return pool.submit(fn, *args).result()


def measure(scenario_file: Path, overrides: dict[str, Any], repeats: int,
            log: Any = print, floor: bool = False) -> dict[str, Any]:
    """Alternate SUMO alone and the co-simulation `repeats` times (and, with `floor`, the
    co-simulation with cybercars that cost nothing onboard); medians and ratios."""
    alone: list[dict[str, Any]] = []
    cosim: list[dict[str, Any]] = []
    coupling: list[dict[str, Any]] = []
    for k in range(repeats):
        alone.append(_child(run_alone, str(scenario_file), overrides))
        log(f"  [{k + 1}/{repeats}] SUMO alone      {alone[-1]['window_wall_s']:8.2f} s")
        cosim.append(_child(run_cosim, str(scenario_file), overrides))
        log(f"  [{k + 1}/{repeats}] co-simulation   {cosim[-1]['window_wall_s']:8.2f} s")
        if floor:
            coupling.append(_child(run_floor, str(scenario_file), overrides))
            log(f"  [{k + 1}/{repeats}] coupling floor  {coupling[-1]['window_wall_s']:8.2f} s")
    a = statistics.median(r["window_wall_s"] for r in alone)
    c = statistics.median(r["window_wall_s"] for r in cosim)
    window = alone[0]["window_s"]
    car_s = statistics.median(r["cybercar_seconds"] for r in cosim)
    extra = c - a
    steps = window / alone[0]["step_s"]
    return {
        "window_s": window,
        "steps": steps,
        "sumo_alone_wall_s": a,
        "cosim_wall_s": c,
        "ratio": c / a if a > 0 else None,
        "sumo_alone_real_time_factor": window / a if a > 0 else None,
        "cosim_real_time_factor": window / c if c > 0 else None,
        "sumo_step_ms": 1e3 * a / steps,
        "cybercar_seconds": car_s,
        "cybercar_seconds_per_wall_second": car_s / extra if extra > 0 else None,
        "wall_ms_per_cybercar_second": 1e3 * extra / car_s if car_s > 0 else None,
        "near_objects_mean": statistics.median(r["near_objects_mean"] for r in cosim),
        "max_persons": cosim[0]["max_persons"],
        "max_vehicles": cosim[0]["max_vehicles"],
        "cosim_total_wall_s": statistics.median(r["total_wall_s"] for r in cosim),
        "floor_wall_s": (statistics.median(r["window_wall_s"] for r in coupling)
                         if coupling else None),
        "floor_ratio": (statistics.median(r["window_wall_s"] for r in coupling) / a
                        if coupling and a > 0 else None),
        "runs": {"sumo_alone": alone, "cosim": cosim, "coupling_floor": coupling},
    }


def valid(scenario_file: Path, overrides: dict[str, Any]) -> bool:
    """Check the variant before spending minutes on it; one line on stderr if it is bad."""
    from cosim.errors import InputError
    from cosim.scenario import load_scenario

    try:
        load_scenario(scenario_file, overrides)
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return False
    return True


def machine() -> dict[str, Any]:
    """What the figures were measured on."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    from cosim import __version__
    from cosim.world.sumo_bridge import sumo_version
    return {"cpu": cpu, "cores": os.cpu_count(), "python": platform.python_version(),
            "system": platform.platform(), "sumo": sumo_version(), "cosim": __version__}


def write_json(path: Path, data: dict[str, Any]) -> None:
    """Write JSON through a temporary file (never a half-written result)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
    tmp.replace(path)


def report(result: dict[str, Any]) -> str:
    """The figures, for the console."""
    r = result
    return "\n".join([
        f"measured window      {r['window_s']:.0f} s simulated, "
        f"up to {r['max_persons']} persons and {r['max_vehicles']} vehicles in SUMO",
        f"SUMO alone           {r['sumo_alone_wall_s']:.2f} s wall "
        f"(x{r['sumo_alone_real_time_factor']:.1f} real time, "
        f"{r['sumo_step_ms']:.1f} ms per step)",
        f"co-simulation        {r['cosim_wall_s']:.2f} s wall "
        f"(x{r['cosim_real_time_factor']:.1f} real time)",
        f"ratio                {r['ratio']:.3f}",
        f"one cybercar         {_fmt(r['cybercar_seconds_per_wall_second'])} simulated "
        f"cybercar-seconds per wall-second ({_fmt(r['wall_ms_per_cybercar_second'])} ms per "
        f"cybercar-second; {r['cybercar_seconds']:.0f} cybercar-seconds driven, "
        f"{r['near_objects_mean']:.0f} road users read around a cybercar on average)",
        *([f"coupling floor       {r['floor_wall_s']:.2f} s wall, ratio {r['floor_ratio']:.3f} "
           "(cybercars moved along their paths, nothing onboard)"]
          if r.get("floor_wall_s") is not None else []),
    ])


def _fmt(value: float | None) -> str:
    return "n/a" if value is None else f"{value:.1f}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", type=Path, default=DEFAULT_SCENARIO)
    parser.add_argument("--duration", type=float, default=600.0,
                        help="simulated time of each run [s] (default 600: the window is "
                             "from the first departure, 300 s, to the end)")
    parser.add_argument("--cybercars", type=int, default=None,
                        help="number of cybercars (default: the scenario's)")
    parser.add_argument("--pedestrians", type=float, default=1.0,
                        help="pedestrian demand as a multiple of the scenario's")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--floor", action="store_true",
                        help="also run the cybercars with nothing onboard: the coupling's cost")
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "overhead.json")
    args = parser.parse_args(argv)
    if args.repeats < 1 or (args.cybercars is not None and args.cybercars < 1):
        parser.error("--repeats and --cybercars must be at least 1")
    overrides = variant(args.scenario, cybercars=args.cybercars, pedestrians=args.pedestrians,
                        duration_s=args.duration, seed=args.seed)
    if not valid(args.scenario, overrides):
        return 2
    print(f"{args.scenario.name}: {args.repeats} x (SUMO alone, co-simulation), "
          f"{args.duration:.0f} s each")
    result = measure(args.scenario, overrides, args.repeats, floor=args.floor)
    result |= {"scenario": args.scenario.name, "duration_s": args.duration,
               "cybercars": args.cybercars or len(yaml.safe_load(
                   args.scenario.read_text(encoding="utf-8")).get("cybercars", [])),
               "pedestrians": args.pedestrians, "seed": args.seed, "repeats": args.repeats,
               "machine": machine()}
    print(report(result))
    write_json(args.out, result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
