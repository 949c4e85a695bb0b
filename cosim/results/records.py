"""What a run records, typed: the rows of trajectories.parquet and neighbours.parquet, and
the events of events.jsonl (and the conflicts derived after the run, in conflicts.jsonl),
each with its one writer and its one reader.

Rows are named tuples whose fields are the Parquet columns, in order; events are frozen
dataclasses whose fields are the JSON keys, in order, with the event's `type` first. SI
units and the net frame throughout (see the field docs).
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, ClassVar, NamedTuple, get_type_hints

import pyarrow as pa

from cosim.results.writer import JsonlWriter, read_jsonl


class TrajectoryRow(NamedTuple):
    """One cybercar at one base tick (a row of trajectories.parquet)."""

    t: float
    """Time [s]."""
    cybercar: str
    x: float
    """True position of M, east [m]."""
    y: float
    """True position of M, north [m]."""
    heading: float
    """True heading [rad]."""
    speed: float
    """True speed [m/s]."""
    steering: float
    """True steering angle [rad]."""
    odometer: float
    """True distance since departure [m]."""
    path_offset: float
    """True signed distance of M from the path, left positive [m]."""
    est_x: float
    """The onboard estimate of x [m] (NaN before the first estimate)."""
    est_y: float
    est_heading: float
    var_x: float
    """Its variances and covariance [m^2, m^2, rad^2, m^2]."""
    var_y: float
    var_heading: float
    cov_xy: float
    steering_cmd: float
    """The tracking law's steering command [rad]."""
    speed_cmd: float
    """The tracking law's speed command [m/s]."""
    obstacle_gap: float
    """The onboard gap to the nearest obstacle on the path [m] (NaN: none)."""
    emergency: bool
    """The emergency brake is on."""


class NeighbourRow(NamedTuple):
    """A true road user near a cybercar at one SUMO step (a row of neighbours.parquet)."""

    t: float
    """Time [s]."""
    cybercar: str
    other: str
    """The road user's SUMO id."""
    kind: str
    """`pedestrian`, or its SUMO vehicle class."""
    x: float
    """Footprint centre, east [m]."""
    y: float
    """Footprint centre, north [m]."""
    heading: float
    """[rad]"""
    speed: float
    """[m/s]"""
    length: float
    """[m] (a pedestrian: the diameter of its circle)"""
    width: float
    """[m]"""


_ARROW_TYPES: Mapping[type, pa.DataType] = {float: pa.float64(), bool: pa.bool_(),
                                             str: pa.string()}
_DICTIONARY_COLUMNS = frozenset({"cybercar", "kind"})
"""String columns with few distinct values, stored dictionary-encoded."""


def _schema(row: type[tuple[Any, ...]]) -> pa.Schema:
    hints = get_type_hints(row)
    return pa.schema([(name, pa.dictionary(pa.int32(), pa.string())
                       if name in _DICTIONARY_COLUMNS else _ARROW_TYPES[hint])
                      for name, hint in hints.items()])


TRAJECTORY_SCHEMA = _schema(TrajectoryRow)
"""Columns of trajectories.parquet: the fields of `TrajectoryRow`."""
NEIGHBOUR_SCHEMA = _schema(NeighbourRow)
"""Columns of neighbours.parquet: the fields of `NeighbourRow`."""


# ---------------------------------------------------------------------- events


_EVENT_FIELDS: dict[type, tuple[str, ...]] = {}
"""The fields of each kind of event but `t`, in order (`Event.record`)."""


@dataclass(frozen=True)
class Event:
    """An event of a run; `type` names its kind in events.jsonl."""

    TYPE: ClassVar[str] = ""
    t: float
    """When [s]."""

    def record(self) -> dict[str, Any]:
        """The JSON object of events.jsonl: `t`, `type`, then the other fields in order.

        An event's fields are numbers, strings, None and lists of strings, so the values
        are taken as they are (`dataclasses.asdict` would deep-copy each: a pole event is
        written at every scan).
        """
        names = _EVENT_FIELDS.get(type(self))
        if names is None:
            names = _EVENT_FIELDS[type(self)] = tuple(f.name for f in fields(self)
                                                      if f.name != "t")
        data = {"t": self.t, "type": self.TYPE}
        for name in names:
            data[name] = getattr(self, name)
        return data


@dataclass(frozen=True)
class Departure(Event):
    """A cybercar leaves the start of its path."""

    TYPE: ClassVar[str] = "departure"
    cybercar: str
    x: float
    """Where it truly stands, east [m]."""
    y: float
    route: list[str]
    """The edges of its route."""


@dataclass(frozen=True)
class Arrival(Event):
    """A cybercar stands at the end of its path."""

    TYPE: ClassVar[str] = "arrival"
    cybercar: str
    x: float
    y: float
    distance_m: float
    """Its true distance travelled [m]."""


