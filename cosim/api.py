"""The Python API, for notebooks and scripts: load a scenario, change it in code, run it,
and get the results back as Python objects.

    import cosim

    scenario = cosim.load_scenario("scenarios/demo.yaml", {"seed": 3})
    faster = cosim.override(scenario, {"cybercars.*.cruise_speed_mps": 5.0})
    result = cosim.run(faster)
    result.summary.cybercars["cc0"].localisation["position_rmse_m"]
    result.trajectories  # a pandas DataFrame, one row per cybercar and base tick

A run writes the same run directory as `cosim run` (the results are read back from it), so
that what a notebook sees is what the command line would have written. Bad input raises
`cosim.InputError` with the same one-line message as the command line's.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import pandas as pd
from pydantic import ValidationError

from cosim.errors import InputError, RunError
from cosim.results.records import read_events
from cosim.results.writer import damaged_records, read_json_object, read_table
from cosim.scenario import Scenario, set_field
from cosim.scenario import load_scenario as _load_file

__all__ = ["CybercarResult", "InputError", "Result", "RunError", "Summary", "load_result",
           "load_scenario", "override", "run"]


def load_scenario(path: str | Path, overrides: Mapping[str, Any] | None = None) -> Scenario:
    """Read and validate a scenario file, with `overrides` by dotted field path
    (``{"seed": 3, "cybercars.*.localisation.mode": "odometry"}``).

    Raises:
        InputError: naming the file, the line and the field, for any bad input.
    """
    return _load_file(path, overrides)


def override(scenario: Scenario, fields: Mapping[str, Any]) -> Scenario:
    """A copy of `scenario` with `fields` replaced (dotted paths, as in `load_scenario`),
    validated again as a whole.

    Raises:
        InputError: naming the field, for a value the scenario does not accept.
    """
    data = scenario.model_dump(mode="json")
    for dotted, value in fields.items():
        set_field(data, dotted, value)
    try:
        return Scenario.model_validate(data)
    except ValidationError as exc:  # as one line naming the field, like the files' errors
        first = exc.errors()[0]
        where = ".".join(str(part) for part in first["loc"])
        message = str(first["msg"]).removeprefix("Value error, ")
        raise InputError(f"{message} (got {first.get('input')!r})", field=where) from None


@dataclass(frozen=True)
class CybercarResult:
    """What one cybercar did (`summary.json`'s `cybercars` entry)."""

    id: str
    completed: bool
    """It reached the end of its path."""
    distance_m: float
    mean_speed_mps: float
    depart_time_s: float | None
    arrival_time_s: float | None
    path_lateral_error_rms_m: float
    path_lateral_error_max_m: float
    localisation: dict[str, Any] = field(default_factory=dict)
    """Mode, pole counts, position and heading errors."""
    safety: dict[str, Any] = field(default_factory=dict)
    """Collisions, closest approaches, TTC, emergency stops, time stopped."""

    @property
    def travel_time_s(self) -> float | None:
        """From departure to arrival (None when it did not arrive)."""
        if self.depart_time_s is None or self.arrival_time_s is None:
            return None
        return self.arrival_time_s - self.depart_time_s


@dataclass(frozen=True)
class Summary:
    """`summary.json` of a run, typed."""

    complete: bool
    """The run reached its end and wrote every output (False: interrupted, see `reason`)."""
    reason: str | None
    phase: str | None
    """What an interrupted run was doing when it stopped (``running``, ...), else None."""
    scenario: str
    seed: int
    sim_time_s: float
    wall_time_s: float
    cosim_version: str
    sumo_version: str
    cybercars: dict[str, CybercarResult]
    raw: dict[str, Any]
    """The whole file, for what the typed fields leave out."""

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> Summary:
        """From the parsed contents of `summary.json`."""
        cars = {}
        for car_id, c in data.get("cybercars", {}).items():
            cars[car_id] = CybercarResult(
                id=car_id, completed=bool(c["completed"]), distance_m=c["distance_m"],
                mean_speed_mps=c["mean_speed_mps"], depart_time_s=c.get("depart_time_s"),
                arrival_time_s=c.get("arrival_time_s"),
                path_lateral_error_rms_m=c["path_lateral_error_rms_m"],
                path_lateral_error_max_m=c["path_lateral_error_max_m"],
                localisation=dict(c.get("localisation", {})),
                safety=dict(c.get("safety", {})))
        return cls(complete=bool(data["complete"]), reason=data.get("reason"),
                   phase=data.get("phase"), scenario=data["scenario"], seed=int(data["seed"]),
                   sim_time_s=float(data["sim_time_s"]),
                   wall_time_s=float(data["wall_time_s"]),
                   cosim_version=data["cosim_version"], sumo_version=data["sumo_version"],
                   cybercars=cars, raw=data)


@dataclass(frozen=True)
class Result:
    """A finished run: its summary, and its records read on first use."""

    run_dir: Path
    summary: Summary

    @cached_property
    def trajectories(self) -> pd.DataFrame:
        """trajectories.parquet: true and estimated pose, commands, per cybercar and tick."""
        return _frame(self.run_dir / "trajectories.parquet")

    @cached_property
    def neighbours(self) -> pd.DataFrame:
        """neighbours.parquet: the road users near each cybercar, per SUMO step."""
        return _frame(self.run_dir / "neighbours.parquet")

    @cached_property
    def paths(self) -> pd.DataFrame:
        """paths.parquet: each cybercar's planned path."""
        return _frame(self.run_dir / "paths.parquet")

    @cached_property
    def events(self) -> pd.DataFrame:
        """events.jsonl and conflicts.jsonl: departures, arrivals, pole matches, collisions,
        conflicts, ..., in time order."""
        return pd.DataFrame(read_events(self.run_dir))


def _frame(path: Path) -> pd.DataFrame:
    frame: pd.DataFrame = read_table(path).to_pandas()
    return frame


def load_result(run_dir: str | Path) -> Result:
    """The result of a run directory written earlier (by `run` or `cosim run`).

    Raises:
        InputError: the directory holds no summary.json, or a damaged one (naming it).
    """
    run_dir = Path(run_dir)
    summary = run_dir / "summary.json"
    if not summary.is_file():
        raise InputError("not a run directory: it has no summary.json", source=run_dir)
    with damaged_records(run_dir):
        return Result(run_dir, Summary.from_json(read_json_object(summary)))


def run(scenario: Scenario | str | Path, out: str | Path | None = None, *,
        progress: Callable[[float, float], None] | None = None) -> Result:
    """Run a scenario (or a scenario file) and return its result.

    Args:
        scenario: a validated scenario, or the path of a scenario file.
        out: the run directory (default: runs/NAME-sSEED, as `cosim run`).
        progress: called as progress(simulated seconds, total seconds) during the run.

    A shortened run is ``override(scenario, {"stop_at_s": T})``: the first T seconds of the
    full run, record for record (``cosim run --duration T``).

    Raises:
        InputError: bad input found while preparing the run, or an `out` that cannot be
            a run directory (see `cosim.paths.check_output_dir`).
        RunError: SUMO or the run failed.
    """
    from cosim.paths import check_output_dir
    from cosim.simulation import Simulation

    source = None
    if not isinstance(scenario, Scenario):
        source = Path(scenario)
        scenario = load_scenario(source)
    run_dir = check_output_dir(Path(out) if out is not None else (
        Path("runs") / f"{scenario.name}-s{scenario.seed}"), "out")
    summary = Simulation(scenario, run_dir, source=source, progress=progress).run()
    return Result(run_dir, Summary.from_json(summary))
