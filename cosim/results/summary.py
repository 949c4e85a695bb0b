"""summary.json, typed: every block a frozen dataclass, every metric a field that carries its
unit and how it aggregates over the cybercars of a run (`Over`).

`Summary.to_json()` gives the dict written to summary.json (key order as the fields') and
`Summary.from_json()` reads one back; `metric_info()` tells, for a metric named by its
dotted path in a cybercar's block (``safety.min_ttc_s``), its unit and aggregation: the
sweep, the API and the report use that, not the metric's name.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal, get_type_hints

Over = Literal["sum", "min", "max", "mean", "none"]
"""How the cybercars' values of a metric make the run's value: summed (counts), the least
(minima), the greatest (maxima), averaged, or not aggregated (labels, times of a single
cybercar)."""


@dataclass(frozen=True)
class MetricInfo:
    """What a metric is: its unit and how it aggregates over cybercars."""

    unit: str
    over: Over


def metric(unit: str, over: Over) -> dict[str, MetricInfo]:
    """The field metadata of a metric in `unit`, aggregated over cybercars by `over`."""
    return {"metric": MetricInfo(unit, over)}


@dataclass(frozen=True)
class LocalisationSummary:
    """How well a cybercar knew where it was (true pose against its onboard estimate)."""

    mode: str = field(metadata=metric("", "none"))
    """The localisation mode."""
    poles_detected: int = field(metadata=metric("count", "sum"))
    poles_matched: int = field(metadata=metric("count", "sum"))
    poles_rejected: int = field(metadata=metric("count", "sum"))
    position_rmse_m: float | None = field(metadata=metric("m", "mean"))
    position_p95_m: float | None = field(metadata=metric("m", "mean"))
    position_max_m: float | None = field(metadata=metric("m", "max"))
    heading_rmse_deg: float | None = field(metadata=metric("deg", "mean"))
    nees_mean: float | None = field(metadata=metric("", "mean"))
    """Mean normalised estimation error squared of (x, y, heading) (3 for a consistent
    filter)."""


@dataclass(frozen=True)
class CollisionClasses:
    """A cybercar's collisions counted by class (`cosim.metrics.collisions`)."""

    cybercar_at_fault: int = field(metadata=metric("count", "sum"))
    vehicle_into_cybercar: int = field(metadata=metric("count", "sum"))
    jammed_pedestrian: int = field(metadata=metric("count", "sum"))
    on_crossing: int = field(metadata=metric("count", "sum"))
    pedestrian_into_standing: int = field(metadata=metric("count", "sum"))
    pedestrian_into_moving: int = field(metadata=metric("count", "sum"))


@dataclass(frozen=True)
class SafetySummary:
    """How a cybercar fared among the road users, from ground truth."""

    collisions: int = field(metadata=metric("count", "sum"))
    collisions_at_fault: int = field(metadata=metric("count", "sum"))
    collisions_by_class: CollisionClasses | None = field(metadata=metric("", "none"))
    """None for a cybercar that never drove (or a run of an older version)."""
    min_distance_pedestrian_m: float | None = field(metadata=metric("m", "min"))
    min_distance_vehicle_m: float | None = field(metadata=metric("m", "min"))
    min_ttc_s: float | None = field(metadata=metric("s", "min"))
    """With any road user: the least of the next two."""
    min_ttc_pedestrian_s: float | None = field(metadata=metric("s", "min"))
    min_ttc_vehicle_s: float | None = field(metadata=metric("s", "min"))
    min_ttc_curved_pedestrian_s: float | None = field(metadata=metric("s", "min"))
    """The TTC along curved paths (`cosim.metrics.ttc_curved`: the vehicles keep their yaw
    rates), with pedestrians; None in a run of an older version."""
    min_ttc_curved_vehicle_s: float | None = field(metadata=metric("s", "min"))
    """The same with vehicles."""
    conflicts_ttc_below_1_5s: int = field(metadata=metric("count", "sum"))
    conflicts_standing: int = field(metadata=metric("count", "sum"))
    """Of those conflicts, the ones the cybercar met standing (a road user coming at it)."""
    post_encroachment_time_min_s: float | None = field(metadata=metric("s", "min"))
    """With any road user: the least of the next two."""
    post_encroachment_time_pedestrian_min_s: float | None = field(metadata=metric("s", "min"))
    post_encroachment_time_vehicle_min_s: float | None = field(metadata=metric("s", "min"))
    emergency_stops: int = field(metadata=metric("count", "sum"))
    time_stopped_s: float = field(metadata=metric("s", "mean"))
    time_stopped_after_calibration_s: float = field(metadata=metric("s", "mean"))
    """The time stopped, the calibration standstill at the departure left out."""
    time_above_speed_limit_s: float | None = field(metadata=metric("s", "mean"))
    """Time above the legal limit of the lane it drove on (None: a run without the limits
    in paths.parquet)."""
    speed_limit_excess_max_mps: float | None = field(metadata=metric("m/s", "max"))
    """The largest excess over the lane's limit (0 when never above)."""
    mean_speed_mps: float | None = field(metadata=metric("m/s", "mean"))
    travel_time_s: float | None = field(metadata=metric("s", "mean"))


@dataclass(frozen=True)
class Stall:
    """Where and when a cybercar stalled."""

    t: float = field(metadata=metric("s", "none"))
    x: float = field(metadata=metric("m", "none"))
    y: float = field(metadata=metric("m", "none"))
    path_m: float = field(metadata=metric("m", "none"))


