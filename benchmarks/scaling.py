"""How the co-simulation's cost grows: with the number of cybercars, and with the crowd.

Two series on scenarios/rush_hour.yaml, each point measured as in overhead.py (SUMO alone
and the co-simulation in alternation, fresh processes, the window from the first
departure to the end):

- cybercars: 1, 5, 10, 20 and 50 at the scenario's pedestrian demand (past the file's ten,
  its cybercars again, 20 s later per round);
- pedestrians: low, medium and high demand (0.25, 0.5 and 1 x the scenario's) with 10
  cybercars.

For each point: the wall-time ratio, the extra wall time per SUMO step, the cost of one
cybercar-second, the road users read around a cybercar on average (what it has to
sense) and the persons in the whole network. Linear fits of the extra cost against the
number of cybercars, and of the per-cybercar cost against the road users near it, say
whether the cost is linear in cybercars and follows what is near them rather than the
total. Writes a JSON result and a PNG plot.

    python benchmarks/scaling.py [--duration 480] [--repeats 1] [--out FILE.json]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np
from overhead import DEFAULT_SCENARIO, machine, measure, valid, variant, write_json

ROOT = Path(__file__).resolve().parent.parent
CARS = (1, 5, 10, 20, 50)
DENSITIES = {"low": 0.25, "medium": 0.5, "high": 1.0}
DENSITY_CARS = 10
"""Cybercars of the pedestrian-density series."""


def fit(x: list[float], y: list[float]) -> dict[str, float]:
    """Least-squares line y = a + b x and its coefficient of determination."""
    xs, ys = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if len(xs) < 2 or np.ptp(xs) == 0.0:
        return {"intercept": float(ys.mean()) if len(ys) else 0.0, "slope": 0.0, "r2": 0.0}
    slope, intercept = np.polyfit(xs, ys, 1)
    residual = ys - (intercept + slope * xs)
    total = float(((ys - ys.mean()) ** 2).sum())
    r2 = 1.0 - float((residual**2).sum()) / total if total > 0 else 1.0
    return {"intercept": float(intercept), "slope": float(slope), "r2": r2}


def point(scenario: Path, cars: int, pedestrians: float, duration: float, repeats: int,
          seed: int) -> dict[str, Any]:
    """One measured configuration."""
    overrides = variant(scenario, cybercars=cars, pedestrians=pedestrians,
                        duration_s=duration, seed=seed)
    result = measure(scenario, overrides, repeats, log=lambda _line: None)
    extra_ms = 1e3 * (result["cosim_wall_s"] - result["sumo_alone_wall_s"]) / result["steps"]
    return {"cybercars": cars, "pedestrians": pedestrians,
            "ratio": result["ratio"], "extra_ms_per_step": extra_ms,
            "wall_ms_per_cybercar_second": result["wall_ms_per_cybercar_second"],
            "near_objects_mean": result["near_objects_mean"],
            "max_persons": result["max_persons"], "max_vehicles": result["max_vehicles"],
            "sumo_step_ms": result["sumo_step_ms"]}


def plot(rows: dict[str, list[dict[str, Any]]], out: Path) -> None:
    """Cost against load: cybercars (left), what is near them (right)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2))
    cars = rows["cybercars"]
    x = [r["cybercars"] for r in cars]
    left.plot(x, [r["extra_ms_per_step"] for r in cars], "o-", label="co-simulation - SUMO")
    left.plot(x, [r["sumo_step_ms"] for r in cars], "s--", color="grey", label="SUMO alone")
    left.set_xlabel("cybercars")
    left.set_ylabel("wall time per SUMO step [ms]")
    left.set_title("extra cost against the number of cybercars")
    left.legend()
    left.grid(alpha=0.3)
    # each point named by what its series varies: the cybercars (their crowd is the same),
    # or the persons in the network
    series = (("cybercars", "o", "{cybercars}", "cybercars series (labels: cybercars)"),
              ("pedestrians", "^", "{max_persons} persons", "pedestrians series"))
    for name, marker, text, legend in series:
        pts = rows[name]
        right.scatter([r["near_objects_mean"] for r in pts],
                      [r["wall_ms_per_cybercar_second"] for r in pts], marker=marker,
                      label=legend)
        for r in pts:
            right.annotate(text.format(**r), (r["near_objects_mean"],
                                              r["wall_ms_per_cybercar_second"]),
                           fontsize=7, xytext=(6, 0), textcoords="offset points",
                           va="center")
    right.set_xlabel("road users read around a cybercar (mean)")
    right.set_ylabel("wall ms per simulated cybercar-second")
    right.set_title("per-cybercar cost against what is near it")
    right.legend()
    right.grid(alpha=0.3)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    from cosim.results.plots import save_png

    save_png(fig, out)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", type=Path, default=DEFAULT_SCENARIO)
    parser.add_argument("--duration", type=float, default=480.0,
                        help="the scenario's duration_s [s] (default 480: the fifth round of "
                             "rush_hour's cybercars leaves at 380-420 s)")
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--cars", default=",".join(map(str, CARS)),
                        help="numbers of cybercars of the first series")
    parser.add_argument("--densities", default=",".join(DENSITIES),
                        help="pedestrian densities of the second series (low,medium,high)")
    parser.add_argument("--density-cars", type=int, default=DENSITY_CARS,
                        help="cybercars of the second series")
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "scaling.json")
    parser.add_argument("--replot", action="store_true",
                        help="draw the plot again from the results in --out, without running")
    args = parser.parse_args(argv)
    if args.replot:
        return replot(args.out)
    try:
        cars = [int(c) for c in args.cars.split(",")]
        densities = {d: DENSITIES[d] for d in args.densities.split(",")}
    except (ValueError, KeyError) as exc:
        parser.error(f"bad --cars or --densities: {exc}")
    if min(cars) < 1 or args.repeats < 1 or args.density_cars < 1:
        parser.error("--cars, --density-cars and --repeats must be at least 1")
    most = max([*cars, args.density_cars] if densities else cars)
    if not valid(args.scenario, variant(args.scenario, cybercars=most,
                                        pedestrians=1.0, duration_s=args.duration,
                                        seed=args.seed)):
        return 2
    rows: dict[str, list[dict[str, Any]]] = {"cybercars": [], "pedestrians": []}
    for n in cars:
        rows["cybercars"].append(point(args.scenario, n, 1.0, args.duration, args.repeats,
                                       args.seed))
        _print(rows["cybercars"][-1], f"{n} cybercar(s)")
    for name, factor in densities.items():
        rows["pedestrians"].append(point(args.scenario, args.density_cars, factor, args.duration,
                                         args.repeats, args.seed))
        _print(rows["pedestrians"][-1], f"pedestrians {name}")
    fits = {
        "extra_ms_per_step_vs_cybercars": fit([r["cybercars"] for r in rows["cybercars"]],
                                              [r["extra_ms_per_step"]
                                               for r in rows["cybercars"]]),
        "cost_per_cybercar_vs_near_objects": fit(
            [r["near_objects_mean"] for r in rows["pedestrians"]],
            [r["wall_ms_per_cybercar_second"] for r in rows["pedestrians"]]),
        "cost_per_cybercar_vs_persons_in_network": fit(
            [r["max_persons"] for r in rows["pedestrians"]],
            [r["wall_ms_per_cybercar_second"] for r in rows["pedestrians"]]),
    }
    f = fits["extra_ms_per_step_vs_cybercars"]
    print(f"extra cost per step = {f['intercept']:.2f} + {f['slope']:.2f} ms x cybercars "
          f"(R^2 {f['r2']:.3f})")
    g = fits["cost_per_cybercar_vs_near_objects"]
    print(f"cost per cybercar-second = {g['intercept']:.2f} + {g['slope']:.3f} ms x road "
          f"users near it (R^2 {g['r2']:.3f})")
    png = args.out.with_suffix(".png")
    plot(rows, png)
    write_json(args.out, {"series": rows, "fits": fits, "duration_s": args.duration,
                          "repeats": args.repeats, "machine": machine()})
    print(f"plot in {png}")
    return 0


def replot(results: Path) -> int:
    """The plot of earlier results (a scaling.json), next to them."""
    try:
        rows = json.loads(results.read_text(encoding="utf-8"))["series"]
    except (OSError, ValueError, KeyError, TypeError) as exc:
        print(f"error: {results}: not the results of a scaling run ({exc})", file=sys.stderr)
        return 2
    png = results.with_suffix(".png")
    plot(rows, png)
    print(f"plot in {png}")
    return 0


def _print(row: dict[str, Any], label: str) -> None:
    print(f"{label:<22} ratio {row['ratio']:6.2f}  extra {row['extra_ms_per_step']:6.2f} ms "
          f"per step  {row['wall_ms_per_cybercar_second']:6.2f} ms per cybercar-second  "
          f"{row['near_objects_mean']:5.1f} near  {row['max_persons']:5d} persons")


if __name__ == "__main__":
    sys.exit(main())
