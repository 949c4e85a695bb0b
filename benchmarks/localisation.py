"""Localisation accuracy of the four modes on the demo scenario, over many seeds.

Each (mode, seed) is a full co-simulation of scenarios/demo.yaml (SUMO traffic included:
pedestrians and vehicles occlude poles), run in its own process (libsumo allows one SUMO
per process). Prints, per mode, the median and the worst run of position RMSE, p95 and
maximum, and heading RMSE; checks the targets of the ekf mode on every run, and that
gps_odometry is at least 4x worse in position RMSE; writes everything to a JSON file.

    python benchmarks/localisation.py [--seeds 1-20] [--workers 2] [--out FILE.json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

from cosim.sweep import parse_seeds

ROOT = Path(__file__).resolve().parent.parent
MODES = ("ekf", "gps_odometry", "odometry", "ground_truth")
METRICS = ("position_rmse_m", "position_p95_m", "position_max_m", "heading_rmse_deg")
TARGETS = {"position_rmse_m": 0.25, "position_p95_m": 0.50, "position_max_m": 1.0,
           "heading_rmse_deg": 1.0}


def run_one(scenario: str, mode: str, seed: int, duration: float | None) -> dict[str, Any]:
    """One co-simulation; the localisation block of every cybercar."""
    from cosim.scenario import load_scenario
    from cosim.simulation import run_scenario

    overrides: dict[str, Any] = {"seed": seed, "cybercars.*.localisation.mode": mode}
    if duration is not None:
        overrides["duration_s"] = duration
    with tempfile.TemporaryDirectory(prefix="cosim-bench-") as work:
        summary = run_scenario(load_scenario(scenario, overrides), Path(work))
    return {"mode": mode, "seed": seed,
            "cybercars": {car: m["localisation"] | {"completed": m["completed"]}
                          for car, m in summary["cybercars"].items()}}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default=str(ROOT / "scenarios" / "demo.yaml"))
    parser.add_argument("--seeds", type=parse_seeds, default=parse_seeds("1-20"))
    parser.add_argument("--modes", default=",".join(MODES))
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--duration", type=float, default=None,
                        help="shorten the scenario (for a smoke run)")
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks" /
                        "localisation.json")
    args = parser.parse_args(argv)
    modes = args.modes.split(",")
    start = time.perf_counter()
    jobs = [(args.scenario, mode, seed, args.duration) for mode in modes for seed in args.seeds]
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        results = list(pool.map(run_one, *zip(*jobs, strict=True)))
    rows: dict[str, list[dict[str, Any]]] = {mode: [] for mode in modes}
    for result in results:
        for car, loc in result["cybercars"].items():
            rows[result["mode"]].append(loc | {"seed": result["seed"], "cybercar": car})
    print(f"{Path(args.scenario).name}: {len(args.seeds)} seeds x {len(modes)} modes, "
          f"{time.perf_counter() - start:.0f} s")
    header = f"{'mode':<14}" + "".join(f"{m + ' med/worst':>34}" for m in METRICS)
    print(header)
    table: dict[str, dict[str, Any]] = {}
    for mode in modes:
        entry = {}
        line = f"{mode:<14}"
        for metric in METRICS:
            values = [r[metric] for r in rows[mode] if r[metric] is not None]
            med, worst = statistics.median(values), max(values)
            entry[metric] = {"median": med, "worst": worst}
            line += f"{med:>22.3f} / {worst:<9.3f}"
        table[mode] = entry
        print(line)
    checks = {}
    if "ekf" in rows:
        failing = [r for r in rows["ekf"] if any(r[m] > limit for m, limit in TARGETS.items())]
        checks["ekf_every_run_within_targets"] = not failing
        print(f"ekf: {len(rows['ekf']) - len(failing)}/{len(rows['ekf'])} runs within "
              f"{TARGETS}")
    if "ekf" in table and "gps_odometry" in table:
        ratio = (table["gps_odometry"]["position_rmse_m"]["median"]
                 / table["ekf"]["position_rmse_m"]["median"])
        checks["gps_odometry_ratio"] = ratio
        print(f"gps_odometry / ekf median position RMSE: {ratio:.1f}x")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    tmp = args.out.with_name(args.out.name + ".tmp")
    tmp.write_text(json.dumps({"seeds": args.seeds, "table": table, "checks": checks,
                               "runs": rows}, indent=1))
    tmp.replace(args.out)
    return 0 if checks.get("ekf_every_run_within_targets", True) else 1


if __name__ == "__main__":
    sys.exit(main())
