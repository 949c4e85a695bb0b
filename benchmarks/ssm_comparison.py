"""cosim's vehicle TTCs against SUMO's own, from its surrogate safety measures device.

Runs a scenario with SUMO's SSM device on the cybercars (``--device.ssm.*``, which observes
the traffic and leaves the run's records byte-identical),
then compares, for each cybercar and each vehicle SUMO logged an encounter with, SUMO's TTC
with cosim's two, computed from the run's records at the same 10 Hz times:

- straight: both footprints keep their velocity vectors (`cosim.metrics.ttc`, what the
  conflicts and `min_ttc_*` use);
- curved: the vehicles keep their speeds and yaw rates (`cosim.metrics.ttc_curved`,
  `min_ttc_curved_*`).

SUMO's TTC is computed along the vehicles' lanes and routes, from the gaps between them on
the lanes: exact where one follows another on a lane, blind to anything off the lanes (a
cybercar swinging out of its lane, a road user crossing where no lanes cross). The
pairs where cosim finds a TTC below 3 s but SUMO logged no encounter are listed too.

    python benchmarks/ssm_comparison.py                       # the demo; writes ssm_comparison.json
    python benchmarks/ssm_comparison.py scenarios/rush_hour.yaml --out /tmp/rush_hour.json
    python benchmarks/ssm_comparison.py networks/kotka/kotka.yaml \
        --set demand.vehicles_per_hour=1500 --out /tmp/kotka.json
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import xml.etree.ElementTree as ET
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow.compute as pc
import pyarrow.parquet as pq

from cosim.compile import vehicle_params
from cosim.footprints import PEDESTRIAN, footprint_gaps
from cosim.metrics.truth import EgoTrack, as_neighbour_arrays, within_track
from cosim.metrics.ttc import ttc_samples
from cosim.metrics.ttc_curved import curved_ttc_samples
from cosim.scenario import CybercarSpec, load_scenario
from cosim.simulation import Simulation

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
HORIZON_S = 10.0
"""The TTC horizon of both (cosim's default; SUMO's threshold is set to it)."""
LOW_S = 3.0
"""A TTC below this is an encounter worth comparing (SUMO's default TTC threshold) [s]."""
SSM_LAG_STEPS = 1
"""SUMO's SSM device logs the TTC of the positions a step reaches under the time the step
began: its step k is cosim's k + 1 (the offset that brings the two closest: on rush_hour
the median difference is 0.085 s unshifted, 0.014 s shifted by one step, 0.098 s by two)."""
ENCOUNTER_TYPES = {0: "no conflict ahead", 1: "following", 2: "following (follower)",
                   3: "following (leader)", 4: "adjacent lanes", 5: "merging",
                   6: "merging (leader)", 7: "merging (follower)", 8: "merging (adjacent)",
                   9: "crossing", 10: "crossing (leader)", 11: "crossing (follower)",
                   12: "ego in the conflict area", 13: "foe in the conflict area",
                   14: "both in the conflict area", 15: "ego left the conflict area",
                   16: "foe left the conflict area", 17: "both left the conflict area",
                   18: "following, passed", 19: "merging, passed", 20: "oncoming",
                   111: "collision"}


def ssm_options(ssm_file: Path, cybercars: list[str]) -> list[str]:
    """SUMO's options for its SSM device on the cybercars, their TTCs below `HORIZON_S`
    with any vehicle logged at every step."""
    return ["--device.ssm.explicit", ",".join(cybercars),
            "--device.ssm.measures", "TTC", "--device.ssm.thresholds", repr(HORIZON_S),
            "--device.ssm.range", "50", "--device.ssm.trajectories", "true",
            "--device.ssm.file", str(ssm_file)]


def read_ssm(path: Path, egos: set[str], step_s: float
             ) -> dict[tuple[str, str], dict[int, tuple[float, int]]]:
    """SUMO's TTC of each (cybercar, foe) at each step it logged, keyed by cosim's step
    number (time / `step_s`, `SSM_LAG_STEPS` on): (TTC or inf, encounter type)."""
    out: dict[tuple[str, str], dict[int, tuple[float, int]]] = defaultdict(dict)
    for conflict in ET.parse(path).getroot().iter("conflict"):
        ego, foe = conflict.get("ego", ""), conflict.get("foe", "")
        if ego not in egos:
            continue
        times = _values(conflict, "timeSpan")
        ttcs = _values(conflict, "TTCSpan")
        types = _values(conflict, "typeSpan")
        for t, ttc, kind in zip(times, ttcs, types, strict=True):
            value = float(ttc) if ttc != "NA" else np.inf
            step = round(float(t) / step_s) + SSM_LAG_STEPS
            known = out[(ego, foe)].get(step)
            if known is None or value < known[0]:
                out[(ego, foe)][step] = (value, int(kind))
    return out


def _values(conflict: ET.Element, tag: str) -> list[str]:
    element = conflict.find(tag)
    return element.get("values", "").split() if element is not None else []


def cosim_ttcs(run_dir: Path) -> dict[tuple[str, str], dict[int, tuple[float, float, float]]]:
    """cosim's straight and curved TTC of each (cybercar, vehicle) at each neighbour
    sample, and the true gap between their footprints, keyed by step number (time over
    the run's step length)."""
    step_s = float(json.loads((run_dir / "scenario.json").read_text(encoding="utf-8"))
                   ["step_length_s"])
    specs = [CybercarSpec.model_validate(car) for car in json.loads(
        (run_dir / "scenario.json").read_text(encoding="utf-8"))["cybercars"]]
    trajectories = pq.read_table(run_dir / "trajectories.parquet")
    neighbours = pq.read_table(run_dir / "neighbours.parquet")
    out: dict[tuple[str, str], dict[int, tuple[float, float, float]]] = defaultdict(dict)
    for spec in specs:
        rows = trajectories.filter(pc.equal(trajectories["cybercar"], spec.id))
        if rows.num_rows < 2:
            continue
        ego = EgoTrack(rows["t"].to_numpy(), rows["x"].to_numpy(), rows["y"].to_numpy(),
                       rows["heading"].to_numpy(), rows["speed"].to_numpy(),
                       vehicle_params(spec.vehicle).outline)
        users = within_track(ego, as_neighbour_arrays(neighbours, spec.id))
        straight = ttc_samples(ego, users, HORIZON_S)
        curved = curved_ttc_samples(ego, users, HORIZON_S)
        gaps = footprint_gaps(ego.sample(users.t).footprints(), users.footprints)
        vehicles = np.flatnonzero(users.kind != PEDESTRIAN)
        for i in vehicles:
            out[(spec.id, str(users.other[i]))][round(float(users.t[i]) / step_s)] = (
                float(straight.ttc[i]), float(curved.ttc[i]), float(gaps[i]))
    return out


def compare(ssm: dict[tuple[str, str], dict[int, tuple[float, int]]],
            ours: dict[tuple[str, str], dict[int, tuple[float, float, float]]],
            step_s: float) -> dict[str, Any]:
    """Per pair: the least TTC of each, and how far cosim's are from SUMO's at the steps
    where both have one."""
    pairs = []
    for key in sorted(set(ssm) | set(ours)):
        theirs, mine = ssm.get(key, {}), ours.get(key, {})
        steps = sorted(set(theirs) | set(mine))
        sumo = np.array([theirs.get(s, (np.inf, -1))[0] for s in steps])
        straight = np.array([mine.get(s, (np.inf, np.inf, np.inf))[0] for s in steps])
        curved = np.array([mine.get(s, (np.inf, np.inf, np.inf))[1] for s in steps])
        gap = np.array([mine.get(s, (np.inf, np.inf, np.inf))[2] for s in steps])
        if min(sumo.min(), straight.min(), curved.min()) >= LOW_S:
            continue  # nobody rates the pair a close encounter
        kinds = sorted({ENCOUNTER_TYPES.get(k, str(k)) for s, (v, k) in theirs.items()
                        if np.isfinite(v)})
        row: dict[str, Any] = {
            "cybercar": key[0], "vehicle": key[1],
            "sumo_min_ttc_s": _least(sumo, steps, step_s),
            "straight_min_ttc_s": _least(straight, steps, step_s),
            "curved_min_ttc_s": _least(curved, steps, step_s), "sumo_encounter": kinds,
            "closest_m": _least(gap, steps, step_s),
        }
        both = np.isfinite(sumo)
        for name, values in (("straight", straight), ("curved", curved)):
            close = both & np.isfinite(values)
            row[f"{name}_steps_with_sumo"] = int(close.sum())
            row[f"{name}_median_abs_diff_s"] = (round(float(np.median(np.abs(
                values[close] - sumo[close]))), 3) if close.any() else None)
        row["sumo_steps"] = int(both.sum())
        pairs.append(row)
    return {"pairs": pairs, "totals": {**_totals(pairs), **_sample_totals(ssm, ours)}}


def _sample_totals(ssm: dict[tuple[str, str], dict[int, tuple[float, int]]],
                   ours: dict[tuple[str, str], dict[int, tuple[float, float, float]]]
                   ) -> dict[str, Any]:
    """At every step where SUMO's TTC is below `LOW_S`: how far each of cosim's is from it
    (median, 90th percentile), and how often cosim has none: of those, how often it did not
    read the vehicle at all (beyond the radius the vehicles are read within)."""
    out: dict[str, Any] = {}
    for k, name in enumerate(("straight", "curved")):
        diffs, missing, unread = [], 0, 0
        for key, theirs in ssm.items():
            mine = ours.get(key, {})
            for step, (value, _) in theirs.items():
                if value >= LOW_S:
                    continue
                unread += step not in mine
                ttc = mine.get(step, (np.inf, np.inf, np.inf))[k]
                if np.isfinite(ttc):
                    diffs.append(abs(ttc - value))
                else:
                    missing += 1
        out[f"{name}_steps_sumo_below_3s"] = len(diffs) + missing
        out[f"{name}_steps_none"] = missing
        out[f"{name}_steps_not_read"] = unread
        out[f"{name}_step_diff_median_s"] = (round(float(np.median(diffs)), 3)
                                             if diffs else None)
        out[f"{name}_step_diff_p90_s"] = (round(float(np.percentile(diffs, 90)), 3)
                                          if diffs else None)
    return out


def _least(values: np.ndarray, steps: list[int], step_s: float) -> list[float] | None:
    """[least TTC, when] (rounded), or None when never finite."""
    if not np.isfinite(values).any():
        return None
    k = int(np.argmin(values))
    return [round(float(values[k]), 3), round(steps[k] * step_s, 3)]


def _totals(pairs: list[dict[str, Any]]) -> dict[str, Any]:
    def low(row: dict[str, Any], name: str) -> bool:
        value = row[f"{name}_min_ttc_s"]
        return value is not None and value[0] < LOW_S

    out: dict[str, Any] = {"pairs_below_3s": {name: sum(low(r, name) for r in pairs)
                                              for name in ("sumo", "straight", "curved")}}
    for name in ("straight", "curved"):
        out[f"{name}_below_3s_sumo_none"] = sum(
            low(r, name) and r["sumo_min_ttc_s"] is None for r in pairs)
        out[f"sumo_below_3s_{name}_none"] = sum(
            low(r, "sumo") and r[f"{name}_min_ttc_s"] is None for r in pairs)
        diffs = [r[f"{name}_median_abs_diff_s"] for r in pairs
                 if r[f"{name}_median_abs_diff_s"] is not None]
        out[f"{name}_median_abs_diff_s"] = round(float(np.median(diffs)), 3) if diffs else None
    return out


def print_table(result: dict[str, Any]) -> None:
    def cell(value: list[float] | None) -> str:
        return f"{value[0]:.2f} s at {value[1]:.1f}" if value is not None else "none"

    print(f"{'pair':<14} {'SUMO (SSM)':>18} {'straight':>18} {'curved':>18}  SUMO's encounter")
    for row in result["pairs"]:
        print(f"{row['cybercar'] + '/' + row['vehicle']:<14} {cell(row['sumo_min_ttc_s']):>18} "
              f"{cell(row['straight_min_ttc_s']):>18} {cell(row['curved_min_ttc_s']):>18}  "
              f"{', '.join(row['sumo_encounter']) or '-'}")
    print(json.dumps(result["totals"], indent=1))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", nargs="?", type=Path, default=ROOT / "scenarios/demo.yaml")
    parser.add_argument("--out", type=Path, default=HERE / "ssm_comparison.json")
    parser.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE",
                        help="override a field of the scenario (a JSON value), e.g. "
                        "demand.vehicles_per_hour=1500")
    parser.add_argument("--run-dir", type=Path,
                        help="run into this directory and keep it, SUMO's ssm.xml with it "
                        "(default: a temporary one)")
    args = parser.parse_args(argv)
    overrides = {}
    for item in args.set:
        name, _, value = item.partition("=")
        try:
            overrides[name] = json.loads(value)
        except json.JSONDecodeError:
            overrides[name] = value
    scenario = load_scenario(args.scenario, overrides)
    with tempfile.TemporaryDirectory(prefix="cosim-ssm-") as scratch:
        run_dir = args.run_dir if args.run_dir is not None else Path(scratch) / "run"
        run_dir.mkdir(parents=True, exist_ok=True)
        ssm_file = run_dir / "ssm.xml" if args.run_dir is not None else Path(scratch) / "ssm.xml"
        print(f"running {args.scenario} with SUMO's SSM device ...", file=sys.stderr)
        Simulation(scenario, run_dir, source=args.scenario,
                   sumo_args=ssm_options(ssm_file, [c.id for c in scenario.cybercars])).run()
        ssm = read_ssm(ssm_file, {c.id for c in scenario.cybercars}, scenario.step_length_s)
        result = compare(ssm, cosim_ttcs(run_dir), scenario.step_length_s)
    result = {"scenario": str(args.scenario.resolve().relative_to(ROOT))
              if args.scenario.resolve().is_relative_to(ROOT) else str(args.scenario),
              "overrides": overrides, "seed": scenario.seed, "horizon_s": HORIZON_S,
              "ssm_lag_steps": SSM_LAG_STEPS, **result}
    print_table(result)
    tmp = args.out.with_name(args.out.name + ".tmp")
    tmp.write_text(json.dumps(result, indent=1) + "\n", encoding="utf-8")
    tmp.replace(args.out)
    print(f"wrote {args.out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