@dataclass(frozen=True)
class Collision(Event):
    """A true footprint contact of a cybercar with a road user."""

    TYPE: ClassVar[str] = "collision"
    cybercar: str
    other: str
    kind: str
    """`pedestrian` or the road user's SUMO class."""
    cybercar_speed_mps: float
    other_speed_mps: float
    cybercar_closing_mps: float
    """The cybercar's own velocity along the contact normal [m/s]."""
    x: float
    y: float
    """Where the cybercar's M stood [m]."""
    lane: str | None
    """The SUMO lane the other road user was on (None: off the lanes, or no SUMO)."""
    lane_type: str | None
    """Its type: ``lane`` (vehicles only), ``shared_lane`` (pedestrians and vehicles),
    ``sidewalk`` (pedestrians only), ``walking_area`` or ``crossing`` (None: unknown)."""
    jammed: bool | None
    """Whether SUMO had the pedestrian jammed, squeezing through everything (None: a
    vehicle, or no SUMO); see `cosim.world.jams`."""
    other_stood_s: float | None
    """The longest the pedestrian had stood still (below 0.1 m/s) since it last walked
    freely, the evidence for `jammed` [s] (None: a vehicle, a person SUMO does not walk,
    or no SUMO)."""
    collision_class: str
    """What the collision was (`cosim.metrics.collisions.classify`)."""


@dataclass(frozen=True)
class ActorStart(Event):
    """A scripted actor's trigger fires."""

    TYPE: ClassVar[str] = "actor_start"
    actor: str
    cybercar: str


@dataclass(frozen=True)
class Degraded(Event):
    """A cybercar enters degraded mode: it slows down, or stops on its path."""

    TYPE: ClassVar[str] = "degraded"
    cybercar: str
    reason: str
    speed_limit_mps: float | None
    """The speed it may keep [m/s] (0: stopping)."""
    x: float
    y: float
    path_m: float
    """Where along its path [m]."""


@dataclass(frozen=True)
class Recovered(Event):
    """A cybercar leaves degraded mode."""

    TYPE: ClassVar[str] = "recovered"
    cybercar: str
    reason: str
    """Why it was in degraded mode."""


@dataclass(frozen=True)
class PoleSeen(Event):
    """A pole detection and what the matching made of it."""

    TYPE: ClassVar[str] = "pole"
    cybercar: str
    verdict: str
    pole: str | None
    range_m: float
    bearing_deg: float
    beams: int
    mahalanobis2: float | None
    nis: float | None


@dataclass(frozen=True)
class Conflict(Event):
    """An episode with a time to collision below the conflict threshold (derived after the
    run from the records, in conflicts.jsonl)."""

    TYPE: ClassVar[str] = "conflict"
    cybercar: str
    other: str
    kind: str
    end_s: float
    min_ttc_s: float
    t_min_ttc_s: float
    cybercar_speed_mps: float
    other_speed_mps: float


@dataclass
class EventLog:
    """events.jsonl, written as the run goes (each event whole, the file renamed into place
    when closed)."""

    path: Path
    _writer: JsonlWriter = field(init=False)

    def __post_init__(self) -> None:
        self._writer = JsonlWriter(self.path)

    def write(self, event: Event) -> None:
        """Append one event."""
        self._writer.write(event.record())

    def close(self) -> None:
        """Finish the file."""
        self._writer.close()


EVENTS_FILE = "events.jsonl"
CONFLICTS_FILE = "conflicts.jsonl"


def write_conflicts(run_dir: Path, conflicts: list[Conflict]) -> None:
    """conflicts.jsonl of a run, in time order."""
    writer = JsonlWriter(run_dir / CONFLICTS_FILE)
    try:
        for c in sorted(conflicts, key=lambda c: (c.t, c.cybercar, c.other)):
            writer.write(c.record())
    finally:
        writer.close()


def read_events(run_dir: Path) -> list[dict[str, Any]]:
    """Every event of a run, the derived conflicts included, in time order (a run of an
    older version kept its conflicts in events.jsonl; conflicts.jsonl, once derived again
    by `cosim analyse`, supersedes them)."""
    events = read_jsonl(run_dir / EVENTS_FILE)
    derived = run_dir / CONFLICTS_FILE
    if derived.is_file():
        events = [e for e in events if e.get("type") != Conflict.TYPE] + read_jsonl(derived)
    return sorted(events, key=lambda e: e["t"])


def finite_or_none(value: float) -> float | None:
    """A float for JSON: None for NaN and infinities."""
    return value if math.isfinite(value) else None


def rows_of(table: pa.Table) -> Iterator[TrajectoryRow]:
    """The rows of a trajectories table, typed."""
    for values in zip(*(table[name].to_pylist() for name in TRAJECTORY_SCHEMA.names),
                      strict=True):
        yield TrajectoryRow(*values)