@dataclass(frozen=True)
class CybercarSummary:
    """What one cybercar did (its block of summary.json)."""

    distance_m: float | None = field(metadata=metric("m", "mean"))
    driving_time_s: float | None = field(metadata=metric("s", "mean"))
    mean_speed_mps: float | None = field(metadata=metric("m/s", "mean"))
    path_lateral_error_rms_m: float | None = field(metadata=metric("m", "mean"))
    path_lateral_error_max_m: float | None = field(metadata=metric("m", "max"))
    departed: bool = field(metadata=metric("fraction", "mean"))
    """It departed (False: the run stopped, by ``--duration`` or a signal, before its
    ``depart_s``; `stop_reason` is then ``not departed``). Over cybercars: the fraction
    that did."""
    completed: bool = field(metadata=metric("fraction", "mean"))
    """It reached the end of its path (over cybercars: the fraction that did)."""
    depart_time_s: float | None = field(metadata=metric("s", "mean"))
    arrival_time_s: float | None = field(metadata=metric("s", "mean"))
    path_length_m: float = field(metadata=metric("m", "mean"))
    collisions: int = field(metadata=metric("count", "sum"))
    stop_reason: str | None = field(metadata=metric("", "none"))
    """Why it had not arrived when the run ended (None: it had)."""
    stall: Stall | None = field(metadata=metric("", "none"))
    localisation: LocalisationSummary = field(metadata=metric("", "none"))
    safety: SafetySummary = field(metadata=metric("", "none"))


@dataclass(frozen=True)
class SumoCounts:
    """What SUMO's own traffic did."""

    max_persons: int = field(metadata=metric("count", "max"))
    max_vehicles: int = field(metadata=metric("count", "max"))
    collisions: int = field(metadata=metric("count", "sum"))
    """Collisions among SUMO's own road users (cybercars and scripted actors apart)."""
    reacting_persons: int = field(default=0, metadata=metric("count", "sum"))
    """Pedestrians that slowed down, waited or stepped round a cybercar
    (`demand.pedestrian_reaction`)."""
    steps_aside: int = field(default=0, metadata=metric("count", "sum"))
    """Steps in which a pedestrian was moved round a cybercar instead of waiting for it."""
    pedestrians_gone_another_way: int = field(default=0, metadata=metric("count", "sum"))
    """Pedestrians that left the simulation after waiting in front of a cybercar they
    could not be moved round (`demand.pedestrian_reaction.give_up_s`)."""


@dataclass(frozen=True)
class Summary:
    """summary.json of a run."""

    complete: bool
    """The run reached its end and wrote every output (False: interrupted, see `reason`)."""
    reason: str | None
    """Why it did not: ``interrupted by SIGINT at t = 12.5 s``, say (None if complete)."""
    phase: str | None
    """What it was doing then: ``generating demand``, ``starting SUMO``, ``running``,
    ``measuring safety`` or ``drawing the plots`` (None if complete)."""
    scenario: str
    seed: int
    sim_time_s: float
    duration_s: float
    wall_time_s: float
    real_time_factor: float | None
    cosim_version: str
    sumo_version: str
    inputs: dict[str, Any]
    """SHA-256 of the scenario and of every input file."""
    sumo: SumoCounts
    cybercars: dict[str, CybercarSummary]

    def to_json(self) -> dict[str, Any]:
        """The dict written to summary.json."""
        return dataclasses.asdict(self)

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Summary:
        """From the parsed contents of summary.json (keys a run of an older version did not
        write are left at None)."""
        summary: Summary = _build(cls, data)
        return summary


def _build(kind: Any, data: Any) -> Any:
    """An instance of the dataclass `kind` from `data`, recursively."""
    if data is None or not (dataclasses.is_dataclass(kind) and isinstance(kind, type)):
        return data
    hints = get_type_hints(kind)
    values: dict[str, Any] = {}
    for f in dataclasses.fields(kind):
        raw = data.get(f.name) if isinstance(data, Mapping) else None
        hint = hints[f.name]
        if getattr(hint, "__origin__", None) is dict and raw is not None:
            item = _dataclass_in(hint.__args__[1])
            values[f.name] = {k: _build(item, v) for k, v in raw.items()}
        else:
            target = _dataclass_in(hint)
            values[f.name] = _build(target, raw) if target is not None else raw
    return kind(**values)


def _dataclass_in(hint: Any) -> type | None:
    """The dataclass a field's type names (`X` or `X | None`), if any."""
    for candidate in (hint, *getattr(hint, "__args__", ())):
        if dataclasses.is_dataclass(candidate) and isinstance(candidate, type):
            return candidate
    return None


def metric_info(name: str) -> MetricInfo | None:
    """Unit and aggregation of a metric of a cybercar's block, by its dotted path
    (``distance_m``, ``safety.min_ttc_s``), or of the run's SUMO counts (``sumo.*``);
    None for a name summary.json does not have."""
    kind: Any = SumoCounts if name.startswith("sumo.") else CybercarSummary
    parts = name.split(".")[1:] if name.startswith("sumo.") else name.split(".")
    info = None
    for part in parts:
        if not dataclasses.is_dataclass(kind):
            return None
        field = next((f for f in dataclasses.fields(kind) if f.name == part), None)
        if field is None:
            return None
        info = field.metadata.get("metric")
        kind = _dataclass_in(get_type_hints(kind)[part])
    return info
