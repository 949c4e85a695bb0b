"""The metrics of a run from its records alone: `analyse(run_dir)` reads what the run wrote
(trajectories, neighbours, events, paths, the scenario) and derives every cybercar's block of
summary.json and the conflicts (TTC below 1.5 s), without SUMO and without the objects of
the run. The run calls it once its records are written; `cosim analyse DIR` calls it again
on an old run (after a change to a metric, say).

The run-level facts that no record holds (whether it completed, SUMO's counts, the wall
time, the versions, the inputs' digests) are handed in by the run (`RunFacts`), or read
back from the run's own summary.json.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pyarrow.parquet as pq

from cosim.compile import calibration_time_s, vehicle_params
from cosim.errors import InputError
from cosim.metrics.localisation import localisation_metrics
from cosim.metrics.safety import SAFETY_KEYS, speed_limits_along
from cosim.metrics.safety import safety_metrics as safety_block
from cosim.metrics.tracking import cybercar_metrics, cybercar_rows
from cosim.metrics.truth import EgoTrack, as_neighbour_arrays
from cosim.metrics.ttc import conflicts
from cosim.onboard.cybercar import STALLED
from cosim.results.records import Conflict, read_events
from cosim.results.summary import (
    CollisionClasses,
    CybercarSummary,
    LocalisationSummary,
    SafetySummary,
    Stall,
    Summary,
    SumoCounts,
)
from cosim.scenario import CybercarSpec

STANDING_MPS = 0.05
"""Below this speed a cybercar stands [m/s]."""


@dataclass(frozen=True)
class RunFacts:
    """What a run knows that its records do not hold."""

    complete: bool
    reason: str | None
    phase: str | None
    scenario: str
    seed: int
    sim_time_s: float
    duration_s: float
    wall_time_s: float
    real_time_factor: float | None
    cosim_version: str
    sumo_version: str
    inputs: dict[str, Any]
    sumo: SumoCounts

    @classmethod
    def from_summary(cls, run_dir: Path) -> RunFacts:
        """The facts a finished run wrote into its summary.json.

        Raises:
            InputError: the directory holds no summary.json.
        """
        path = run_dir / "summary.json"
        if not path.is_file():
            raise InputError("not a finished run: it has no summary.json", source=run_dir)
        data = json.loads(path.read_text(encoding="utf-8"))
        return cls(**{k: data.get(k) for k in cls.__dataclass_fields__ if k != "sumo"},
                   sumo=SumoCounts(**data.get("sumo", {})))


@dataclass(frozen=True)
class Analysis:
    """What `analyse` derives."""

    summary: Summary
    conflicts: list[Conflict]


def analyse(run_dir: Path, facts: RunFacts | None = None) -> Analysis:
    """Summary and conflicts of the run in `run_dir`, from its records.

    Raises:
        InputError: `run_dir` is not a run directory (a record missing or unreadable).
    """
    facts = facts if facts is not None else RunFacts.from_summary(run_dir)
    try:
        specs = [CybercarSpec.model_validate(c) for c in json.loads(
            (run_dir / "scenario.json").read_text(encoding="utf-8"))["cybercars"]]
        table = pq.read_table(run_dir / "trajectories.parquet")
        around = pq.read_table(run_dir / "neighbours.parquet")
        paths = pq.read_table(run_dir / "paths.parquet")
    except (OSError, ValueError, KeyError) as exc:
        raise InputError(f"not a run directory: {exc}", source=run_dir) from None
    events = [e for e in read_events(run_dir) if e["type"] != "conflict"]
    lengths = _path_lengths(paths)
    cars: dict[str, CybercarSummary] = {}
    found: list[Conflict] = []
    for spec in specs:
        block, episodes = _cybercar(spec, table, around, events, lengths.get(spec.id, 0.0),
                                    paths)
        cars[spec.id] = block
        found += episodes
    summary = Summary(facts.complete, facts.reason, facts.phase, facts.scenario, facts.seed,
                      facts.sim_time_s, facts.duration_s, facts.wall_time_s,
                      facts.real_time_factor, facts.cosim_version, facts.sumo_version,
                      facts.inputs, facts.sumo, cars)
    return Analysis(summary, found)


def _path_lengths(paths: Any) -> dict[str, float]:
    ids = [str(c) for c in paths["cybercar"].to_pylist()]
    s = paths["s"].to_pylist()
    out: dict[str, float] = {}
    for car, value in zip(ids, s, strict=True):
        out[car] = float(value)  # the last pose of each path: its length
    return out


def _cybercar(spec: CybercarSpec, table: Any, around: Any, events: list[dict[str, Any]],
              path_length_m: float, paths: Any) -> tuple[CybercarSummary, list[Conflict]]:
    mine = [e for e in events if e.get("cybercar") == spec.id]
    departure = next((e for e in mine if e["type"] == "departure"), None)
    arrival = next((e for e in mine if e["type"] == "arrival"), None)
    contacts = [e for e in mine if e["type"] == "collision"]
    depart_s = departure["t"] if departure else None
    arrival_s = arrival["t"] if arrival else None
    metrics = cybercar_metrics(table, spec.id)
    rows = cybercar_rows(table, spec.id)
    safety, episodes = _safety(spec, rows, around, contacts, depart_s, arrival_s, paths)
    return CybercarSummary(
        distance_m=metrics["distance_m"], driving_time_s=metrics["driving_time_s"],
        mean_speed_mps=metrics["mean_speed_mps"],
        path_lateral_error_rms_m=metrics["path_lateral_error_rms_m"],
        path_lateral_error_max_m=metrics["path_lateral_error_max_m"],
        departed=departure is not None, completed=arrival is not None,
        depart_time_s=depart_s, arrival_time_s=arrival_s,
        path_length_m=path_length_m, collisions=len(contacts),
        stop_reason=_stop_reason(mine, rows, departure, arrival),
        stall=_stall(mine),
        localisation=LocalisationSummary(**localisation_metrics(
            table, events, spec.id, spec.localisation.mode)),
        safety=_safety_summary(safety)), episodes


def _safety(spec: CybercarSpec, rows: Any, around: Any, contacts: list[dict[str, Any]],
            depart_s: float | None, arrival_s: float | None, paths: Any
            ) -> tuple[dict[str, Any], list[Conflict]]:
    if rows.num_rows < 2:  # never drove
        return dict.fromkeys(SAFETY_KEYS), []
    limits = None
    if "speed_limit" in paths.column_names:  # (a run of an older version has none)
        path = cybercar_rows(paths, spec.id)
        if path.num_rows >= 2:
            limits = speed_limits_along(rows["x"].to_numpy(), rows["y"].to_numpy(),
                                        path["x"].to_numpy(), path["y"].to_numpy(),
                                        path["s"].to_numpy(), path["speed_limit"].to_numpy(),
                                        spec.route.loop)
    ego = EgoTrack(rows["t"].to_numpy(), rows["x"].to_numpy(), rows["y"].to_numpy(),
                   rows["heading"].to_numpy(), rows["speed"].to_numpy(),
                   vehicle_params(spec.vehicle).outline)
    users = as_neighbour_arrays(around, spec.id)
    episodes = [Conflict(c.start_s, spec.id, c.other, c.kind, c.end_s, c.min_ttc_s,
                         c.t_min_ttc_s, c.cybercar_speed_mps, c.other_speed_mps)
                for c in conflicts(ego, users)]
    return safety_block(ego, users, contacts, depart_s, arrival_s,
                        calibration_s=calibration_time_s(spec),
                        speed_limit_mps=limits), episodes


def _safety_summary(safety: dict[str, Any]) -> SafetySummary:
    classes = safety["collisions_by_class"]
    return SafetySummary(**{**safety, "collisions_by_class": None if classes is None
                            else CollisionClasses(**classes)})


def _stop_reason(mine: list[dict[str, Any]], rows: Any, departure: dict[str, Any] | None,
                 arrival: dict[str, Any] | None) -> str | None:
    """Why a cybercar had not arrived when the run ended (None: it had)."""
    if arrival is not None:
        return None
    if departure is None or rows.num_rows == 0:
        return "not departed"
    modes = [e for e in mine if e["type"] in ("degraded", "recovered")]
    if modes and modes[-1]["type"] == "degraded":
        return str(modes[-1]["reason"])
    last = rows.slice(rows.num_rows - 1).to_pylist()[0]
    gap = last["obstacle_gap"]
    if (last["speed"] < STANDING_MPS and last["speed_cmd"] < STANDING_MPS
            and gap is not None and math.isfinite(gap)):
        return "stopped for an obstacle"
    return "driving"


def _stall(mine: list[dict[str, Any]]) -> Stall | None:
    stalled = next((e for e in mine if e["type"] == "degraded" and e["reason"] == STALLED),
                   None)
    if stalled is None:
        return None
    return Stall(stalled["t"], stalled["x"], stalled["y"], stalled["path_m"])
