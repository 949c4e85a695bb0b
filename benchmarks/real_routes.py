"""Random routes on real OpenStreetMap networks: can a cybercar drive every one it is sent?

For each network, routes between edges drawn at random (seeded) whose planned path is
300-900 m long are driven one at a time, by one cybercar in the full co-simulation (SUMO
with no traffic), with ground-truth localisation so that only planning and control are
tested. Central management refuses the routes it cannot make drivable (a turn the vehicle
cannot make in its lanes, with no way round); the draw goes on until it has the routes it
needs, and the refusals are counted. Prints one line per route and the totals, and writes
them as JSON.

    python benchmarks/real_routes.py [--networks kotka helsinki bad_hersfeld]
        [--routes 30] [--seed 1] [--workers 2] [--out benchmarks/real_routes.json]

A route passes when the cybercar arrives (no stall, no degraded mode) with its rear axle
never more than 0.5 m from its path.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import platform
import sys
import tempfile
import time
from collections import Counter
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
NETWORKS = ("kotka", "helsinki", "bad_hersfeld")
LATERAL_LIMIT_M = 0.5
"""Largest distance of M from the path for a route to pass [m]."""
CRUISE_MPS = 4.0
START_M = 10.0
"""The first metres, where the error is that of the placement at the start [m]."""


def draw(network_name: str, count: int, seed: int) -> dict[str, Any]:
    """The routes of one network: (from, to, planned length, largest curvature) and what
    the draw refused."""
    from cosim.scenario import CybercarSpec
    from cosim.world.network import load_network
    from cosim.world.routes import cybercar_edges, draw_routes

    network = load_network(ROOT / "networks" / network_name / f"{network_name}.net.xml")
    template = CybercarSpec.model_validate({
        "id": "cc0", "route": {"edges": [cybercar_edges(network)[0]]},
        "cruise_speed_mps": CRUISE_MPS, "localisation": {"mode": "ground_truth"}})
    rng = np.random.default_rng(np.random.SeedSequence([seed, NETWORKS.index(network_name)
                                                        if network_name in NETWORKS else 99]))
    found = draw_routes(network, template, rng, count=count, min_m=300.0, max_m=900.0,
                        max_tries=50 * count)
    return {
        "routes": [{"from_edge": r.from_edge, "to_edge": r.to_edge,
                    "length_m": r.planned.message.length_m,
                    "edges": len(r.planned.route_edges),
                    "max_curvature_1pm": float(np.abs(r.planned.message.curvature_1pm).max())}
                   for r in found.routes],
        "pairs_tried": found.tried,
        "refused": [{"from_edge": a, "to_edge": b, "why": why} for a, b, why in found.refused],
    }


def drive(network_name: str, index: int, route: dict[str, Any], seed: int) -> dict[str, Any]:
    """Drive one route in the co-simulation (a fresh process); its outcome."""
    import pyarrow.parquet as pq
    import yaml

    from cosim.scenario import load_scenario
    from cosim.simulation import run_scenario

    directory = ROOT / "networks" / network_name
    duration = 60.0 * np.ceil((20.0 + 2.0 * route["length_m"] / CRUISE_MPS) / 60.0)
    spec = {
        "name": f"{network_name}_{index:02d}",
        "network": str(directory / f"{network_name}.net.xml"),
        "poles": str(directory / "poles.geojson"),
        "duration_s": float(duration), "seed": seed,
        "cybercars": [{"id": "cc0", "cruise_speed_mps": CRUISE_MPS,
                       "route": {"from_edge": route["from_edge"],
                                 "to_edge": route["to_edge"]},
                       "localisation": {"mode": "ground_truth"}}],
    }
    with tempfile.TemporaryDirectory(prefix="real-routes-") as scratch:
        path = Path(scratch) / "route.yaml"
        path.write_text(yaml.safe_dump(spec), encoding="utf-8")
        started = time.perf_counter()
        summary = run_scenario(load_scenario(path), Path(scratch) / "run", source=path)
        wall = time.perf_counter() - started
        rows = pq.read_table(Path(scratch) / "run" / "trajectories.parquet",
                             columns=["odometer", "path_offset"]).to_pandas()
    beyond = rows.path_offset[rows.odometer > START_M].abs()
    car = summary["cybercars"]["cc0"]
    lateral = car["path_lateral_error_max_m"]
    return {
        "network": network_name, "route": index, **route,
        "completed": car["completed"], "stop_reason": car["stop_reason"],
        "stalled": car["stall"] is not None, "arrival_time_s": car["arrival_time_s"],
        "lateral_error_max_m": lateral, "lateral_error_rms_m": car["path_lateral_error_rms_m"],
        "lateral_error_max_beyond_start_m": float(beyond.max()) if len(beyond) else None,
        "mean_speed_mps": car["mean_speed_mps"], "wall_s": wall,
        "passed": bool(car["completed"] and lateral is not None
                       and lateral <= LATERAL_LIMIT_M),
    }


def refusal(message: str) -> str:
    """The kind of turn a refused route could not make."""
    for kind in ("turnaround", "turn from"):
        if f"the {kind} " in message:
            return {"turn from": "turn at a junction"}.get(kind, kind)
    return "bend in an edge" if "edge '" in message.split("turns at")[0] else "other"


def line(row: dict[str, Any]) -> str:
    """One route, on one line."""
    verdict = "ok  " if row["passed"] else "FAIL"
    arrived = (f"arrived {row['arrival_time_s']:6.1f} s" if row["completed"]
               else f"{row['stop_reason']:>14}")
    return (f"{verdict} {row['network']:>12} #{row['route']:02d} {row['length_m']:6.0f} m "
            f"{row['edges']:3d} edges, {arrived}, lateral max {row['lateral_error_max_m']:.3f} "
            f"({row['lateral_error_max_beyond_start_m']:.3f} beyond {START_M:g} m) "
            f"rms {row['lateral_error_rms_m']:.3f} m, {row['mean_speed_mps']:.2f} m/s "
            f"({row['from_edge']} -> {row['to_edge']})")


def totals(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Pass counts and worst figures of a set of routes."""
    return {
        "routes": len(rows),
        "passed": sum(r["passed"] for r in rows),
        "completed": sum(r["completed"] for r in rows),
        "stalled": sum(r["stalled"] for r in rows),
        "lateral_error_max_m": max((r["lateral_error_max_m"] for r in rows), default=None),
        "lateral_error_max_beyond_start_m": max(
            (r["lateral_error_max_beyond_start_m"] for r in rows), default=None),
        "lateral_error_rms_mean_m": (float(np.mean([r["lateral_error_rms_m"] for r in rows]))
                                     if rows else None),
        "length_km": sum(r["length_m"] for r in rows) / 1000.0,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--networks", nargs="+", default=list(NETWORKS))
    parser.add_argument("--routes", type=int, default=30, help="routes per network")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "real_routes.json")
    args = parser.parse_args(argv)
    started = time.perf_counter()
    drawn = {name: draw(name, args.routes, args.seed) for name in args.networks}
    for name, d in drawn.items():
        why = Counter(refusal(r["why"]) for r in d["refused"])
        print(f"{name}: {len(d['routes'])} routes of 300-900 m from {d['pairs_tried']} pairs "
              f"drawn; {len(d['refused'])} refused ({dict(why) or 'none'})")
    jobs = [(name, k, route) for name, d in drawn.items() for k, route in enumerate(d["routes"])]
    context = multiprocessing.get_context("spawn")
    rows: list[dict[str, Any]] = []
    with ProcessPoolExecutor(max_workers=args.workers, mp_context=context,
                             max_tasks_per_child=1) as pool:
        futures = [pool.submit(drive, name, k, route, args.seed) for name, k, route in jobs]
        for future in futures:
            rows.append(future.result())
            print(line(rows[-1]), flush=True)
    result = {
        "machine": f"{platform.machine()}, {multiprocessing.cpu_count()} cores, "
                   f"Python {platform.python_version()}",
        "seed": args.seed, "lateral_limit_m": LATERAL_LIMIT_M,
        "networks": {name: {**totals([r for r in rows if r["network"] == name]),
                            "pairs_tried": d["pairs_tried"], "refused": d["refused"]}
                     for name, d in drawn.items()},
        "total": totals(rows), "rows": rows,
        "wall_s": time.perf_counter() - started,
    }
    for name, t in result["networks"].items():
        print(f"{name}: {t['passed']}/{t['routes']} passed, {t['completed']} arrived, "
              f"{t['stalled']} stalled, lateral max {t['lateral_error_max_m']:.3f} m "
              f"({t['lateral_error_max_beyond_start_m']:.3f} beyond {START_M:g} m), "
              f"rms mean {t['lateral_error_rms_mean_m']:.3f} m, {t['length_km']:.1f} km")
    t = result["total"]
    print(f"total: {t['passed']}/{t['routes']} passed, {t['stalled']} stalled, lateral max "
          f"{t['lateral_error_max_m']:.3f} m over {t['length_km']:.1f} km "
          f"({result['wall_s']:.0f} s)")
    tmp = args.out.with_name(args.out.name + ".tmp")
    tmp.write_text(json.dumps(result, indent=1) + "\n", encoding="utf-8")
    tmp.replace(args.out)
    return 0 if t["passed"] == t["routes"] else 1


if __name__ == "__main__":
    sys.exit(main())
